"""A scene written back as TOML (the demo's "Save scene"): it loads to the same validated scene,
so a capture of the saved file at the shown frame equals the screen.

Given the file the scene came from, the original lines are kept - comments included - wherever
their value did not change; a changed key's value is rewritten on its own line (its comment
kept), a key the file lacked is added to its table, and a changed array of tables (the camera
path, fire units, emitters, occluders) is written again whole. Without an original, or when
the merge would not load back to the same scene, the whole scene is written, every key
explicit (but those a solid's or an emitter's shape does not use: the file may not write
them). Either way the text is checked by loading it before it is returned
(:class:`WriteError` when even the full form does not load back the same, e.g. an asset
outside the folders a scene may use).
"""

from __future__ import annotations

import dataclasses
import re
import tomllib
from pathlib import Path
from typing import Any

from noisefx import paths
from noisefx.scene.config import FIXED, SceneConfig
from noisefx.scene.loader import parse_scene
from noisefx.schema.fields import items_kind, unused_keys
from noisefx.schema.kinds import SceneError, toml_literal

_HEADER = re.compile(r"^\s*(\[\[?)\s*([A-Za-z0-9_.]+)\s*\]\]?\s*(#.*)?$")
_KEY = re.compile(r"^(\s*)([A-Za-z0-9_]+)(\s*=\s*)(.*)$")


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


def _lookup(doc: Any, dotted: str) -> Any:
    for part in dotted.split("."):
        if not isinstance(doc, dict) or part not in doc:
            return _MISSING
        doc = doc[part]
    return doc


_MISSING = object()


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, bool) or isinstance(b, bool):
        return a is b
    if isinstance(a, int | float) and isinstance(b, int | float):
        return float(a) == float(b)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    return a == b


def merged_text(config: SceneConfig, original: str, source: Path, base: Path) -> str:
    """The original text with what changed rewritten (see the module docstring)."""
    tomllib.loads(original)                        # a syntax error: the caller falls back
    old = document(parse_scene(original, source, config.specs), base)   # defaults filled in
    new = document(config, base)
    # arrays of tables are compared whole: unchanged -> their lines stay, changed -> rewritten
    out: list[str] = []
    table, array, skipping = "", False, False
    seen_keys: dict[str, set[str]] = {}
    written_arrays: set[str] = set()

    def array_changed(name: str) -> bool:
        return not _same(_lookup(old, name), _lookup(new, name))

    for line in original.split("\n"):
        header = _HEADER.match(line)
        if header:
            array = header[1] == "[["
            table = header[2]
            skipping = array and array_changed(table)
            if skipping:
                if table not in written_arrays:
                    written_arrays.add(table)
                    entries = _lookup(new, table)
                    if entries is _MISSING or entries == []:
                        out.append(f"{table} = []" if "." not in table else "")
                    else:
                        for i, entry in enumerate(entries):
                            out += ([""] if i else []) + _table_lines(table, entry, array=True)
                        out.append("")
                continue
            out.append(line)
            continue
        if skipping:
            continue
        m = _KEY.match(line)
        if m and not array:
            key = m[2]
            comment = _split_comment(m[4])[2]
            seen_keys.setdefault(table, set()).add(key)
            old_value = _lookup(old, f"{table}.{key}" if table else key)
            new_value = _lookup(new, f"{table}.{key}" if table else key)
            if new_value is _MISSING and old_value is not _MISSING:
                continue                          # the key is none now: drop the line
            if not _same(old_value, new_value) and not isinstance(new_value, dict):
                line = f"{m[1]}{key}{m[3]}{toml_literal(new_value)}"
                if comment:
                    line += f"  {comment}"
        out.append(line)
    arrays = {h[2] for line in original.split("\n") if (h := _HEADER.match(line))
              and h[1] == "[["}
    return _add_missing(out, old, new, seen_keys, arrays)


def _split_comment(text: str) -> tuple[str, str, str]:
    """``value  # comment`` -> (value, sep, comment); ``#`` inside a string does not count."""
    in_str = None
    for i, c in enumerate(text):
        if in_str:
            if c == "\\":
                continue
            if c == in_str:
                in_str = None
        elif c in "\"'":
            in_str = c
        elif c == "#":
            return text[:i].rstrip(), "#", text[i:]
    return text.rstrip(), "", ""


def _add_missing(lines: list[str], old: dict, new: dict, seen: dict[str, set[str]],
                 arrays: set[str]) -> str:
    """Keys (and tables) the original lacked, added where they belong."""
    text = "\n".join(lines)
    extra: list[str] = []
    for name, table in new.items():
        if isinstance(table, list):
            if name not in old:
                extra += ["", *(f"{name} = []" for _ in [0] if not table)]
                for entry in table:
                    extra += ["", *_table_lines(name, entry, array=True)]
            continue
        missing = {k: v for k, v in table.items() if k not in seen.get(name, set())
                   and not (isinstance(v, dict) and f"{name}.{k}" in seen)
                   and f"{name}.{k}" not in arrays
                   and not _same(_lookup(old, f"{name}.{k}"), v)}
        if not missing:
            continue
        if name not in old:
            extra += ["", *_table_lines(name, missing)]
        else:
            text = _insert_keys(text, name, missing)
    return text.rstrip("\n") + "\n" + ("\n".join(extra).rstrip() + "\n" if extra else "")


def _insert_keys(text: str, table: str, keys: dict[str, Any]) -> str:
    """Insert ``keys`` after the last key line of ``[table]`` (sub-tables as their own)."""
    lines = text.split("\n")
    start = next((i for i, line in enumerate(lines) if (h := _HEADER.match(line))
                  and h[1] == "[" and h[2] == table), None)
    if start is None:
        return text + "\n" + "\n".join(_table_lines(table, keys)) + "\n"
    end = start + 1
    while end < len(lines) and not _HEADER.match(lines[end]):
        end += 1
    at = end
    while at > start + 1 and not lines[at - 1].strip():
        at -= 1
    plain, nested = _key_lines(table, keys)
    lines[at:at] = plain + nested
    return "\n".join(lines)


def scene_text(config: SceneConfig, path: Path, original: str | None = None) -> str:
    """TOML for ``config`` to be saved at ``path`` that loads back to the same scene."""
    base = path.parent.resolve()
    target = dataclasses.replace(config, source=path.resolve())
    candidates = []
    if original is not None:
        try:
            candidates.append(merged_text(config, original, config.source, base))
        except (tomllib.TOMLDecodeError, KeyError, TypeError, ValueError):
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
