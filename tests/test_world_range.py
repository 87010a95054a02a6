"""The world's range is +-1e7 m for every point a scene names (one source,
``noisefx.passes.world``): a scene 9.9e6 m out loads, and the occluders scene moved there
renders the same image within the golden tolerance (everything is drawn relative to the camera,
and the solids are analytic; measured: bit for bit the same); a point past 1e7 is a one-line
scene error."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from noisefx.passes import world
from noisefx.scene.loader import load_scene
from noisefx.scene.overrides import with_overrides
from noisefx.schema.kinds import SceneError
from tests.frames import hosted
from tests.golden import compare
from tests.scenes import GOLDEN_FRAME, GOLDEN_SIZE, write_scene

SHIFT = np.array([9.9e6, 0.0, -9.9e6])


def _moved(point: tuple[float, float, float]) -> tuple[float, ...]:
    return tuple(float(v) for v in np.asarray(point, dtype=np.float64) + SHIFT)


def _frame(ctx: Any, config: Any) -> np.ndarray:
    with hosted(ctx, config) as host:
        host.frame(GOLDEN_FRAME)
        return host.read_rgb()


def test_the_occluders_scene_9_9e6_m_out_looks_the_same(ctx: Any) -> None:
    base = with_overrides(load_scene("occluders"), size=GOLDEN_SIZE)
    cam = base.camera
    path = tuple(dataclasses.replace(k, position=_moved(k.position), target=_moved(k.target))
                 for k in cam.path)
    camera = dataclasses.replace(cam, position=_moved(cam.position),
                                 target=_moved(cam.target), path=path)
    occ = base.occluders
    solids = tuple(dataclasses.replace(s, center=_moved(s.center)) for s in occ.solids)
    far = dataclasses.replace(base, camera=camera).with_pass(
        "occluders", dataclasses.replace(occ, solids=solids))
    result = compare(_frame(ctx, far), _frame(ctx, base))
    assert result.ok, result.summary()


def test_points_past_the_world_range_are_one_line(tmp_path: Path) -> None:
    assert world.WORLD_RANGE == 1e7
    ok = write_scene(tmp_path, "[camera]\nposition = [9.9e6, 2.0, 0.0]\n"
                               "target = [9.9e6, 1.0, -5.0]\n[sky]\n", "ok.toml")
    assert load_scene(str(ok)).camera.position[0] == 9.9e6
    for text, key in [("[camera]\nposition = [1.1e7, 2.0, 0.0]\n[sky]\n", "camera.position"),
                      ("[[occluders]]\ncenter = [0.0, -2e7, 0.0]\n", "occluders[0].center")]:
        path = write_scene(tmp_path, text, "bad.toml")
        with pytest.raises(SceneError) as info:
            load_scene(str(path))
        assert key in str(info.value) and "1e7" in str(info.value)
