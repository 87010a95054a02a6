"""The half-resolution fire's depth reduce and composite run only inside the units' screen
rectangle (noisefx.effects.fire.half.screen_rect): the same pixels as the whole screen, for
views from outside and inside a unit's box, and a rectangle smaller than the screen."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from noisefx.effects.fire import half
from noisefx.scene.host import SceneHost
from noisefx.scene.loader import load_scene
from noisefx.scene.overrides import apply_sets

SIZE = "render.size=[160, 90]"


def frames(ctx: Any, scene: str, indices: tuple[int, ...], sets: tuple[str, ...] = ()
           ) -> tuple[list[np.ndarray], list[Any]]:
    cheap = ["particles.count=2000"] if scene == "showcase" else []      # the fire is the point
    host = SceneHost(ctx, apply_sets(load_scene(scene), [SIZE, *cheap, *sets]))
    try:
        fire = next(p for spec, p, _ in host.passes if spec.name == "fire")
        out, rects = [], []
        for i in indices:
            host.frame(i)
            out.append(host.read_rgb())
            t = host.clock.time(i)
            rects.append(fire._screen_rect(host.inputs(i, t, host.camera_at(t))))
        return out, rects
    finally:
        host.release()


@pytest.mark.parametrize("scene,indices", [("fire_campfire", (0, 90)), ("fire_house", (45,)),
                                           ("showcase", (60,))])
def test_the_scissored_fire_equals_the_whole_screen_composite(
        ctx: Any, monkeypatch: pytest.MonkeyPatch, scene: str, indices: tuple[int, ...]) -> None:
    scissored, rects = frames(ctx, scene, indices)
    monkeypatch.setattr(half, "half_rect", lambda rect, size: None)
    monkeypatch.setattr("noisefx.effects.fire.fire.screen_rect", lambda *a, **k: None)
    whole, _ = frames(ctx, scene, indices)
    for a, b in zip(scissored, whole, strict=True):
        assert np.array_equal(a, b)
    # the rectangle saves work: smaller than the screen in these views
    assert all(r is not None and r[2] * r[3] < 160 * 90 for r in rects), rects


def test_a_too_small_rectangle_would_show() -> None:
    """The equality above can fail: without the padding the upsample's reach is cut."""
    box = np.array([[x, y, -5.0] for x in (-1.0, 1.0) for y in (-1.0, 1.0)])
    vp = np.diag([1.0, 1.0, 1.0, 1.0])
    vp[2, 3], vp[3, 3] = -1.0, 0.0             # w = -z: a camera looking down -z
    tight = half.screen_rect(box, vp, (100, 100), pad=0)
    padded = half.screen_rect(box, vp, (100, 100))
    assert tight == (40, 40, 20, 20)           # x, y in [-0.2, 0.2] NDC
    assert padded == (36, 36, 28, 28)


def test_a_box_behind_the_camera_means_the_whole_screen_and_off_screen_nothing() -> None:
    vp = np.diag([1.0, 1.0, 1.0, 1.0])
    vp[2, 3], vp[3, 3] = -1.0, 0.0
    around = np.array([[x, 0.0, z] for x in (-1.0, 1.0) for z in (-1.0, 1.0)])
    assert half.screen_rect(around, vp, (64, 36)) is None          # the camera inside
    aside = np.array([[x, 0.0, -1.0] for x in (5.0, 6.0)])
    assert half.screen_rect(aside, vp, (64, 36))[2] == 0           # right of the screen
    assert half.half_rect((10, 10, 0, 0), (32, 18))[2] <= 4
