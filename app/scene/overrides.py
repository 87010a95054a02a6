"""Overrides: typed :class:`Override` s (the key path and a value, as code in the process
speaks: sweeps, the tuner, the window), ``--set section.key=value`` strings (the edges only:
the command line, scene files, demo scripts; :func:`parse_set` turns one into an
:class:`Override`), the command line's ``--size/--fps/--seed`` and the demo panel's edits
(:func:`apply_values`); all merged into the parsed document and validated again with the
file's checks and messages."""

from __future__ import annotations

import copy
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from noisefx.scene.config import SceneConfig, scene_decls
from noisefx.scene.loader import build, context
from noisefx.schema.fields import items_kind
from noisefx.schema.kinds import SceneError, suggest, toml_literal


@dataclass(frozen=True)
class Override:
    """One scene key set to a value: ``Override(("fire", "steps"), 64)``. Applied by
    :func:`apply_overrides`, validated exactly like the file (kinds, rules, messages); the
    value None removes the key (back to its default). ``str()`` is the ``--set`` spelling."""

    path: tuple[str, ...]
    value: object

    @classmethod
    def at(cls, dotted: str, value: object) -> Override:
        """``Override.at("fire.steps", 64)``: the path from a dotted key."""
        return cls(tuple(dotted.split(".")), value)

    def __str__(self) -> str:
        return f"{'.'.join(self.path)}={toml_literal(self.value)}"


def apply_overrides(cfg: SceneConfig, overrides: Sequence[Override], label: str = "overrides"
                    ) -> SceneConfig:
    """``cfg`` with every :class:`Override` applied (errors name ``<label>`` as the file)."""
    return _override(cfg, [(list(o.path), o.value) for o in overrides], label)


def parse_set(text: str) -> tuple[list[str], object]:
    """``"section.key=value"`` -> (key path, value). The value is read as a TOML value
    (``2``, ``true``, ``[256, 144]``, ``"x"``); anything that is not one is a plain string, so
    ``fire.variant=flow_turbulence3`` works without quotes."""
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
    return [p.strip() for p in parts], value


def apply_sets(cfg: SceneConfig, sets: Sequence[str], label: str = "--set") -> SceneConfig:
    """``cfg`` with ``section.key=value`` strings (the edges: the command line, scripts),
    validated exactly like the file (same kinds, rules and messages; errors name the key and
    ``<label>`` as the file)."""
    return _override(cfg, [parse_set(text) for text in sets], label)


def override_of(text: str) -> Override:
    """``"section.key=value"`` as an :class:`Override` (:func:`parse_set`'s rules)."""
    path, value = parse_set(text)
    return Override(tuple(path), value)


def apply_values(cfg: SceneConfig, items: Sequence[tuple[Sequence[str], object]],
                 label: str) -> SceneConfig:
    """``cfg`` with each (key path, TOML-like value) set, validated exactly like ``--set`` and
    the file (errors name ``<label>`` as the file). The value None removes the key (back to
    its default); a path of one name sets a whole array-of-tables section (``occluders``)."""
    return _override(cfg, [(list(path), value) for path, value in items], label)


def _override(cfg: SceneConfig, items: Sequence[tuple[list[str], object]], label: str
              ) -> SceneConfig:
    """``cfg`` with each (key path, value) merged into its TOML document, validated again."""
    if not items:
        return cfg
    raw = copy.deepcopy(_plain(cfg.raw))
    decls = {d.name: d for d in scene_decls(cfg.specs)}
    for path, value in items:
        section = path[0]
        if section not in decls:
            near = suggest(section, decls)
            tail = f"did you mean '{near}'?" if near else "sections: " + ", ".join(decls)
            raise SceneError(label, ".".join(path), value, f"unknown section; {tail}")
        if decls[section].optional and section not in raw:
            raise SceneError(label, ".".join(path), value,
                             f"this scene has no [{section}] table; add one to the scene file "
                             "to build that pass")
        if len(path) == 1:
            if items_kind(decls[section].cls) is None:
                raise SceneError(label, section, value, "expected section.key")
            raw[section] = value                    # [[occluders]]: the whole array
            continue
        table = raw.setdefault(section, {})
        if not isinstance(table, dict):
            raise SceneError(label, ".".join(path), value,
                             f"[[{section}]] is an array of tables: change its entries in the "
                             "scene file")
        for part in path[1:-1]:
            sub = table.get(part)
            table = table.setdefault(part, {}) if sub is None else sub
            if not isinstance(table, dict):
                raise SceneError(label, ".".join(path), value, f"{part} is not a table")
        if value is None:
            table.pop(path[-1], None)
        else:
            table[path[-1]] = value
    return build(raw, context(cfg.source, label), cfg.source, cfg.specs)


def _plain(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {k: _plain(v) for k, v in value.items()}
    return value


def with_overrides(cfg: SceneConfig, *, size: tuple[int, int] | None = None,
                   fps: float | None = None, seed: int | None = None) -> SceneConfig:
    """``cfg`` with ``[render]`` values replaced (e.g. from the command line), validated like
    file values; errors name ``render.<key>`` and the file as ``<source> (override)``."""
    items = [(["render", k], v) for k, v in (("size", size), ("fps", fps), ("seed", seed))
             if v is not None]
    return _override(cfg, items, label=f"{cfg.source} (override)")
