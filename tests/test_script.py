"""Demo scripts (noisefx.demo.script): events parsed, ordered and handed out once; every bad
script is one line naming the file and the event."""

from __future__ import annotations

from pathlib import Path

import pytest

from noisefx.demo.script import ScriptError, ScriptPlayer, load_script, parse_script

GOOD = """
[[event]]
frame = 20
screenshot = "shot.png"

[[event]]
time = 0.5
set = "sky.sun_size = 3"

[[event]]
frame = 15
key = "W"
hold = 4

[[event]]
frame = 15
drag = {from = [10, 20], to = [30, 25]}

[[event]]
frame = 21
quit = true
"""


def test_events_are_ordered_by_frame_then_file_order() -> None:
    events = parse_script(GOOD, "s.toml", fps=10.0)
    assert [(e.frame, e.action) for e in events] == [
        (5, "set"), (15, "key"), (15, "drag"), (20, "screenshot"), (21, "quit")]
    assert events[0].value == ("sky.sun_size=3",)
    assert events[1].hold == 4 and events[2].value == ((10.0, 20.0), (30.0, 25.0))
    assert events[3].value == Path("shot.png")


def test_the_player_hands_out_each_event_once() -> None:
    player = ScriptPlayer(parse_script(GOOD, "s.toml", fps=10.0))
    assert player.due(4) == []
    assert [e.action for e in player.due(16)] == ["set", "key", "drag"]
    assert player.due(16) == [] and not player.finished
    assert [e.action for e in player.due(100)] == ["screenshot", "quit"] and player.finished


@pytest.mark.parametrize("text, needle", [
    ("[[event]]\nframe = 1\n", "exactly one action"),
    ("[[event]]\nframe = 1\nquit = true\npause = true\n", "exactly one action"),
    ("[[event]]\nquit = true\n", "frame = N or time = T"),
    ("[[event]]\nframe = -1\nquit = true\n", "frame must be an integer >= 0"),
    ("[[event]]\nframe = 1\nkey = \"F13\"\n", "key must be one of"),
    ("[[event]]\nframe = 1\nkey = \"Tab\"\nhold = 3\n", "hold goes with a fly key"),
    ("[[event]]\nframe = 1\nscreenshot = \"a.jpg\"\n", "ending in .png"),
    ("[[event]]\nframe = 1\nset = \"sun_size\"\n", "section.key = value"),
    ("[[event]]\nframe = 1\ndrag = {from = [1, 2]}\n", "drag takes"),
    ("[[event]]\nframe = 1\nspeed = 0\n", "speed must be in"),
    ("[[event]]\nframe = 1\nquit = false\n", "quit takes true"),
    ("[[event]]\nframe = 1\nteleport = true\n", "unknown key 'teleport'"),
    ("[[events]]\nframe = 1\n", "unknown table 'events'"),
    ("[[event]\n", "TOML syntax error"),
])
def test_a_bad_script_is_one_line_naming_the_event(text: str, needle: str) -> None:
    with pytest.raises(ScriptError) as info:
        parse_script(text, "bad.toml", fps=30.0)
    message = str(info.value)
    assert message.startswith("bad.toml") and needle in message and "\n" not in message


def test_a_missing_script_file_is_one_line(tmp_path: Path) -> None:
    with pytest.raises(ScriptError, match="cannot read the script"):
        load_script(tmp_path / "nope.toml", 30.0)
