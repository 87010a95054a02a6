"""A scene written back as TOML (the demo's "Save scene", ``noisefx tune --out``): it loads to
the same validated scene, so a capture of the saved file at the shown frame equals the screen.

Given the file the scene came from, the file is edited in place with tomlkit: every comment and
blank line stays, inside arrays of tables too. Only a key whose value changed is rewritten, on
its own line; its trailing comment is kept and starts at the column it started at before (two
spaces after the value when the value grew past it). The comment is the user's words and is
kept even when it no longer fits the value (``integrator = "rk4"  # midpoint``): the writer
cannot know what a comment means. A key the file lacks is added to its table only when its value
is not the default; a key set back to none, or one a new shape does not use, is removed. An
array of tables (the camera path, fire units, emitters, occluders) is compared entry by entry:
an unchanged entry's lines stay as they are, a changed one is edited key by key, an added one is
written with the keys not at their defaults, a removed one takes only its own lines. Without an
original, or when the edited file would not load back to the same scene, the whole scene is
written, every key explicit (but those a solid's or an emitter's shape does not use: the file
may not write them). Either way the text is checked by loading it before it is returned
(:class:`WriteError` when even the full form does not load back the same, e.g. an asset
outside the folders a scene may use).
"""

from __future__ import annotations

import dataclasses
import difflib
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import tomlkit
from tomlkit.exceptions import TOMLKitError
from tomlkit.items import AoT

from noisefx import paths
from noisefx.scene.config import FIXED, SceneConfig
from noisefx.scene.loader import parse_scene
from noisefx.schema.fields import items_kind, spec_fields, unused_keys
from noisefx.schema.kinds import REQUIRED, SceneError, Tables, toml_literal


class WriteError(Exception):
    """The scene cannot be written so that it loads back the same: one line."""


def _plain(value: Any, base: Path) -> Any:
    """A validated value in TOML form (tuples as lists, tables as dicts, paths as strings;
    a table without the keys its shape does not use, which a file may not write)."""
    if isinstance(value, Path):
        return _path_text(value, base)
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        fields = dataclasses.fields(value)
        skip = unused_keys(type(value), {f.name: getattr(value, f.name) for f in fields})
        return {f.name: _plain(getattr(value, f.name), base) for f in fields
                if getattr(value, f.name) is not None and f.name not in skip}
    if isinstance(value, list | tuple):
        return [_plain(v, base) for v in value]
    return value


def _path_text(path: Path, base: Path) -> str:
    for root in (base, paths.ASSETS_ROOT):
        try:
            return path.resolve().relative_to(root.resolve()).as_posix()
        except ValueError:
            continue
    return str(path)


def document(config: SceneConfig, base: Path) -> dict[str, Any]:
    """The whole scene as a TOML document (every key explicit); ``base`` is the folder the
    file will live in (asset paths are written relative to it or to the bundled assets)."""
    doc: dict[str, Any] = {}
    for decl in FIXED:
        doc[decl.name] = _plain(getattr(config, decl.name), base)
    for name, settings in config.passes.items():
        if items_kind(type(settings)) is not None:
            doc[name] = _plain(getattr(settings, type(settings).ITEMS), base)
        else:
            doc[name] = _plain(settings, base)
    return doc


def _key_lines(prefix: str, table: dict[str, Any]) -> tuple[list[str], list[str]]:
    """A table's ``key = value`` lines, and its sub-tables' lines (``[prefix.key]``,
    ``[[prefix.key]]``), to follow them."""
    plain: list[str] = []
    nested: list[str] = []
    for key, value in table.items():
        if isinstance(value, dict):
            nested += ["", *_table_lines(f"{prefix}.{key}", value)]
        elif isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
            for entry in value:
                nested += ["", *_table_lines(f"{prefix}.{key}", entry, array=True)]
        else:
            plain.append(f"{key} = {toml_literal(value)}")
    return plain, nested


def _table_lines(prefix: str, table: dict[str, Any], array: bool = False) -> list[str]:
    """``[prefix]`` (or ``[[prefix]]``) with its plain keys, then its sub-tables."""
    plain, nested = _key_lines(prefix, table)
    return [f"[[{prefix}]]" if array else f"[{prefix}]", *plain, *nested]


