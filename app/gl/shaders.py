"""GLSL loader: ``#include`` resolution, define injection, ``#line`` mapping, program cache.

Preprocessing is plain string work (testable without a GPU):

* ``#include "lib/x.glsl"`` is resolved relative to the glsl root; each file is pasted at most once
  per program stage (include-once, like ``#pragma once``); nested includes work; a cycle is an
  error naming the chain.
* Defines are inserted right after ``#version``.
* Conditionals (``#if``, ``#ifdef``, ``#ifndef``, ``#elif``, ``#else``, ``#endif``) decide which
  ``#include`` lines are followed: the loader evaluates them with the defines it knows (the
  injected ones and the ``#define`` / ``#undef`` lines of the branches taken so far, in source
  order, as the driver's preprocessor will see them) and pastes an include only in a taken
  branch; an include in an untaken branch becomes a comment naming the file (without the
  ``#include`` text, which moderngl would try to resolve even in a comment) and does not count
  for include-once. Everything else passes through unchanged (the driver evaluates the same
  conditionals again). An unbalanced ``#if`` / ``#endif``, an ``#elif`` / ``#else`` after
  ``#else``, a malformed expression and an ``#error`` in a taken branch are a
  :class:`ShaderError` naming ``file:line``; so is an include whose branch depends on what the
  loader cannot know (a name never defined, a driver macro such as ``GL_ARB_...`` or
  ``__LINE__``, a function-like macro). A condition no include depends on may use those: the
  driver decides it.
* Lines ending in a backslash are joined (GLSL 4.10 has no line continuation; 4.20 added it):
  the joined line is emitted once, followed by blank lines for the lines it swallowed, so
  every later line keeps its number. Multi-line macros work on every driver.
* ``#line L N`` is emitted before and after every included file, so the driver reports
  ``N:L`` where N indexes :attr:`Preprocessed.files`. :func:`map_driver_log` turns that back into
  ``file:line`` and :class:`ShaderCache` re-raises driver errors as :class:`ShaderError`.

GLSL >= 3.30 semantics are assumed: ``#line L`` makes the *next* line number L. Mesa sometimes
reports source number 0 for errors inside an included file, so the file index is also encoded in
the line number (``index * LINE_STRIDE + line``); the mapping trusts that over the source number.

:func:`recording` collects every program handed to the driver while it is open, stage by
stage (the shader cache's programs and compute shaders, the noise sampler's programs): what a
second compiler checks (``tests/test_reference_compiler.py``) and how a test sees that
nothing was compiled.
"""

from __future__ import annotations

import contextlib
import re
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from noisefx import paths
from noisefx.gl.glsl_conditions import (
    CONDITIONALS,
    DEAD,
    DIRECTIVE,
    INCLUDE_TARGET,
    LIVE,
    Branches,
    Macros,
    define_body,
)
from noisefx.gl.glsl_text import (
    Define,
    ShaderError,
    code_part,
    format_define,
    logical_line,
)

__all__ = ["LINE_STRIDE", "Define", "Preprocessed", "ShaderCache", "ShaderError", "Stage",
           "compile_error", "format_define", "map_driver_log", "note_stages", "preprocess",
           "recording"]

LINE_STRIDE = 10000  # lines per file in the encoded #line numbers; files must be shorter
_VERSION = re.compile(r"^\s*#\s*version\b")
# Mesa: "0:12(5): error: ..."   NVIDIA: "0(12) : error C1008: ..."   AMD: "ERROR: 0:12: ..."
_LOG_LOCATIONS = (
    re.compile(r"(?P<src>\d+):(?P<line>\d+)\(\d+\)"),
    re.compile(r"(?P<src>\d+)\((?P<line>\d+)\)"),
    re.compile(r"ERROR:\s*(?P<src>\d+):(?P<line>\d+)"),
)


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


