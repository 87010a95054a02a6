"""Flatten preprocessed GLSL into plain text: every conditional the defines decide resolved
(the dead branches and the directives gone), comments and ``#line`` directives dropped.

:func:`flatten` takes a loader output (:func:`noisefx.gl.shaders.preprocess`: includes pasted,
``#line`` after each) and the defines it was made with, and walks it as the driver's
preprocessor would, with the loader's own condition evaluator
(:mod:`noisefx.gl.glsl_conditions`). Include guards (``#ifndef X`` directly followed by
``#define X``) are kept, so two flattened texts pasted into one shader still define each
file's names once. A condition the defines do not decide is a :class:`ShaderError` naming it.
``#line L N`` at the start of a file (L = line 1) becomes a comment naming the file when
``files`` is given. Plain string work, no GL; used by :func:`noisefx.noise.glsl`.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence

from noisefx.gl.glsl_conditions import (
    CONDITIONALS,
    DEAD,
    DIRECTIVE,
    LIVE,
    Branches,
    Macros,
    define_body,
)
from noisefx.gl.glsl_text import Define, ShaderError, code_part, logical_line

__all__ = ["flatten"]

_Line = tuple[str, str | None, bool]     # text, its code (None: a continued line), directive?
_LINE = re.compile(r"^\s*#\s*line\s+(\d+)\s+(\d+)\s*$")
_GUARD_DEFINE = re.compile(r"^\s*#\s*define\s+([A-Za-z_]\w*)\s*$")


def flatten(source: str, defines: Mapping[str, Define], *, files: Sequence[str] = (),
            line_stride: int = 10000, name: str = "<flattened>") -> str:
    """``source`` with its decided conditionals resolved, comments and ``#line`` removed and
    runs of blank lines collapsed; see the module docstring. ``files`` and ``line_stride``
    name the files of the loader's ``#line`` directives (``Preprocessed.files``,
    ``noisefx.gl.shaders.LINE_STRIDE``)."""
    lines = source.replace("\r\n", "\n").split("\n")
    codes = _code_lines(lines)
    macros = Macros({key: define_body(value) for key, value in defines.items()})
    branches = Branches()
    guards: list[bool] = []          # per open group: is it an include guard (kept)?
    out: list[str] = []
    for at, (text, code, may_direct) in enumerate(codes):
        if code is None:             # swallowed by a continuation line
            continue
        live = branches.state is LIVE
        directive = DIRECTIVE.match(code) if may_direct else None
        if directive is None:
            if live:
                out.append(code.rstrip())
            continue
        word, rest = directive.group(1), directive.group(2).strip()
        where = (name, at + 1, text)
        if word == "line":
            match = _LINE.match(code)
            if live and match and files:
                number, index = int(match.group(1)), int(match.group(2))
                if number % line_stride == 1 and 0 <= index < len(files):
                    out.append(f"// {files[index]}")
            continue
        if word in CONDITIONALS:
            keep = _directive(word, rest, where, branches, macros, guards, codes, at)
            if keep:
                out.append(code.strip())
            continue
        if word in ("define", "undef"):
            macros.directive(word, rest, where, branches.state)
        elif word == "error" and live:
            raise ShaderError(f"#error {rest}", name, at + 1, text)
        if live:                     # (a joined macro's alignment padding squeezed out)
            out.append(" ".join(code.split()))
    branches.close()
    return _collapse_blank(out)


def _directive(word: str, rest: str, where: tuple[str, int, str], branches: Branches,
               macros: Macros, guards: list[bool], codes: list[_Line], at: int) -> bool:
    """Apply a conditional; True when its line stays (an include guard's)."""
    outer_live = branches.state is LIVE
    branches.directive(word, rest, where, macros)
    state = branches.state
    if word in ("if", "ifdef", "ifndef"):
        guard = outer_live and word == "ifndef" and _defines_next(codes, at, rest)
        guards.append(guard)
    elif word == "endif":
        return guards.pop()
    elif guards[-1]:
        raise ShaderError(f"#{word} in an include guard", *where)
    if state is not LIVE and state is not DEAD:
        raise ShaderError(f"the defines do not decide this condition ({state.reason})",
                          *where)
    return guards[-1]


def _defines_next(codes: list[_Line], at: int, name: str) -> bool:
    """Whether the next code line after ``at`` is ``#define name`` (no value)."""
    for _, code, _ in codes[at + 1:]:
        if code is None or not code.strip():
            continue
        match = _GUARD_DEFINE.match(code)
        return match is not None and match.group(1) == name.strip()
    return False


def _code_lines(lines: list[str]) -> list[_Line]:
    """(text, code without comments, may it be a directive) per physical line; continuation
    lines joined into the first, the code of the lines they swallowed ``None``. A line that
    starts inside a block comment is never a directive (as for the loader)."""
    out: list[_Line] = []
    in_block = False
    at = 0
    while at < len(lines):
        text, after = logical_line(lines, at)
        code, starts_in_block, in_block = code_part(text, in_block)
        out.append((text, code, not starts_in_block))
        out.extend([("", None, False)] * (after - at - 1))
        at = after
    return out


def _collapse_blank(lines: list[str]) -> str:
    """One blank line at most between lines, none after a file's name or at the ends."""
    out: list[str] = []
    for line in lines:
        if line or (out and out[-1] and not out[-1].startswith("// ")):
            out.append(line)
    while out and not out[-1]:
        out.pop()
    return "\n".join(out) + "\n"
