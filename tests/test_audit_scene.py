"""Scene files, the cases an audit found guarded by one test only (issue 26, part 10): camera
path times that do not strictly increase, refused through the command line before anything is
written; and a save of changed keys that keeps their trailing comments, read back from the
saved file (public behaviour only: it holds for any writer that keeps comments)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from noisefx.scene.loader import load_scene
from noisefx.scene.overrides import apply_sets
from noisefx.scene.writer import scene_text
from tests.scenes import main_exit


# guards: camera-path time monotonicity (the Increasing rule on camera.path[].time)
@pytest.mark.parametrize(("old", "new", "key"), [
    ("time = 7.0 ", "time = 3.5 ", "camera.path[2].time"),      # equal to the one before
    ("time = 10.0", "time = 6.5 ", "camera.path[3].time"),      # below it, the last key
])
def test_a_path_whose_times_do_not_increase_is_one_line_and_writes_nothing(
        old: str, new: str, key: str, tmp_path: Path,
        capsys: pytest.CaptureFixture[str]) -> None:
    """The sky scene with one keyframe's time edited: ``capture`` exits 2 with one line
    naming that keyframe's time, and makes no output folder."""
    text = load_scene("sky").source.read_text()
    assert text.count(old) == 1
    scene = tmp_path / "sky.toml"
    scene.write_text(text.replace(old, new))
    out = tmp_path / "frames"
    code, err = main_exit(["capture", str(scene), "--frames", "1", "--size", "32x18",
                           "--out", str(out)], capsys)
    assert code == 2, err
    assert err.count("\n") == 1 and key in err and "strictly increasing" in err, err
    assert not out.exists()


# guards: the writer's trailing comment on a changed key (kept, and where it was)
def test_changed_keys_keep_their_trailing_comments_after_a_save(tmp_path: Path) -> None:
    """fire_campfire with camera.near, fire.steps and sky.sun_glow changed, saved and read
    back: each changed line holds its new value and its old comment; no other line changed;
    the file loads back to the changed scene. (The comment's column is part 2's: today's
    writer moves it.)"""
    config = load_scene("fire_campfire")
    original = config.source.read_text()
    changed = apply_sets(config, ["camera.near=0.06", "fire.steps=24", "sky.sun_glow=0.3"])
    path = tmp_path / "campfire.toml"
    path.write_text(scene_text(changed, path, original))
    saved = path.read_text()
    before, after = original.splitlines(), saved.splitlines()
    assert len(before) == len(after)
    edits = {i for i, (a, b) in enumerate(zip(before, after, strict=True)) if a != b}
    assert len(edits) == 3, [after[i] for i in sorted(edits)]
    for key, value, comment in (("near", "0.06", "# near clip distance, metres"),
                                ("steps", "24", "# samples per unit diameter"),
                                ("sun_glow", "0.3", "# halo strength")):
        i = next(i for i in edits if after[i].startswith(f"{key} ="))
        assert re.match(rf"{key} = {re.escape(value)}(\.0)?\s+{re.escape(comment)}$",
                        after[i]), after[i]
    loaded = load_scene(str(path))
    assert loaded.camera.near == 0.06 and loaded.passes["fire"].steps == 24
    assert loaded.passes["sky"].sun_glow == 0.3
