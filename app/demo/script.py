"""``noisefx demo SCENE --script FILE``: timed events for recorded fly-throughs, reproducible bug
reports and the window's tests.

A script is TOML: a list of ``[[event]]`` tables, each with a time - ``frame = N`` or
``time = T`` (seconds, ``frame = round(T * fps)``) - and exactly one action. ``frame = N`` is the
N-th frame the window draws (from 0); until something pauses, seeks or changes the speed, that
is also the scene frame shown.

=====================================  ==============================================
``set = "sky.sun_size = 3"``           a scene key, as ``--set`` (a list sets several)
``key = "Tab"``                        a key press (``hold = N`` frames for W/A/S/D/Q/E)
``drag = {from = [x, y], to = [x, y]}``  a left-button drag in window pixels (orbits)
``scroll = 2.0``                       a mouse-wheel scroll (zooms)
``seek = N``                           show frame N next (the simulations follow)
``pause = true`` / ``play = true``     stop or resume the clock
``step = N``                           N single frames forward while paused
``speed = 2.0``                        the clock's speed factor
``screenshot = "shot.png"``            the scene's image at this frame, without the panel
``save = "scene.toml"``                the scene as it is now (it reproduces the screen)
``quit = true``                        close the window
=====================================  ==============================================

Events of one frame run in file order, before that frame is drawn. While a script runs the
clock advances exactly one frame per drawn frame (not by wall time), so a run is reproducible:
a screenshot at frame 20 equals ``capture --frame 20`` of the same scene and changes. The
window closes after the last event (or at ``quit``).
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from noisefx.scene.sections import MAX_FRAME

ACTIONS = ("set", "key", "drag", "scroll", "seek", "pause", "play", "step", "speed",
           "screenshot", "save", "quit")
KEYS = ("Tab", "F12", "Escape", "Space", "W", "A", "S", "D", "Q", "E", "Left", "Right",
        "Ctrl+S")
FLY_KEYS = ("W", "A", "S", "D", "Q", "E")


class ScriptError(Exception):
    """A script that cannot run: one line naming the file and the event."""


@dataclass(frozen=True)
class Event:
    frame: int
    action: str
    value: Any
    hold: int = 1            # frames a key is held (fly keys)
    index: int = 0           # position in the file (1-based), for messages


def _number(value: Any, what: str, lo: float | None = None) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ValueError(f"{what} must be a number, got {value!r}")
    if lo is not None and value < lo:
        raise ValueError(f"{what} must be >= {lo:g}, got {value!r}")
    return float(value)


def _int(value: Any, what: str, lo: int = 0) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < lo:
        raise ValueError(f"{what} must be an integer >= {lo}, got {value!r}")
    return value


def _frame(value: int, what: str) -> int:
    """A frame index no command goes past (:data:`~noisefx.scene.sections.MAX_FRAME`)."""
    if value > MAX_FRAME:
        raise ValueError(f"{what} must be <= {MAX_FRAME:,} (the last frame index), got {value}")
    return value


def _point(value: Any, what: str) -> tuple[float, float]:
    if not isinstance(value, list) or len(value) != 2:
        raise ValueError(f"{what} must be [x, y] in window pixels, got {value!r}")
    return _number(value[0], what), _number(value[1], what)


def _action_value(action: str, value: Any) -> Any:
    if action == "set":
        items = value if isinstance(value, list) else [value]
        if not items or not all(isinstance(v, str) and "=" in v for v in items):
            raise ValueError('set takes "section.key = value" (or a list of them)')
        return tuple(v.replace(" = ", "=", 1).strip() for v in items)
    if action == "key":
        if value not in KEYS:
            raise ValueError(f"key must be one of {', '.join(KEYS)}, got {value!r}")
        return value
    if action == "drag":
        if not isinstance(value, dict) or set(value) - {"from", "to", "button"} \
                or not {"from", "to"} <= set(value):
            raise ValueError("drag takes {from = [x, y], to = [x, y]}")
        if value.get("button", "left") != "left":
            raise ValueError("drag: only the left button drags (it orbits)")
        return _point(value["from"], "drag.from"), _point(value["to"], "drag.to")
    if action == "scroll":
        return _number(value, "scroll")
    if action in ("seek", "step"):
        return _frame(_int(value, action, lo=0 if action == "seek" else 1), action)
    if action == "speed":
        speed = _number(value, "speed", lo=0.0)
        if not 0.0 < speed <= 16.0:
            raise ValueError(f"speed must be in (0, 16], got {value!r}")
        return speed
    if action in ("screenshot", "save"):
        suffix = ".png" if action == "screenshot" else ".toml"
        if not isinstance(value, str) or not value.lower().endswith(suffix):
            raise ValueError(f"{action} takes a path ending in {suffix}, got {value!r}")
        return Path(value)
    if value is not True:                              # pause, play, quit
        raise ValueError(f"{action} takes true, got {value!r}")
    return True


def parse_script(text: str, source: str, fps: float) -> list[Event]:
    """The events of a script, ordered by frame (file order within a frame)."""
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScriptError(f"{source}: TOML syntax error: {exc}") from None
    unknown = set(doc) - {"event"}
    if unknown:
        raise ScriptError(f"{source}: unknown table {sorted(unknown)[0]!r} (a script is a list "
                          "of [[event]] tables)")
    raw = doc.get("event", [])
    if not isinstance(raw, list):
        raise ScriptError(f"{source}: 'event' must be an array of tables ([[event]])")
    events = []
    for i, table in enumerate(raw, start=1):
        where = f"{source}: event {i}"
        try:
            events.append(_event(table, fps, i))
        except ValueError as exc:
            raise ScriptError(f"{where}: {exc}") from None
    return sorted(events, key=lambda e: (e.frame, e.index))


def _event(table: dict[str, Any], fps: float, index: int) -> Event:
    when = [k for k in ("frame", "time") if k in table]
    if len(when) != 1:
        raise ValueError("give exactly one of frame = N or time = T")
    if when[0] == "frame":
        frame = _frame(_int(table["frame"], "frame"), "frame")
    else:
        seconds = _number(table["time"], "time", lo=0.0)
        if not math.isfinite(seconds) or seconds * fps > MAX_FRAME:
            raise ValueError(f"time must be a number of seconds 0..{MAX_FRAME / fps:,.0f} (the "
                             f"last frame {MAX_FRAME:,} at {fps:g} fps), got {seconds!r}")
        frame = round(seconds * fps)
    actions = [k for k in ACTIONS if k in table]
    extra = set(table) - set(ACTIONS) - {"frame", "time", "hold"}
    if extra:
        raise ValueError(f"unknown key {sorted(extra)[0]!r} (actions: {', '.join(ACTIONS)})")
    if len(actions) != 1:
        raise ValueError(f"give exactly one action ({', '.join(ACTIONS)})")
    action = actions[0]
    hold = 1
    if "hold" in table:
        if action != "key" or table["key"] not in FLY_KEYS:
            raise ValueError("hold goes with a fly key (W/A/S/D/Q/E)")
        hold = _int(table["hold"], "hold", lo=1)
    return Event(frame, action, _action_value(action, table[action]), hold, index)


def load_script(path: Path, fps: float) -> list[Event]:
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ScriptError(f"{path}: cannot read the script ({exc.strerror or exc})") from None
    except UnicodeDecodeError as exc:
        raise ScriptError(f"{path}: not UTF-8 text (byte 0x{exc.object[exc.start]:02x} at "
                          f"offset {exc.start}); save the script as UTF-8") from None
    return parse_script(text, str(path), fps)


@dataclass
class ScriptPlayer:
    """Hands out the events due at each frame, once."""

    events: Sequence[Event]
    done: int = 0

    def due(self, frame: int) -> list[Event]:
        """Every event not yet run whose frame is <= ``frame`` (the count of frames drawn),
        in order."""
        out = []
        while self.done < len(self.events) and self.events[self.done].frame <= frame:
            out.append(self.events[self.done])
            self.done += 1
        return out

    @property
    def finished(self) -> bool:
        return self.done >= len(self.events)
