"""Saving keeps the file's words (noisefx.scene.writer on tomlkit), over every bundled scene and
one edit of each kind - a scalar, a key of a nested table, a key of an array entry
(``fire.units``, ``particles.emitters``, ``[[occluders]]``), an added entry, a removed entry:
the written text differs from the original only in the edited line or entry (the texts are
diffed), loads back to the edited scene, and every comment of the original survives (but
those of a removed entry)."""

from __future__ import annotations

import difflib
import re
import tomllib
from pathlib import Path
from typing import Any

import pytest

from noisefx.demo.edits import edit, entries_of, remove_entry
from noisefx.scene.config import SceneConfig
from noisefx.scene.loader import bundled_scenes, load_scene, parse_scene
from noisefx.scene.overrides import apply_values
from noisefx.scene.writer import scene_text

HEADER = re.compile(r"^\s*(\[\[?)\s*([A-Za-z0-9_.]+)\s*\]\]?")
ARRAYS = (("fire", "units"), ("particles", "emitters"), ("occluders",))
KINDS = ("scalar", "nested", "entry", "added", "removed")


def _same(a: SceneConfig, b: SceneConfig) -> bool:
    return (a.render, a.camera, a.light, dict(a.passes)) == (b.render, b.camera, b.light,
                                                            dict(b.passes))


def _tables(lines: list[str]) -> list[tuple[str, bool, int, int]]:
    """(name, is an array entry, first line, end line) of every table in the file; a table
    ends before the next header, its trailing blank and comment-only lines left out."""
    heads = [(i, m[2], m[1] == "[[") for i, line in enumerate(lines)
             if (m := HEADER.match(line))]
    out = []
    for n, (i, name, array) in enumerate(heads):
        end = heads[n + 1][0] if n + 1 < len(heads) else len(lines)
        while end > i + 1 and (not lines[end - 1].strip()
                               or lines[end - 1].lstrip().startswith("#")):
            end -= 1
        out.append((name, array, i, end))
    return out


def _table_span(lines: list[str], name: str) -> tuple[int, int]:
    return next((lo, hi) for n, arr, lo, hi in _tables(lines) if n == name and not arr)


def _entry_span(lines: list[str], name: str, index: int) -> tuple[int, int]:
    spans = [(lo, hi) for n, arr, lo, hi in _tables(lines) if n == name and arr]
    return spans[index]


def _key_line(lines: list[str], span: tuple[int, int], key: str) -> tuple[int, int]:
    """The span of ``key``'s line inside ``span`` (the whole span when the key is absent:
    it is added there)."""
    for i in range(*span):
        if re.match(rf"^\s*{key}\s*=", lines[i]):
            return i, i + 1
    return span


def _check_diff(original: str, text: str, allowed: tuple[int, int]) -> None:
    """Every difference lies within the original's lines ``allowed`` (an insertion at its
    ends counts as inside), blank lines at its edges included: the texts share every line
    before it and every line after it."""
    a, b = original.splitlines(), text.splitlines()
    lo, hi = allowed
    while lo > 0 and not a[lo - 1].strip():
        lo -= 1
    while hi < len(a) and not a[hi].strip():
        hi += 1
    head = 0
    while head < min(len(a), len(b)) and a[head] == b[head]:
        head += 1
    tail = 0
    while tail < min(len(a), len(b)) - head and a[-1 - tail] == b[-1 - tail]:
        tail += 1
    assert a != b, "nothing changed"
    assert lo <= head and len(a) - tail <= hi, (
        f"lines {head}-{len(a) - tail} changed, outside {allowed}:\n"
        + "\n".join(difflib.unified_diff(a, b, lineterm="", n=1)))


def _comments(text: str) -> list[str]:
    return [line[line.index("#"):].strip() for line in text.splitlines()
            if "#" in line and not line.lstrip().startswith(('"', "'"))
            and '"#' not in line]


def _scaled(value: Any) -> Any:
    if isinstance(value, list):
        return [round(v * 0.9 + 0.01, 4) for v in value]
    return round(value * 0.9 + 0.01, 4)


