"""``--set`` with indices: one entry of an array of tables addressed as
``particles.emitters[0].rate=3000``, ``fire.units[1].position=[1,0,2]``,
``occluders[4].radius=0.2`` - on the command line, in a demo script's ``set``, as the panel's
replayable edit and in the tuner's written choices. Each form equals editing the TOML by hand
(the validated scene; one rendered frame pixel for pixel at a tiny size); an index past the
end is one line naming the array's length, exit 2."""

from __future__ import annotations

import re
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest

from noisefx.analysis.tune.run import write_scene
from noisefx.analysis.tune.tables import point_overrides
from noisefx.demo.controller import Demo, ScriptEventError
from noisefx.demo.edits import edit, set_line
from noisefx.demo.script import parse_script
from noisefx.demo.timeline import Timeline
from noisefx.scene.config import SceneConfig
from noisefx.scene.host import SceneHost
from noisefx.scene.loader import load_scene, parse_scene
from noisefx.scene.overrides import apply_overrides, apply_sets, with_overrides
from noisefx.schema.kinds import SceneError
from noisefx.schema.override import Override, parse_override
from tests.scenes import read_png, run_cli

# (scene, --set, the array's header, entry index, the line's start, the line by hand)
CASES = [
    ("particles", "particles.emitters[0].rate=3000", "particles.emitters", 0, "rate =",
     "rate = 3000.0"),
    ("fire_campfire", "fire.units[1].position=[1,0,2]", "fire.units", 1, "position =",
     "position = [1.0, 0.0, 2.0]"),
    ("fire_campfire", "occluders[4].radius=0.2", "occluders", 4, "radius =", "radius = 0.2"),
]


def _same(a: SceneConfig, b: SceneConfig) -> bool:
    return (a.render, a.camera, a.light, dict(a.passes)) == (b.render, b.camera, b.light,
                                                            dict(b.passes))


def _by_hand(text: str, header: str, index: int, start: str, line: str) -> str:
    """``text`` with the first ``start`` line of entry ``index`` of ``[[header]]`` replaced
    (or, when the entry lacks it, ``line`` added below its header)."""
    lines = text.splitlines()
    heads = [i for i, s in enumerate(lines) if re.match(rf"^\[\[{re.escape(header)}\]\]", s)]
    at = heads[index]
    i = at + 1
    while i < len(lines) and not lines[i].startswith("["):
        if lines[i].startswith(start):
            lines[i] = line
            return "\n".join(lines) + "\n"
        i += 1
    lines.insert(at + 1, line)
    return "\n".join(lines) + "\n"


def _hand_edited(scene: str, header: str, index: int, start: str, line: str) -> SceneConfig:
    config = load_scene(scene)
    text = _by_hand(config.source.read_text(), header, index, start, line)
    return parse_scene(text, config.source, config.specs)


@pytest.mark.parametrize("scene, text, header, index, start, line", CASES)
def test_a_set_with_an_index_equals_the_file_edited_by_hand(
        scene: str, text: str, header: str, index: int, start: str, line: str) -> None:
    expected = _hand_edited(scene, header, index, start, line)
    config = load_scene(scene)
    assert not _same(config, expected)                       # the edit changes the scene
    assert _same(apply_sets(config, [text]), expected)
    parsed = parse_override(text)
    assert str(parsed) == text.replace("=[1,0,2]", "=[1, 0, 2]")   # and back to its spelling
    assert parse_override(str(parsed)) == parsed
    assert _same(apply_overrides(config, [Override.at(parsed.key, parsed.value)]), expected)


@pytest.mark.parametrize("scene, text, header, index, start, line", CASES)
def test_the_panels_edit_replays_as_its_set(scene: str, text: str, header: str, index: int,
                                            start: str, line: str) -> None:
    config = load_scene(scene)
    parsed = parse_override(text)
    by_panel = edit(config, parsed.path, parsed.value)
    assert set_line(parsed.path, parsed.value) == str(parsed)
    assert _same(by_panel, _hand_edited(scene, header, index, start, line))
    assert _same(apply_sets(config, [set_line(parsed.path, parsed.value)]), by_panel)