def full_text(config: SceneConfig, base: Path) -> str:
    """The whole scene as TOML, every key explicit: the form written when there is no
    original to edit (or the edited one would not load back the same)."""
    lines = [f"# {config.source.name if config.source else 'scene'}: written by noisefx "
             "(every key explicit)"]
    for name, table in document(config, base).items():
        if isinstance(table, list):
            lines += ["", f"{name} = []"] if not table else []
            for entry in table:
                lines += ["", *_table_lines(name, entry, array=True)]
        else:
            lines += ["", *_table_lines(name, table)]
    return "\n".join(lines) + "\n"


def _spec_default(f: dataclasses.Field[Any], base: Path) -> Any:
    """A field's default in TOML form (``_NONE`` when it has none: required, or supplied by
    the code using it)."""
    default = f.metadata["spec"].default
    return _NONE if default is None or default is REQUIRED else _plain(default, base)


_NONE = object()


def _minimal(obj: Any, base: Path) -> dict[str, Any]:
    """A table (a section, an entry) as TOML with only the keys not at their defaults (and
    none its shape does not use): what a new table is written with."""
    values = {f.name: getattr(obj, f.name) for f in spec_fields(type(obj))}
    skip = unused_keys(type(obj), values)
    out: dict[str, Any] = {}
    for f in spec_fields(type(obj)):
        value = values[f.name]
        if value is None or f.name in skip:
            continue
        if _is_table(value):
            inner = _minimal(value, base)
            if inner:
                out[f.name] = inner
        elif isinstance(f.metadata["spec"].kind, Tables):
            if value:
                out[f.name] = [_minimal(v, base) for v in value]
        elif not _same(_plain(value, base), _spec_default(f, base)):
            out[f.name] = _plain(value, base)
    return out


def _is_table(value: Any) -> bool:
    return dataclasses.is_dataclass(value) and not isinstance(value, type)


def _same(a: Any, b: Any) -> bool:
    """TOML values equal as the scene reads them (``1`` and ``1.0`` alike, ``true`` not 1)."""
    if isinstance(a, bool) or isinstance(b, bool):
        return a is b
    if isinstance(a, int | float) and isinstance(b, int | float):
        return float(a) == float(b)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    return a == b


def _toml_item(value: Any) -> Any:
    """A TOML value (a key's, never a table) as a tomlkit item, spelled as the reference
    spells values (:func:`~noisefx.schema.kinds.toml_literal`)."""
    if isinstance(value, dict):
        return _new_table(value)
    return tomlkit.value(toml_literal(value))


def _new_table(keys: dict[str, Any], blank_before: bool = False) -> Any:
    """A new tomlkit table of ``keys`` (sub-tables and arrays of tables as their own)."""
    table = tomlkit.table()
    if blank_before:
        table.trivia.indent = "\n"
    for key, value in keys.items():
        if isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
            table.add(key, _new_aot(value))
        else:
            table.add(key, _toml_item(value))
    return table


def _new_aot(entries: list[dict[str, Any]]) -> Any:
    aot = tomlkit.aot()
    for entry in entries:
        aot.append(_new_table(entry))
    return aot


def _replace(container: Any, key: str, value: Any) -> None:
    """Set an existing key's value in place: its trailing comment kept, at the column it
    started at before (or two spaces after a value too long for that)."""
    old = container[key]
    old_text = old.as_string()
    container[key] = _toml_item(value)
    new = container[key]
    trivia = getattr(new, "trivia", None)
    if trivia is not None and trivia.comment:
        room = len(trivia.comment_ws) + len(old_text) - len(new.as_string())
        trivia.comment_ws = " " * (room if room >= 1 else 2)


def _merge_table(container: Any, old: Any, new: Any, base: Path) -> None:
    """Bring the tomlkit table ``container`` (read as ``old``) to ``new``: only the keys whose
    value changed are touched."""
    new_values = {f.name: getattr(new, f.name) for f in spec_fields(type(new))}
    unused = unused_keys(type(new), new_values)
    for f in spec_fields(type(new)):
        key, nv, ov = f.name, new_values[f.name], getattr(old, f.name)
        if _same(_plain(nv, base), _plain(ov, base)) and (nv is None) == (ov is None) \
                and not (key in unused and key in container):
            continue
        if key in unused or nv is None:
            if key in container:
                del container[key]
            continue
        if isinstance(f.metadata["spec"].kind, Tables):
            _merge_array(container, key, ov, nv, base)
        elif _is_table(nv) and key in container and hasattr(container[key], "items"):
            _merge_table(container[key], ov, nv, base)
        elif _is_table(nv):
            inner = _minimal(nv, base)
            if inner:
                container.add(key, _new_table(inner, blank_before=True))
        elif key in container:
            _replace(container, key, _plain(nv, base))
        elif not _same(_plain(nv, base), _spec_default(f, base)):
            container.add(key, _toml_item(_plain(nv, base)))