def preprocess(entry: str, defines: Mapping[str, Define] | None = None, *,
               root: Path | Sequence[Path] | None = None,
               read: Callable[[str], str] | None = None) -> Preprocessed:
    """Expand ``entry`` (a path relative to ``root``) into one compilable source string.

    ``read`` maps a relative path to its text (tests pass a dict lookup); by default files are read
    from ``root`` (default ``noisefx.paths.GLSL_ROOT``, read at call time; a sequence of folders is
    searched in order, each file taken from the first that has it). Raises
    :class:`ShaderError` for a missing file, a path leaving the root, a cycle, a missing
    ``#version``, a ``#version`` inside an included file, unbalanced or malformed conditionals,
    an ``#error`` in a taken branch and an include inside a condition the loader cannot
    evaluate (see the module docstring).
    """
    reader = read or _file_reader(root or paths.GLSL_ROOT)
    expander = _Expander(reader, defines or {})
    expander.included.add(entry)
    expander.expand(entry, (), top=True)
    return Preprocessed("\n".join(expander.out), tuple(expander.files))


class _Expander:
    """One :func:`preprocess` run: the files read so far (their index is the ``#line`` source
    number), the include-once set, the output lines and the macros known so far."""

    def __init__(self, reader: Callable[[str], str], defines: Mapping[str, Define]) -> None:
        self.reader, self.defines = reader, defines
        self.files: list[str] = []
        self.included: set[str] = set()
        self.out: list[str] = []
        self.macros = Macros({key: define_body(value) for key, value in defines.items()})

    def expand(self, name: str, stack: tuple[str, ...], top: bool) -> None:
        """Paste file ``name`` (``top``: the entry, with its ``#version`` and the defines),
        following its includes; ``stack``: the files that include it."""
        self.files.append(name)
        idx = len(self.files) - 1
        lines = _read(self.reader, name, stack).split("\n")
        if len(lines) >= LINE_STRIDE:
            raise ShaderError(f"file longer than {LINE_STRIDE - 1} lines", name)
        number = self._version_and_defines(lines, name, idx) if top else 0
        branches = Branches()
        in_block = False
        while number < len(lines):
            first = number
            text, number = logical_line(lines, number)
            code, starts_in_block, in_block = code_part(text, in_block)
            directive = None if starts_in_block else DIRECTIVE.match(code)
            if directive is None:
                self.out.append(text)
            else:
                where = (name, first + 1, text)
                self._directive(directive.group(1), directive.group(2).strip(), where,
                                branches, idx, stack, top)
            self.out.extend([""] * (number - first - 1))   # physical lines swallowed
        branches.close()

    def _version_and_defines(self, lines: list[str], name: str, idx: int) -> int:
        """Copy the entry up to its ``#version``, then the defines and a ``#line``; the index
        of the line after ``#version``."""
        version_at = _find_version(lines)
        if version_at is None:
            raise ShaderError("no #version directive before the first statement", name)
        self.out.extend(lines[: version_at + 1])
        for key, value in sorted(self.defines.items()):
            self.out.append(format_define(key, value))
        self.out.append(_line_directive(version_at + 2, idx))
        self.macros.version(lines[version_at])
        return version_at + 1

    def _directive(self, word: str, rest: str, where: tuple[str, int, str],
                   branches: Branches, idx: int, stack: tuple[str, ...], top: bool) -> None:
        name, line_no, text = where
        if word == "include":
            self._include(text, rest, where, branches, idx, stack)
            return
        if word in CONDITIONALS:
            branches.directive(word, rest, where, self.macros)
        elif word in ("define", "undef"):
            self.macros.directive(word, rest, where, branches.state)
        elif word == "error" and branches.state is LIVE:
            raise ShaderError(f"#error {rest}", name, line_no, text)
        elif word == "version" and not top:
            raise ShaderError("#version in an included file", name, line_no, text)
        self.out.append(text)

    def _include(self, text: str, rest: str, where: tuple[str, int, str],
                 branches: Branches, idx: int, stack: tuple[str, ...]) -> None:
        name, number, _ = where
        match = INCLUDE_TARGET.match(rest)
        if match is None:
            raise ShaderError('malformed #include: write #include "lib/file.glsl"',
                              name, number, text)
        state = branches.state
        if state is DEAD:
            # no '#include "..."' text left behind: moderngl pastes its own includes for that
            # pattern anywhere in a source, comments too
            self.out.append(f"// not included (untaken branch): {match.group(1)}")
            return
        if state is not LIVE:
            raise ShaderError(f"#include inside a condition the loader cannot evaluate "
                              f"({state.reason})", name, number, text)
        child = _normalize(match.group(1), name, number)
        if child in stack or child == name:
            chain = " -> ".join((*stack, name, child))
            raise ShaderError(f"include cycle: {chain}", name, number, text)
        if child not in self.included:
            self.included.add(child)
            self.out.append(_line_directive(1, len(self.files)))
            self.expand(child, (*stack, name), top=False)
        self.out.append(_line_directive(number + 1, idx))


