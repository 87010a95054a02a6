"""The showcase (``assets/scenes/showcase.toml``): the landscape, the fire and the particles in
one world. Its golden; the fire and the emitters stand on the terrain (placed through the
ground service); frame N alone equals frame N after frames 0..N-1 (the particles' simulation,
every pass composed)."""

from __future__ import annotations

from typing import Any

import numpy as np

from noisefx.scene.loader import DEFAULT_SCENE, load_scene
from noisefx.scene.overrides import with_overrides
from noisefx.scene.services import scene_services
from tests.frames import hosted
from tests.golden import check_golden
from tests.scenes import render_golden_frame


def test_showcase_golden(ctx: Any, gl: Any, update_goldens: bool) -> None:
    check_golden("showcase", render_golden_frame(ctx, "showcase"), gl.renderer, update_goldens)


def test_the_showcase_is_the_default_scene() -> None:
    assert DEFAULT_SCENE == "showcase"


def test_the_fire_and_the_emitters_stand_on_the_terrain(ctx: Any) -> None:
    config = with_overrides(load_scene("showcase"), size=(64, 36))
    ground = scene_services(config).ground
    with hosted(ctx, config) as host:
        passes = {spec.name: p for spec, p, _ in host.passes}
        unit = passes["fire"].units[0]
        x, y, z = unit.position
        assert y == float(ground.height((x, z))[0])               # 0 m above the terrain
        for e, written in zip(passes["particles"].settings.emitters,
                              config.particles.emitters, strict=True):
            x, y, z = e.center
            assert y == written.center[1] + float(ground.height((x, z))[0])


def test_frame_n_alone_equals_frame_n_after_the_frames_before(ctx: Any) -> None:
    config = with_overrides(load_scene("showcase"), size=(64, 36))
    with hosted(ctx, config) as host:
        for i in range(9):
            host.frame(i)
        sequential = host.read_rgb()
    with hosted(ctx, config) as host:
        host.frame(8)
        alone = host.read_rgb()
    assert np.array_equal(sequential, alone)
