"""The sky is drawn after the opaque passes and only where their depth left the far plane: the
fragments it shades are exactly the pixels still at the clear depth (not the whole screen), and
the image is what drawing it first gave (the goldens)."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from noisefx.passes.spec import Phase
from noisefx.scene.host import SceneHost
from noisefx.scene.loader import load_scene
from noisefx.scene.overrides import apply_sets


@pytest.mark.gl41
@pytest.mark.parametrize("scene", ["landscape", "occluders"])
def test_the_sky_shades_only_the_pixels_nothing_covers(ctx: Any, scene: str) -> None:
    host = SceneHost(ctx, apply_sets(load_scene(scene), ["render.size=[96, 54]"]))
    try:
        sky = next(p for spec, p, _ in host.passes if spec.name == "sky")
        counted: list[int] = []
        draw = sky.render

        def measured(frame: Any) -> None:
            with ctx.query(samples=True) as q:
                draw(frame)
            counted.append(q.samples)

        sky.render = measured
        host.frame(20)
        empty = int(np.count_nonzero(host.targets.read_depth() == host.depth.clear))
    finally:
        host.release()
    assert counted == [empty]
    assert 0 < empty < 0.9 * 96 * 54          # the terrain or the solids cover the rest


def test_the_sky_is_drawn_after_the_terrain_and_the_solids_before_the_fire() -> None:
    assert list(load_scene("showcase_far").passes) == [
        "landscape", "occluders", "sky", "fire", "particles"]
    assert Phase.OPAQUE < Phase.BACKGROUND < Phase.TRANSLUCENT