# -- conditionals ---------------------------------------------------------------------------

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


@dataclass(frozen=True)
class Stage:
    """One stage as it was handed to the driver: moderngl's name of its kind
    (``vertex_shader`` ... ``fragment_shader``, ``compute_shader``) and its preprocessed
    source (with the file table its ``#line`` directives refer to)."""

    kind: str
    pre: Preprocessed

    @property
    def entry(self) -> str:
        """The file it was made from (relative to its glsl root)."""
        return self.pre.files[0] if self.pre.files else ""

    @property
    def source(self) -> str:
        """The text the driver compiles."""
        return self.pre.source


_recorders: list[list[tuple[Stage, ...]]] = []


@contextlib.contextmanager
def recording() -> Iterator[list[tuple[Stage, ...]]]:
    """A list that receives every program compiled in this process while the block runs, as
    the tuple of its :class:`Stage` s in pipeline order (a compute shader is a tuple of one),
    noted before the driver sees them (a program the driver rejects is in it too); nested
    blocks each get every program."""
    programs: list[tuple[Stage, ...]] = []
    _recorders.append(programs)
    try:
        yield programs
    finally:
        _recorders.remove(programs)


def note_stages(pre: Mapping[str, Preprocessed]) -> None:
    """Hand one program's stages, about to be compiled (moderngl stage name -> preprocessed
    source), to every open :func:`recording`; a no-op when none is open."""
    if not _recorders:
        return
    program = tuple(Stage(kind, p) for kind, p in pre.items())
    for programs in _recorders:
        programs.append(program)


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
        self._files: dict[tuple, frozenset[Path]] = {}    # key -> every file it was made of

    def files_of(self, program: Any) -> frozenset[Path]:
        """The files (absolute) ``program`` was compiled from, includes included."""
        return next((self._files[k] for k, p in self._cache.items() if p is program),
                    frozenset())

    def evict(self, changed: set[Path]) -> list[Any]:
        """Forget the programs made from any of ``changed`` (the next request compiles them
        again from the files); returns them, still alive, for the caller to release once
        nothing uses them."""
        stale = [k for k, files in self._files.items() if files & changed]
        out = [self._cache.pop(k) for k in stale]
        for k in stale:
            del self._files[k]
        return out

    def _remember(self, key: tuple, prog: Any, pre: Any, roots: Sequence[Path]) -> None:
        names = {name for p in pre for name in p.files}
        found = set()
        for name in names:
            path = next((r / name for r in roots if (r / name).is_file()), None)
            if path is not None:
                found.add(path.resolve())
        self._cache[key] = prog
        self._files[key] = frozenset(found)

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
        note_stages(pre)
        try:
            prog = self.ctx.program(**{s: p.source for s, p in pre.items()},
                                    varyings=tuple(varyings))
        except Exception as exc:  # moderngl.Error carries the driver log
            raise compile_error(str(exc), pre, _file_reader(roots)) from None
        self._remember(key, prog, pre.values(), roots)
        if self.on_build:
            self.on_build("program", "+".join(p for p in stages.values() if p), prog)
        return prog

    def compute(self, path: str, defines: Mapping[str, Define] | None = None) -> Any:
        """A ``moderngl.ComputeShader`` for ``path``."""
        key = ((path,), tuple(sorted((defines or {}).items())), ("compute",))
        if key in self._cache:
            return self._cache[key]
        pre = preprocess(path, defines, root=self.root)
        note_stages({"compute_shader": pre})
        try:
            shader = self.ctx.compute_shader(pre.source)
        except Exception as exc:
            raise compile_error(str(exc), {"compute_shader": pre},
                                _file_reader(self.root)) from None
        self._remember(key, shader, [pre], [self.root])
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
