"""Golden images of the particles' second render path, the voxels (the sprites' golden is the
particles pass's, rendered for every built-in pass by tests/test_host.py), and of the smoke and
embers above a fire unit."""

from __future__ import annotations

import pytest

from app.scene.config import apply_sets, load_scene
from app.scene.host import SceneHost
from tests.golden import check_golden
from tests.scenes import GOLDEN_FRAME, GOLDEN_SIZE


def _render(ctx, scene: str, sets: tuple[str, ...] = ()):
    cfg = apply_sets(load_scene(scene),
                     [f"render.size=[{GOLDEN_SIZE[0]}, {GOLDEN_SIZE[1]}]", *sets])
    host = SceneHost(ctx, cfg)
    try:
        host.frame(GOLDEN_FRAME)
        return host.read_rgb()
    finally:
        host.release()


@pytest.mark.parametrize("name, scene, sets", [
    ("particles_voxels", "particles", ('particles.render="voxels"',)),
    ("particles_fire", "particles_fire", ()),
])
def test_particles_golden(ctx, gl, name, scene, sets, update_goldens: bool) -> None:
    check_golden(name, _render(ctx, scene, sets), gl.renderer, update_goldens)