def test_the_tuners_choice_of_an_entrys_key_is_written_as_its_set(tmp_path: Path) -> None:
    config = load_scene("particles")
    (o,) = point_overrides("particles", {"emitters[0].rate": 3000.0})
    assert str(o) == "particles.emitters[0].rate=3000.0"
    chosen = apply_overrides(config, [o], "tuner")
    expected = _hand_edited(*CASES[0][:1], *CASES[0][2:])
    assert _same(chosen, expected)
    out = tmp_path / "tuned.toml"
    write_scene(SimpleNamespace(config=chosen), out)         # type: ignore[arg-type]
    written = out.read_text()
    assert "rate = 3000.0                  # particles per second" in written
    assert _same(load_scene(str(out)), expected)


@pytest.mark.parametrize("text, why", [
    ("particles.emitters[3].rate=1", "particles.emitters has 1 entry"),
    ("occluders[2].radius=0.2", "occluders has 2 entries"),
    ("particles.emitters.rate=1", "particles.emitters is an array of tables: name an entry "
     "by its index, e.g. particles.emitters[0].rate"),
    ("particles.fluid[0].lo=1", "particles.fluid is not an array of tables"),
])
def test_a_bad_index_is_one_line_naming_the_array(text: str, why: str) -> None:
    with pytest.raises(SceneError) as info:
        apply_sets(load_scene("particles"), [text])
    assert str(info.value).endswith(why) and "\n" not in str(info.value)


@pytest.mark.parametrize("text", ["particles.emitters[x].rate=1", "occluders[0]=1",
                                  "occluders[-1].radius=1", "particles.emitters[0]rate=1"])
def test_a_malformed_index_is_one_line(text: str) -> None:
    with pytest.raises(SceneError) as info:
        parse_override(text)
    assert "\n" not in str(info.value) and "--set" in str(info.value)


def test_an_index_out_of_range_on_the_command_line_is_one_line_and_exit_2(
        tmp_path: Path) -> None:
    run = run_cli("capture", "particles", "--size", "32x18", "--set",
                  "particles.emitters[3].rate=1", "--out", str(tmp_path / "out"))
    assert run.returncode == 2, run.stderr
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].endswith(
        "--set: particles.emitters[3].rate = 1: particles.emitters has 1 entry"), lines
    assert not (tmp_path / "out").exists()


def test_capture_with_an_indexed_set_equals_the_file_edited_by_hand(tmp_path: Path) -> None:
    config = load_scene("occluders")
    text = _by_hand(config.source.read_text(), "occluders", 1, "radius =", "radius = 0.5")
    scene = tmp_path / "occluders.toml"
    scene.write_text(text)
    a = run_cli("capture", "occluders", "--size", "32x18", "--set", "occluders[1].radius=0.5",
                "--out", str(tmp_path / "a"))
    b = run_cli("capture", str(scene), "--size", "32x18", "--out", str(tmp_path / "b"))
    c = run_cli("capture", "occluders", "--size", "32x18", "--out", str(tmp_path / "c"))
    assert a.returncode == b.returncode == c.returncode == 0, a.stderr + b.stderr + c.stderr
    frames = [read_png(tmp_path / d / "frame_00000.png") for d in "abc"]
    assert np.array_equal(frames[0], frames[1])
    assert not np.array_equal(frames[0], frames[2])          # the bigger ball shows


def test_a_scripts_set_takes_an_index(ctx: Any) -> None:
    config = with_overrides(load_scene("occluders"), size=(32, 18))
    events = parse_script("[[event]]\nframe = 0\nset = 'occluders[1].radius = 0.5'\n"
                          "[[event]]\nframe = 0\nset = 'occluders[7].radius = 0.5'\n",
                          "script.toml", config.render.fps)
    demo = Demo(SceneHost(ctx, config), config, lambda _: None, Timeline(config.render.fps))
    try:
        demo.run_event(events[0], lambda _: None)
        assert demo.config.occluders.solids[1].radius == 0.5
        assert _same(demo.config, apply_sets(config, ["occluders[1].radius=0.5"]))
        with pytest.raises(ScriptEventError, match=r"occluders has 4 entries$"):
            demo.run_event(events[1], lambda _: None)
    finally:
        demo.host.release()
