"""GLSL loader: ``#include`` resolution, define injection, ``#line`` mapping, program cache.

Preprocessing is plain string work (testable without a GPU):

* ``#include "lib/x.glsl"`` is resolved relative to the glsl root; each file is pasted at most once
  per program stage (include-once, like ``#pragma once``); nested includes work; a cycle is an
  error naming the chain.
* Defines are inserted right after ``#version``.
* ``#line L N`` is emitted before and after every included file, so the driver reports
  ``N:L`` where N indexes :attr:`Preprocessed.files`. :func:`map_driver_log` turns that back into
  ``file:line`` and :class:`ShaderCache` re-raises driver errors as :class:`ShaderError`.

GLSL >= 3.30 semantics are assumed: ``#line L`` makes the *next* line number L. Mesa sometimes
reports source number 0 for errors inside an included file, so the file index is also encoded in
the line number (``index * LINE_STRIDE + line``); the mapping trusts that over the source number.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from noisefx import paths

Define = str | int | float | bool
LINE_STRIDE = 10000  # lines per file in the encoded #line numbers; files must be shorter
_INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"\s*(//.*)?$')
_ANY_INCLUDE = re.compile(r"^\s*#\s*include\b")
_VERSION = re.compile(r"^\s*#\s*version\b")
_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
# Mesa: "0:12(5): error: ..."   NVIDIA: "0(12) : error C1008: ..."   AMD: "ERROR: 0:12: ..."
_LOG_LOCATIONS = (
    re.compile(r"(?P<src>\d+):(?P<line>\d+)\(\d+\)"),
    re.compile(r"(?P<src>\d+)\((?P<line>\d+)\)"),
    re.compile(r"ERROR:\s*(?P<src>\d+):(?P<line>\d+)"),
)


class ShaderError(Exception):
    """A shader could not be preprocessed or compiled; the message names file:line."""

    def __init__(self, message: str, file: str | None = None, line: int | None = None,
                 source_line: str | None = None) -> None:
        self.file, self.line, self.source_line = file, line, source_line
        where = f"{file}:{line}: " if file and line else (f"{file}: " if file else "")
        text = f"{where}{message}"
        if source_line is not None:
            text += f"\n    {source_line.strip()}"
        super().__init__(text)


@dataclass(frozen=True)
class Preprocessed:
    """A stage's final source and the file table its ``#line`` directives refer to."""

    source: str
    files: tuple[str, ...]  # index = GLSL source-string number

    def origin(self, file_index: int, line: int) -> tuple[str, int]:
        """The original (file, line) for a driver-reported source number and line."""
        if line >= LINE_STRIDE:
            file_index, line = divmod(line, LINE_STRIDE)
        if 0 <= file_index < len(self.files):
            return self.files[file_index], line
        return f"<source {file_index}>", line


def format_define(name: str, value: Define) -> str:
    """``#define NAME VALUE``; bools become 1/0, ``True``-only flags may pass ``True``."""
    if not _NAME.match(name):
        raise ShaderError(f"invalid define name {name!r}")
    if isinstance(value, bool):
        value = int(value)
    text = str(value)
    if "\n" in text:
        raise ShaderError(f"define {name} has a newline in its value")
    return f"#define {name} {text}"


def preprocess(entry: str, defines: Mapping[str, Define] | None = None, *,
               root: Path | Sequence[Path] | None = None,
               read: Callable[[str], str] | None = None) -> Preprocessed:
    """Expand ``entry`` (a path relative to ``root``) into one compilable source string.

    ``read`` maps a relative path to its text (tests pass a dict lookup); by default files are read
    from ``root`` (default ``noisefx.paths.GLSL_ROOT``, read at call time; a sequence of folders is
    searched in order, each file taken from the first that has it). Raises
    :class:`ShaderError` for a missing file, a path leaving the root, a cycle, a missing
    ``#version`` or a ``#version`` inside an included file.
    """
    reader = read or _file_reader(root or paths.GLSL_ROOT)
    files: list[str] = []
    included: set[str] = set()
    out: list[str] = []

    def index_of(name: str) -> int:
        files.append(name)
        return len(files) - 1

    def expand(name: str, stack: tuple[str, ...], top: bool) -> None:
        idx = index_of(name)
        lines = _read(reader, name, stack).split("\n")
        if len(lines) >= LINE_STRIDE:
            raise ShaderError(f"file longer than {LINE_STRIDE - 1} lines", name)
        start = 0
        if top:
            version_at = _find_version(lines)
            if version_at is None:
                raise ShaderError("no #version directive before the first statement", name)
            out.extend(lines[: version_at + 1])
            for key, value in sorted((defines or {}).items()):
                out.append(format_define(key, value))
            out.append(_line_directive(version_at + 2, idx))
            start = version_at + 1
        for number, text in enumerate(lines[start:], start=start + 1):
            match = _INCLUDE.match(text)
            if match:
                child = _normalize(match.group(1), name, number)
                if child in stack or child == name:
                    chain = " -> ".join((*stack, name, child))
                    raise ShaderError(f"include cycle: {chain}", name, number, text)
                if child not in included:
                    included.add(child)
                    out.append(_line_directive(1, len(files)))
                    expand(child, (*stack, name), top=False)
                out.append(_line_directive(number + 1, idx))
                continue
            if _ANY_INCLUDE.match(text):
                raise ShaderError('malformed #include: write #include "lib/file.glsl"',
                                  name, number, text)
            if not top and _VERSION.match(text):
                raise ShaderError("#version in an included file", name, number, text)
            out.append(text)

    included.add(entry)
    expand(entry, (), top=True)
    return Preprocessed("\n".join(out), tuple(files))


def _line_directive(line: int, index: int) -> str:
    return f"#line {index * LINE_STRIDE + line} {index}"