def _float_key(table: dict[str, Any]) -> str | None:
    """A key of ``table`` holding a float or a list of floats (not a time: keyframes must
    stay in order)."""
    for key, value in table.items():
        if key == "time":
            continue
        if isinstance(value, float) or (isinstance(value, list) and value
                                        and all(isinstance(v, float) for v in value)):
            return key
    return None


def _doc(config: SceneConfig) -> dict[str, Any]:
    return tomllib.loads(config.source.read_text())


def _array(doc: dict[str, Any], path: tuple[str, ...]) -> list[dict[str, Any]] | None:
    node: Any = doc
    for part in path:
        node = node.get(part) if isinstance(node, dict) else None
    return node if isinstance(node, list) and node else None


def _edit(kind: str, config: SceneConfig, lines: list[str]
          ) -> tuple[SceneConfig, tuple[int, int]] | None:
    """``config`` with one edit of ``kind``, and the original's lines it may change."""
    doc = _doc(config)
    if kind == "scalar":
        value = doc["light"].get("intensity", 1.0) * 1.25
        span = _key_line(lines, _table_span(lines, "light"), "intensity")
        return apply_values(config, [(["light", "intensity"], value)], "test"), span
    if kind == "nested":
        for section, table in doc.items():
            for sub, inner in (table.items() if isinstance(table, dict) else ()):
                key = _float_key(inner) if isinstance(inner, dict) else None
                if key is not None and f"{section}.{sub}" in config.source.read_text():
                    changed = apply_values(config, [([section, sub, key], _scaled(inner[key]))],
                                           "test")
                    span = _key_line(lines, _table_span(lines, f"{section}.{sub}"), key)
                    return changed, span
        return None
    for path in ARRAYS:
        entries = _array(doc, path)
        if entries is None:
            continue
        name = ".".join(path)
        if kind == "entry":
            last = len(entries) - 1
            key = _float_key(entries[last])
            if key is None:
                continue
            changed = edit(config, (*path, last, key), _scaled(entries[last][key]))
            return changed, _key_line(lines, _entry_span(lines, name, last), key)
        if kind == "added":
            now = entries_of(config, path)
            key = _float_key(now[0])
            extra = dict(now[0], **{key: _scaled(now[0][key])}) if key else dict(now[0])
            changed = apply_values(config, [(list(path), [*now, extra])], "test")
            end = _entry_span(lines, name, len(entries) - 1)[1]
            return changed, (end, end)
        if kind == "removed" and len(entries) > 1:
            return remove_entry(config, path, 0), _entry_span(lines, name, 0)
    return None


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("name", bundled_scenes())
def test_an_edit_changes_only_its_lines_and_keeps_every_comment(name: str, kind: str) -> None:
    config = load_scene(name)
    original = config.source.read_text()
    lines = original.splitlines()
    made = _edit(kind, config, lines)
    if made is None:
        pytest.skip(f"{name} has nothing to edit of the kind {kind!r}")
    changed, span = made
    path = config.source.parent / "saved.toml"      # beside it: asset paths stay as written
    text = scene_text(changed, path, original)
    _check_diff(original, text, span)
    kept = _comments("\n".join(lines[:span[0]] + lines[span[1]:])) if kind == "removed" \
        else _comments(original)
    missing = [c for c in kept if c not in text]
    assert not missing, missing
    assert _same(parse_scene(text, path, config.specs), changed)


def test_editing_one_stone_keeps_all_the_occluder_comments(tmp_path: Path) -> None:
    """The issue's case: one stone's radius in the campfire; every ``[[occluders]]`` comment
    stays and no default key (``rotation``, ``on_ground``) is written in."""
    config = load_scene("fire_campfire")
    original = config.source.read_text()
    changed = edit(config, ("occluders", 4, "radius"), 0.2)
    text = scene_text(changed, tmp_path / "campfire.toml", original)
    diff = [d for d in difflib.ndiff(original.splitlines(), text.splitlines())
            if d.startswith(("+ ", "- "))]
    assert diff == ["- radius = 0.12", "+ radius = 0.2"], diff
    assert text.count("[[occluders]]  ") == original.count("[[occluders]]  ") == 6
