"""A typed override of one scene key: :class:`Override`, what code inside the process passes
(sweeps, the tuner, the window). Strings (``--set section.key=value``) are for the edges only
- the command line, scene files, demo scripts - and :func:`parse_override` reads one. Applying
overrides to a scene is the scene layer's (:func:`noisefx.scene.overrides.apply_overrides`),
which validates them exactly like the file."""

from __future__ import annotations

import re
import tomllib
from dataclasses import dataclass

from noisefx.schema.kinds import SceneError, toml_literal

__all__ = ["Override", "key_text", "parse_key", "parse_override"]

_PART = re.compile(r"\s*([A-Za-z0-9_]+)\s*((?:\[\s*[0-9]+\s*\]\s*)*)$")
_INDEX = re.compile(r"\[\s*([0-9]+)\s*\]")


@dataclass(frozen=True)
class Override:
    """One scene key set to a value: ``Override(("fire", "steps"), 64)``; an int in the path
    is an entry of an array of tables (``("occluders", 4, "radius")``); the value None
    removes the key (back to its default). ``str()`` is its ``--set`` spelling
    (``occluders[4].radius=0.2``)."""

    path: tuple[str | int, ...]
    value: object

    @classmethod
    def at(cls, dotted: str, value: object) -> Override:
        """``Override.at("fire.steps", 64)``, ``Override.at("fire.units[1].size", 1.2)``: the
        path from a dotted key (indices in brackets)."""
        return cls(parse_key(dotted), value)

    @property
    def key(self) -> str:
        """The path as a dotted key: ``particles.emitters[0].rate``."""
        return key_text(self.path)

    def __str__(self) -> str:
        return f"{self.key}={toml_literal(self.value)}"


def key_text(path: tuple[str | int, ...] | list[str | int]) -> str:
    """``("fire", "units", 0, "size")`` -> ``"fire.units[0].size"``."""
    text = ""
    for part in path:
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else part)
    return text


def parse_key(dotted: str) -> tuple[str | int, ...]:
    """``"particles.emitters[0].rate"`` -> ``("particles", "emitters", 0, "rate")``; a key
    that is not names (each maybe with ``[N]`` indices) joined by dots is a ValueError."""
    path: list[str | int] = []
    for part in dotted.split("."):
        m = _PART.match(part)
        if m is None:
            raise ValueError(dotted)
        path.append(m[1])
        path += [int(i) for i in _INDEX.findall(m[2])]
    return tuple(path)


def parse_override(text: str) -> Override:
    """``"section.key=value"`` as an :class:`Override`; an entry of an array of tables is
    addressed by its index (``particles.emitters[0].rate=3000``, ``occluders[4].radius=0.2``).
    The value is read as a TOML value (``2``, ``true``, ``[256, 144]``, ``"x"``); anything
    that is not one is a plain string, so ``fire.variant=flow_turbulence3`` works without
    quotes. A malformed line is a one-line :class:`~noisefx.schema.kinds.SceneError`."""
    key, sep, value_text = text.partition("=")
    try:
        path = parse_key(key.strip()) if sep and all(p.strip() for p in key.split(".")) \
            else ()
    except ValueError:
        raise SceneError("--set", key.strip(), value_text, "keys are names like sky.sun_size, "
                         "an entry of an array of tables by its index: "
                         "particles.emitters[0].rate") from None
    if len(path) < 2 or isinstance(path[-1], int):
        raise SceneError("--set", "", text, "expected section.key=value, e.g. sky.sun_size=2 "
                         "or occluders[0].radius=0.5")
    try:
        value = tomllib.loads(f"v = {value_text.strip()}")["v"]
    except tomllib.TOMLDecodeError:
        value = value_text.strip()
    return Override(path, value)
