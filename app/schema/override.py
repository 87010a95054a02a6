"""A typed override of one scene key: :class:`Override`, what code inside the process passes
(sweeps, the tuner, the window). Strings (``--set section.key=value``) are for the edges only
- the command line, scene files, demo scripts - and :func:`parse_override` reads one. Applying
overrides to a scene is the scene layer's (:func:`noisefx.scene.overrides.apply_overrides`),
which validates them exactly like the file."""

from __future__ import annotations

import tomllib
from dataclasses import dataclass

from noisefx.schema.kinds import SceneError, toml_literal

__all__ = ["Override", "parse_override"]


@dataclass(frozen=True)
class Override:
    """One scene key set to a value: ``Override(("fire", "steps"), 64)``; the value None
    removes the key (back to its default). ``str()`` is its ``--set`` spelling."""

    path: tuple[str, ...]
    value: object

    @classmethod
    def at(cls, dotted: str, value: object) -> Override:
        """``Override.at("fire.steps", 64)``: the path from a dotted key."""
        return cls(tuple(dotted.split(".")), value)

    def __str__(self) -> str:
        return f"{'.'.join(self.path)}={toml_literal(self.value)}"


def parse_override(text: str) -> Override:
    """``"section.key=value"`` as an :class:`Override`. The value is read as a TOML value
    (``2``, ``true``, ``[256, 144]``, ``"x"``); anything that is not one is a plain string, so
    ``fire.variant=flow_turbulence3`` works without quotes. A malformed line is a one-line
    :class:`~noisefx.schema.kinds.SceneError`."""
    key, sep, value_text = text.partition("=")
    parts = key.strip().split(".")
    if not sep or len(parts) < 2 or not all(p.strip() for p in parts):
        raise SceneError("--set", "", text, "expected section.key=value, e.g. sky.sun_size=2")
    if any(not p.replace("_", "").isalnum() for p in parts):
        raise SceneError("--set", key.strip(), value_text, "keys are names like sky.sun_size "
                         "(arrays of tables such as camera.path cannot be set one entry at a "
                         "time)")
    try:
        value = tomllib.loads(f"v = {value_text.strip()}")["v"]
    except tomllib.TOMLDecodeError:
        value = value_text.strip()
    return Override(tuple(p.strip() for p in parts), value)