def map_driver_log(log: str, pre: Preprocessed) -> list[tuple[str, int, str]]:
    """``(file, line, message)`` for every located line of a driver's compile log."""
    found = []
    for raw in log.splitlines():
        for pattern in _LOG_LOCATIONS:
            match = pattern.search(raw)
            if match:
                file, line = pre.origin(int(match.group("src")), int(match.group("line")))
                message = raw[match.end():].lstrip(" :")
                found.append((file, line, message))
                break
    return found


def _file_reader(root: Path | Sequence[Path]) -> Callable[[str], str]:
    bases = [r.resolve() for r in ([root] if isinstance(root, Path) else root)]

    def read(name: str) -> str:
        for base in bases:
            path = (base / name).resolve()
            if base in path.parents and path.is_file():
                return path.read_text(encoding="utf-8")
        raise FileNotFoundError(name)

    return read


def _read(reader: Callable[[str], str], name: str, stack: tuple[str, ...]) -> str:
    try:
        return reader(name).replace("\r\n", "\n")
    except (FileNotFoundError, KeyError, IsADirectoryError):
        where = stack[-1] if stack else None
        raise ShaderError(f"shader file not found: {name}", where) from None


def _normalize(target: str, parent: str, line: int) -> str:
    parts = [p for p in target.replace("\\", "/").split("/") if p not in ("", ".")]
    if target.startswith("/") or ".." in parts or not parts:
        raise ShaderError(f"include path must stay inside glsl/: {target!r}", parent, line)
    return "/".join(parts)


def _find_version(lines: Sequence[str]) -> int | None:
    in_block = False
    for i, text in enumerate(lines):
        stripped = text.strip()
        if in_block:
            if "*/" in stripped:
                in_block = False
            continue
        if not stripped or stripped.startswith("//"):
            continue
        if stripped.startswith("/*"):
            in_block = "*/" not in stripped
            continue
        return i if _VERSION.match(text) else None
    return None


_STAGES = ("vertex_shader", "tess_control_shader", "tess_evaluation_shader",
           "geometry_shader", "fragment_shader")


class ShaderCache:
    """Compiles programs from glsl files, caches them by (stage files, defines, varyings).

    ``on_build(kind, name, obj)`` is called for every newly compiled program, so a scene host can
    account for what it built.
    """

    def __init__(self, ctx: Any, root: Path | None = None,
                 on_build: Callable[[str, str, Any], None] | None = None) -> None:
        # the root is read when the cache is made (not at import), so a test can point
        # ``noisefx.paths.GLSL_ROOT`` at a mutated copy of glsl/
        self.ctx, self.root, self.on_build = ctx, root or paths.GLSL_ROOT, on_build
        self._cache: dict[tuple, Any] = {}

    def program(self, *, vertex: str, fragment: str | None = None,
                tess_control: str | None = None, tess_evaluation: str | None = None,
                geometry: str | None = None, defines: Mapping[str, Define] | None = None,
                varyings: Sequence[str] = (), search: Sequence[Path] = ()) -> Any:
        """A linked ``moderngl.Program`` for the given stage files (paths relative to glsl/;
        the folders in ``search`` are tried first, for passes that ship their own GLSL)."""
        stages = dict(zip(_STAGES, (vertex, tess_control, tess_evaluation, geometry, fragment),
                          strict=True))
        roots = (*search, self.root)
        key = (tuple(stages.values()), tuple(sorted((defines or {}).items())), tuple(varyings),
               tuple(search))
        if key in self._cache:
            return self._cache[key]
        pre = {stage: preprocess(path, defines, root=roots)
               for stage, path in stages.items() if path}
        try:
            prog = self.ctx.program(**{s: p.source for s, p in pre.items()},
                                    varyings=tuple(varyings))
        except Exception as exc:  # moderngl.Error carries the driver log
            raise compile_error(str(exc), pre, _file_reader(roots)) from None
        self._cache[key] = prog
        if self.on_build:
            self.on_build("program", "+".join(p for p in stages.values() if p), prog)
        return prog

    def compute(self, path: str, defines: Mapping[str, Define] | None = None) -> Any:
        """A ``moderngl.ComputeShader`` for ``path``."""
        key = ((path,), tuple(sorted((defines or {}).items())), ("compute",))
        if key in self._cache:
            return self._cache[key]
        pre = preprocess(path, defines, root=self.root)
        try:
            shader = self.ctx.compute_shader(pre.source)
        except Exception as exc:
            raise compile_error(str(exc), {"compute_shader": pre},
                                _file_reader(self.root)) from None
        self._cache[key] = shader
        if self.on_build:
            self.on_build("program", path, shader)
        return shader


def compile_error(log: str, pre: Mapping[str, Preprocessed],
                  read: Callable[[str], str], prefix: str = "") -> ShaderError:
    """Map a moderngl compile/link log onto the original files of the failing stage.

    ``pre`` maps moderngl stage names to their preprocessed sources; ``read`` gives a file's
    text (for the offending source line); ``prefix`` starts the message (e.g. the function).
    """
    stage = next((s for s in pre if s in log), None)
    candidates = [pre[stage]] if stage else list(pre.values())
    for p in candidates:
        located = map_driver_log(log, p)
        if located:
            file, line, message = located[0]
            return ShaderError(prefix + (message or "compile error"), file, line,
                               _source_line(read, file, line))
    first = next((ln for ln in log.splitlines() if ln.strip()), "link error")
    return ShaderError(prefix + first.strip())


def _source_line(read: Callable[[str], str], file: str, line: int) -> str | None:
    try:
        lines = read(file).split("\n")
    except (OSError, KeyError):
        return None
    return lines[line - 1] if 0 < line <= len(lines) else None