def _merge_array(container: Any, key: str, old: Sequence[Any], new: Sequence[Any],
                 base: Path) -> None:
    """An array of tables brought to ``new`` entry by entry: unchanged entries untouched, a
    changed one merged key by key, an added one written (its keys not at their defaults), a
    removed one deleted - each with its own lines only."""
    if key not in container or not isinstance(container[key], AoT) or not new:
        if new:
            container[key] = _new_aot([_minimal(e, base) for e in new])
        elif key in container:
            del container[key]
        return
    aot = container[key]
    keyed = [repr(_plain(e, base)) for e in old], [repr(_plain(e, base)) for e in new]
    ops = difflib.SequenceMatcher(None, *keyed, autojunk=False).get_opcodes()
    for tag, i1, i2, j1, j2 in reversed(ops):      # from the end: indices stay valid
        if tag == "equal":
            continue
        pairs = min(i2 - i1, j2 - j1)
        for i in range(i2 - 1, i1 + pairs - 1, -1):
            del aot[i]
        for n in range(j1 + pairs, j2):
            _insert_entry(aot, i1 + pairs + n - (j1 + pairs), _minimal(new[n], base))
        for n in range(pairs):
            _merge_table(aot[i1 + n], old[i1 + n], new[j1 + n], base)


def _insert_entry(aot: Any, at: int, keys: dict[str, Any]) -> None:
    """A new entry at index ``at`` of an array of tables, a blank line between it and its
    neighbours as between the others."""
    table = _new_table(keys)
    before = aot[at - 1] if at > 0 else None
    if before is not None and before.as_string().endswith("\n\n"):
        table.add(tomlkit.nl())                 # the blank line moves below the new entry
    else:
        table.trivia.indent = "\n"
    aot.insert(at, table)


def merged_text(config: SceneConfig, original: str, source: Path, base: Path) -> str:
    """The original text with what changed rewritten (see the module docstring)."""
    doc = tomlkit.parse(original)                  # a syntax error: the caller falls back
    old = parse_scene(original, source, config.specs)
    for decl in FIXED:
        _merge_section(doc, decl.name, getattr(old, decl.name), getattr(config, decl.name),
                       base)
    for name in [*old.passes, *(n for n in config.passes if n not in old.passes)]:
        _merge_section(doc, name, old.passes.get(name), config.passes.get(name), base)
    text = tomlkit.dumps(doc)
    return text.rstrip("\n") + "\n" if original.endswith("\n") else text


def _merge_section(doc: Any, name: str, old: Any, new: Any, base: Path) -> None:
    """One section of the document brought from ``old`` to ``new`` (either may be None:
    the section added or dropped)."""
    if new is None:
        if name in doc:
            del doc[name]
        return
    items = getattr(type(new), "ITEMS", None)
    if items is not None:                          # [[occluders]]: the section is the array
        _merge_array(doc, name, getattr(old, items) if old is not None else (),
                     getattr(new, items), base)
    elif old is None or name not in doc:
        doc.add(name, _new_table(_minimal(new, base), blank_before=True))
    else:
        _merge_table(doc[name], old, new, base)


def scene_text(config: SceneConfig, path: Path, original: str | None = None) -> str:
    """TOML for ``config`` to be saved at ``path`` that loads back to the same scene."""
    base = path.parent.resolve()
    target = dataclasses.replace(config, source=path.resolve())
    candidates = []
    if original is not None:
        try:
            candidates.append(merged_text(config, original, config.source, base))
        except (TOMLKitError, SceneError, KeyError, TypeError, ValueError):
            pass
    candidates.append(full_text(config, base))
    why = ""
    for text in candidates:
        try:
            loaded = parse_scene(text, target.source, config.specs)
        except SceneError as exc:
            why = str(exc)
            continue
        if _equal(loaded, target):
            return text
        why = "it would load as another scene"
    raise WriteError(f"cannot write the scene to {path}: {why}")


def _equal(a: SceneConfig, b: SceneConfig) -> bool:
    return (a.render, a.camera, a.light, dict(a.passes)) == (b.render, b.camera, b.light,
                                                            dict(b.passes))
