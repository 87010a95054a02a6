"""The world's range is +-1e7 m for every point a scene names (one source,
``noisefx.passes.world``): a scene 9.9e6 m out loads, and a point past 1e7 is a one-line scene
error. That the occluders scene moved 9.9e6 m out renders the same image (everything is drawn
relative to the camera, and the solids are analytic; measured: bit for bit the same) is the
occluders' extreme case, ``noisefx.effects.occluders.studies.extremes``
(tests/test_extremes.py)."""

from __future__ import annotations

from pathlib import Path

import pytest

from noisefx.passes import world
from noisefx.scene.loader import load_scene
from noisefx.schema.kinds import SceneError
from tests.scenes import write_scene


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
