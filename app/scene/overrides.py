"""Overrides: typed :class:`Override` s (the key path and a value, as code in the process
speaks: sweeps, the tuner, the window), ``--set section.key=value`` strings (the edges only:
the command line, scene files, demo scripts; :func:`parse_set` turns one into an
:class:`Override`), the command line's ``--size/--fps/--seed`` and the demo panel's edits
(:func:`apply_values`); all merged into the parsed document and validated again with the
file's checks and messages."""

from __future__ import annotations

import copy
from collections.abc import Mapping, Sequence
from typing import Any

from noisefx.scene.config import SceneConfig, scene_decls
from noisefx.scene.loader import build, context
from noisefx.schema.fields import items_kind, spec_fields, unused_keys
from noisefx.schema.kinds import SceneError, Table, Tables, suggest
from noisefx.schema.override import Override, key_text, parse_override


def apply_overrides(cfg: SceneConfig, overrides: Sequence[Override], label: str = "overrides"
                    ) -> SceneConfig:
    """``cfg`` with every :class:`Override` applied (errors name ``<label>`` as the file)."""
    return _override(cfg, [(list(o.path), o.value) for o in overrides], label)


def parse_set(text: str) -> tuple[list[str | int], object]:
    """``"section.key=value"`` -> (key path, value) (:func:`parse_override`'s rules)."""
    o = parse_override(text)
    return list(o.path), o.value


def apply_sets(cfg: SceneConfig, sets: Sequence[str], label: str = "--set") -> SceneConfig:
    """``cfg`` with ``section.key=value`` strings (the edges: the command line, scripts),
    validated exactly like the file (same kinds, rules and messages; errors name the key and
    ``<label>`` as the file)."""
    return _override(cfg, [parse_set(text) for text in sets], label)



def apply_values(cfg: SceneConfig, items: Sequence[tuple[Sequence[str | int], object]],
                 label: str) -> SceneConfig:
    """``cfg`` with each (key path, TOML-like value) set, validated exactly like ``--set`` and
    the file (errors name ``<label>`` as the file). The value None removes the key (back to
    its default); a path of one name sets a whole array-of-tables section (``occluders``); an
    int in a path is an entry of an array of tables (``("occluders", 4, "radius")``: an index
    past the end is one line naming the array's length), and setting an entry's shape drops
    the keys the new shape does not use."""
    return _override(cfg, [(list(path), value) for path, value in items], label)


def _override(cfg: SceneConfig, items: Sequence[tuple[list[str | int], object]], label: str
              ) -> SceneConfig:
    """``cfg`` with each (key path, value) merged into its TOML document, validated again."""
    if not items:
        return cfg
    raw = copy.deepcopy(_plain(cfg.raw))
    decls = {d.name: d for d in scene_decls(cfg.specs)}
    for path, value in items:
        section = str(path[0])
        if section not in decls:
            near = suggest(section, decls)
            tail = f"did you mean '{near}'?" if near else "sections: " + ", ".join(decls)
            raise SceneError(label, key_text(path), value, f"unknown section; {tail}")
        if decls[section].optional and section not in raw:
            raise SceneError(label, key_text(path), value,
                             f"this scene has no [{section}] table; add one to the scene file "
                             "to build that pass")
        if len(path) == 1:
            if items_kind(decls[section].cls) is None:
                raise SceneError(label, section, value, "expected section.key")
            raw[section] = value                    # [[occluders]]: the whole array
            continue
        table = _holder(raw, path, value, label)
        if value is None:
            table.pop(str(path[-1]), None)
        else:
            table[str(path[-1])] = value
            if isinstance(path[-2], int):           # an entry's own key: maybe its shape
                _drop_unused(table, _table_class(decls[section].cls, path), str(path[-1]))
    return build(raw, context(cfg.source, label), cfg.source, cfg.specs)


def _holder(raw: dict[str, Any], path: Sequence[str | int], value: object, label: str
            ) -> dict[str, Any]:
    """The table of the document that holds ``path``'s last key (tables made on the way;
    an index must name an entry of an array of tables that is there)."""
    node: Any = raw
    for n, part in enumerate(path[:-1]):
        where = key_text(path[:n])
        if isinstance(part, int):
            if not isinstance(node, list):
                raise SceneError(label, key_text(path), value, f"{where} is not an array of "
                                 "tables")
            if part >= len(node):
                count = f"{len(node)} entr{'y' if len(node) == 1 else 'ies'}"
                raise SceneError(label, key_text(path), value, f"{where} has {count}")
            node = node[part]
            continue
        if isinstance(node, list):
            raise SceneError(label, key_text(path), value, f"{where} is an array of tables: "
                             f"name an entry by its index, e.g. {where}[0].{part}")
        sub = node.get(part)
        if sub is None:
            sub = node.setdefault(part, [] if isinstance(path[n + 1], int) else {})
        node = sub
        if not isinstance(node, dict | list):
            raise SceneError(label, key_text(path), value, f"{part} is not a table")
    if isinstance(node, list):
        where = key_text(path[:-1])
        raise SceneError(label, key_text(path), value, f"{where} is an array of tables: name "
                         f"an entry by its index, e.g. {where}[0].{path[-1]}")
    return node


def _table_class(cls: type, path: Sequence[str | int]) -> type | None:
    """The section class of the table holding ``path``'s last key (an entry's class inside
    an array of tables), or None where the path leaves the schema (validation says why)."""
    items = items_kind(cls)
    for part in path[1:-1]:
        if isinstance(part, int):
            continue
        if items is not None:                     # the section is its array: entries
            cls, items = items.cls, None
        kind = next((f.metadata["spec"].kind for f in spec_fields(cls) if f.name == part),
                    None)
        if not isinstance(kind, Table | Tables):
            return None
        cls = kind.cls
    if items is not None and len(path) > 2:
        cls = items.cls
    return cls


def _drop_unused(table: dict[str, Any], cls: type | None, keep: str) -> None:
    """A new shape drops the keys it does not use (the file may not write them: ``UsedBy``
    rules), but the one just set."""
    if cls is not None:
        for unused in unused_keys(cls, table) - {keep}:
            table.pop(unused, None)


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
