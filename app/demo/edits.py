"""Applying a panel edit to the scene: a new validated :class:`SceneConfig`, or a SceneError.

Every change goes through :func:`noisefx.scene.overrides.apply_values`, the path ``--set``
takes: the key merged into the scene's TOML document and the whole document validated again
(kinds, rules, cross-section rules, asset checks), so the panel can only produce a scene that
the file could have said. A key inside an array of tables (``fire.units[0].size``) is set in
that entry alone, as ``--set fire.units[0].size=...`` does (:func:`set_line` is an edit's
replayable ``--set``); a change of an entry's shape drops the keys the new one does not use
(the file may not write them: ``UsedBy`` rules). Adding and removing entries rewrite the array
from its current entries, each written with the keys its shape uses only.
Errors name the file as ``panel``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from noisefx.demo.widgets import Key, key_text
from noisefx.scene.config import SceneConfig
from noisefx.scene.overrides import apply_values
from noisefx.schema.fields import items_kind, spec_fields, unused_keys
from noisefx.schema.kinds import SceneError
from noisefx.schema.override import Override

LABEL = "panel"


def edit(config: SceneConfig, key: Key, value: Any) -> SceneConfig:
    """``config`` with ``key`` set to ``value`` (None: unset, its default applies), validated;
    raises :class:`SceneError` (one line) when the schema rejects it. The same as ``--set``
    of :func:`set_line` ``(key, value)``."""
    index = next((i for i, part in enumerate(key) if isinstance(part, int)), None)
    if index is not None:
        entries = current(config, key[:index])
        if not 0 <= int(key[index]) < len(entries) or len(key) == index + 1:
            raise SceneError(LABEL, key_text(key), value, "no such entry")
    return apply_values(config, [(list(key), _toml(value))], LABEL)


def set_line(key: Key, value: Any) -> str:
    """A panel edit as the ``--set`` that replays it (``occluders[4].radius=0.2``; what the
    panel's history shows)."""
    return str(Override(tuple(key), _toml(value)))


def add_entry(config: SceneConfig, array: Key) -> SceneConfig:
    """``config`` with one more entry (all defaults) at the end of the array ``array``."""
    return _set_entries(config, array, [*entries_of(config, array), {}])


def remove_entry(config: SceneConfig, array: Key, index: int) -> SceneConfig:
    """``config`` without entry ``index`` of the array ``array`` (the schema's rules decide
    whether the scene may have that few)."""
    entries = entries_of(config, array)
    if not 0 <= index < len(entries):
        raise SceneError(LABEL, key_text((*array, index)), None, "no such entry")
    del entries[index]
    return _set_entries(config, array, entries)


def entries_of(config: SceneConfig, array: Key) -> list[dict[str, Any]]:
    """The entries of an array of tables now, as TOML tables (fresh copies)."""
    return [as_toml(e) for e in current(config, array)]


def current(config: SceneConfig, key: Key) -> Any:
    """The stored value at ``key`` (a section's array for ``("occluders",)``)."""
    section = config.pass_sections()[str(key[0])]
    obj: Any = section
    if len(key) == 1 and items_kind(type(section)) is not None:
        return getattr(section, type(section).ITEMS)
    for part in key[1:]:
        obj = obj[part] if isinstance(part, int) else getattr(obj, part)
    return obj


def _set_entries(config: SceneConfig, array: Key, entries: list[dict[str, Any]]
                 ) -> SceneConfig:
    return apply_values(config, [([str(p) for p in array], entries)], LABEL)


def as_toml(obj: Any) -> Any:
    """A stored value written back as TOML data: a section dataclass as a table of its set
    keys, tuples as arrays, paths as strings (unset keys left out: their defaults apply, and
    so are keys its shape does not use: :func:`~noisefx.schema.fields.unused_keys`)."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        fields = spec_fields(type(obj))
        skip = unused_keys(type(obj), {f.name: getattr(obj, f.name) for f in fields})
        out = {}
        for f in fields:
            value = getattr(obj, f.name)
            if value is not None and f.name not in skip:
                out[f.name] = as_toml(value)
        return out
    return _toml(obj)


def _toml(value: Any) -> Any:
    if isinstance(value, (tuple, list)):
        return [as_toml(v) for v in value]
    if isinstance(value, Path):
        return str(value)
    return value


def allowed_choices(config: SceneConfig, key: Key, choices: Sequence[str]) -> tuple[str, ...]:
    """The ``choices`` of a Choice key that its table's own check accepts (a pass's ``noise``
    table offers some of the registered functions); all of them for any other key."""
    if len(key) < 3 or any(isinstance(p, int) for p in key):
        return tuple(choices)
    parent_key, name = key[:-1], str(key[-1])
    section = config.pass_sections().get(str(key[0]))
    holder: Any = section
    for part in parent_key[1:-1]:
        holder = getattr(holder, str(part))
    spec = next((f.metadata["spec"] for f in spec_fields(type(holder))
                 if f.name == str(parent_key[-1])), None)
    check = getattr(getattr(spec, "kind", None), "check", None)
    if check is None:
        return tuple(choices)
    table = getattr(holder, str(parent_key[-1]))
    return tuple(c for c in choices
                 if not next(iter(check(dataclasses.replace(table, **{name: c}))), None))
