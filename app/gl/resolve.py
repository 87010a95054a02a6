"""Includes of the noisefx GLSL library in anyone's shader: :func:`glsl_path` and
:func:`resolve`.

Spelling: ``#include "noisefx/lib/noise/simplex3d.glsl"`` - ``noisefx/`` and then a path
relative to :func:`glsl_path` (the folder holding ``lib/``). :func:`resolve` expands those with
the project's loader (:func:`noisefx.gl.shaders.preprocess`): every file at most once, the
``#if`` / ``#ifdef`` branches decided by the defines (an include in an untaken branch is not
followed), ``#line`` directives after every file so a driver's ``N:L`` maps back (source
number N: 0 is your source, the others are listed in a comment at the end of the result;
line numbers are ``N * 10000 + L``). Any other ``#include`` (your own, for e.g. moderngl's
``ctx.includes``) is left as it is.

The library needs a few defines, each of which Python owns (no fallback value in the GLSL: a
missing one is an ``#error`` naming where it comes from): ``NOISE_HASH`` (1, 2 or 3),
``NOISE_MAX_OCTAVES`` and ``NOISE_MAX_COORD``. ``noisefx.noise.glsl_defines(...)`` gives them
all for a library without uniforms (seed and parameters as constants); with the project's own
``NoiseBindings.defines(params)`` the library expects the uniforms the project binds
(``u_noise_seed``, the ``NoiseOctaves`` block, ...). ``#version``: the defines go right after
yours; a source without one is resolved as GLSL 4.10 and comes back without one (add yours in
front: the ``#line`` directives keep the numbers right).
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from pathlib import Path

from noisefx import paths
from noisefx.gl.glsl_text import Define, ShaderError, code_part
from noisefx.gl.shaders import LINE_STRIDE, preprocess

__all__ = ["PREFIX", "ShaderError", "glsl_path", "resolve"]

PREFIX = "noisefx/"
SOURCE = "<source>"                 # the file name of the caller's source in errors
_INCLUDE = re.compile(r'^\s*#\s*include\s*"([^"]*)"\s*$')
_VERSION = re.compile(r"^\s*#\s*version\b")
_LINE = re.compile(r"^#line (\d+) 0$")
_KEEP = "//@noisefx-resolve-keep:"
_ASSUMED_VERSION = "#version 410 core"


def glsl_path() -> Path:
    """The folder holding the GLSL library (``lib/noise/*.glsl``, ...): what an
    ``#include "noisefx/lib/..."`` names below ``noisefx/``, and the include folder for other
    tools (whose spelling is then ``#include "lib/noise/simplex3d.glsl"``)."""
    return paths.GLSL_ROOT


def resolve(source: str, defines: Mapping[str, Define] | None = None) -> str:
    """``source`` with its ``#include "noisefx/..."`` expanded (see the module docstring) and
    ``defines`` inserted after its ``#version``. Raises :class:`noisefx.gl.shaders.ShaderError`
    (``file:line: why``) for a missing file, a cycle, unbalanced or undecidable conditionals
    around an include, an ``#error`` in a taken branch or a ``#version`` not first."""
    lines = source.replace("\r\n", "\n").split("\n")
    kept: list[str] = []
    in_block = False
    for i, text in enumerate(lines):
        code, starts_in_block, in_block = code_part(text, in_block)
        match = None if starts_in_block else _INCLUDE.match(code)
        if match is None:
            continue
        target = match.group(1)
        if target.startswith(PREFIX):
            lines[i] = f'#include "{target[len(PREFIX):]}"'
        else:                        # the caller's own include: hidden from the loader
            lines[i] = f"{_KEEP}{len(kept)}"
            kept.append(text)
    versioned = _has_version(lines)
    if not versioned:
        lines.insert(0, _ASSUMED_VERSION)
    text = "\n".join(lines)
    root = paths.GLSL_ROOT

    def read(name: str) -> str:
        if name == SOURCE:
            return text
        path = (root / name).resolve()
        if root.resolve() not in path.parents or not path.is_file():
            raise FileNotFoundError(name)
        return path.read_text(encoding="utf-8")

    pre = preprocess(SOURCE, defines, read=read)
    out = pre.source.split("\n")
    if not versioned:
        out = [_shift(line) for line in out[1:]]
    out = [kept[int(line[len(_KEEP):])] if line.startswith(_KEEP) else line for line in out]
    table = ", ".join(f"{i} {name}" for i, name in enumerate(pre.files))
    out.append(f"// noisefx.gl.resolve: #line source numbers: {table} "
               f"(line = number * {LINE_STRIDE} + line)")
    return "\n".join(out)


def _has_version(lines: list[str]) -> bool:
    """Whether the first code line is ``#version``; one further down is a
    :class:`ShaderError`."""
    in_block = False
    first = None
    for number, text in enumerate(lines, 1):
        code, starts_in_block, in_block = code_part(text, in_block)
        if not code.strip():
            continue
        version = not starts_in_block and _VERSION.match(code) is not None
        if first is None:
            first = version
        elif version:
            raise ShaderError("#version must be the first line of code", SOURCE, number, text)
    return bool(first)


def _shift(line: str) -> str:
    """A ``#line`` of the caller's source one line up (the assumed ``#version`` is gone)."""
    match = _LINE.match(line)
    return f"#line {int(match.group(1)) - 1} 0" if match else line

