"""Self-contained GLSL for one registered noise function: :func:`glsl`.

The text is the function's library files (``glsl/lib/noise``) flattened for one hash back-end:
includes pasted once each, compiled with ``NOISE_STANDALONE`` (the library's constants-instead-
of-uniforms switch, :func:`glsl_defines`), every conditional resolved and its dead branches
dropped, comments and ``#line`` gone (:func:`noisefx.gl.glsl_flatten.flatten`). No
``#version``, no ``#include``; with back-ends 2 and 3 no uniform at all: seed and parameters
are ``#define``s at the top, so the text drops into any GLSL >= 4.10 shader. Back-end 1 keeps
one uniform, the ``usampler2D u_noise_perm`` (bind :func:`permutation_texture` to it); its
gradients are computed (the ``NoiseGradients`` vectors), not read from a block.

Names: the registry's entry points (``simplex3``, ``fbm3``, ...) keep their names; every other
name the text defines starts with ``noise_`` / ``NOISE_`` (the library's unprefixed helpers,
e.g. ``perlin_lerp``, ``FLOW_TAU``, ``simplex3_corners``, are renamed here, the
``u_noise_...`` constants become ``noise_...``), so nothing clashes with the caller's names.

Several exports in one shader: every library file keeps its include guard, so pasting
``glsl("simplex3")`` and ``glsl("fbm3")`` defines each helper once. The defines at the top are
shared: exports with different hash back-ends, seeds or parameters (one set of fractal
parameters, one time, one period per shader) are a compile error ("Redefinition of macro"),
never a silent mix.
"""

from __future__ import annotations

import re
import textwrap
from collections.abc import Mapping
from functools import cache
from importlib import metadata
from pathlib import Path
from typing import Any

import moderngl
import numpy as np

from noisefx import paths
from noisefx.gl.glsl_flatten import flatten
from noisefx.gl.glsl_names import defined_names
from noisefx.gl.shaders import LINE_STRIDE, preprocess
from noisefx.noise.bindings import NoiseBindings, noise_params
from noisefx.noise.params import DEFAULT_HASH, MAX_OCTAVES, NoiseParams
from noisefx.noise.permutation import perm_texture_data
from noisefx.noise.registry import PARAMS, NoiseFunction, registry

__all__ = ["check_function", "glsl", "glsl_defines", "permutation_texture"]

_ENTRY = "noisefx-export"          # the loader's name for the one-line file that includes fn's
_TIME_EXPR = re.compile(r"^[A-Za-z0-9_.+\-*/%() \[\],]+$")


def check_function(name: str) -> NoiseFunction:
    """The registry entry ``name``; ``ValueError`` (one line, the known names) otherwise."""
    table = registry()
    if name not in table:
        raise ValueError(f"unknown noise function {name!r}; known: {', '.join(table)}")
    return table[name]


def _float(x: float) -> str:
    """A GLSL float literal that reads back as exactly the float32 ``x``, whether the compiler
    parses it straight to float32 or to float64 and then rounds: the shortest float32 digits
    where both agree, else the float64 digits of the float32 value (exact either way)."""
    f32 = np.float32(x)
    text = str(f32)
    if np.float32(float(text)) != f32:
        text = repr(float(f32))
    return text if any(c in text for c in ".e") else text + ".0"


def _weights(weights: tuple[float, ...]) -> str:
    rows = [", ".join(_float(w) for w in weights[i: i + 4]) for i in range(0, MAX_OCTAVES, 4)]
    return f"vec4[{MAX_OCTAVES // 4}](" + ", ".join(f"vec4({r})" for r in rows) + ")"


def _time_expression(text: str) -> str:
    expr = text.strip()
    depth = 0
    for c in expr:
        depth += {"(": 1, ")": -1}.get(c, 0)
        if depth < 0:
            break
    if not expr or depth != 0 or not _TIME_EXPR.match(expr) or "//" in expr or "/*" in expr:
        raise ValueError(f"time must be a number or a GLSL float expression such as 'u_time' "
                         f"(names, numbers, + - * / % ( ) [ ] , .), got {text!r}")
    return expr


def _normalized(fn: NoiseFunction | None, hash: int, seed: int, params: Mapping[str, Any]
                ) -> tuple[NoiseParams, str | None]:
    """Validated parameters (numeric time wrapped mod 256 s) and a time expression, if given."""
    given = dict(params)
    if "origin" in given:
        raise ValueError("origin (the far-origin path) needs uniforms that change with the "
                         "origin: standalone GLSL has none; evaluate far points with "
                         "noisefx.noise.sample(..., origin=...)")
    time = given.get("time")
    expr = None
    if isinstance(time, str):
        expr = _time_expression(time)
        del given["time"]
    target = fn if fn is not None else _ANY
    try:
        p = noise_params(target, {**given, "hash": hash, "seed": seed}, far=True)
    except TypeError as exc:       # normalize: unexpected parameters
        raise ValueError(str(exc)) from None
    if expr is not None and "time" not in target.params:
        raise ValueError(f"{target.name}: unexpected parameter(s) ['time']; accepts "
                         f"{', '.join(sorted({'seed', 'hash'} | target.params))}")
    return p, expr


def glsl_defines(*, hash: int = DEFAULT_HASH, seed: int = 0, **params: Any) -> dict[str, str]:
    """The defines that compile ``glsl/lib/noise`` without uniforms (``NOISE_STANDALONE``):
    hash back-end, seed, the limits (``NOISE_MAX_OCTAVES``, ``NOISE_MAX_COORD``) and every
    parameter (defaults where not given; ``time`` a number or a GLSL expression string, see
    :func:`glsl`). For :func:`noisefx.resolve` users:
    ``noisefx.resolve(source, glsl_defines(seed=7))``. Bad input is a one-line ``ValueError``."""
    p, expr = _normalized(None, hash, seed, params)
    return {
        "NOISE_STANDALONE": "1", "NOISE_HASH": str(p.hash), "NOISE_SEED": f"{p.seed}u",
        **{k: str(v) for k, v in NoiseBindings.GLSL_DEFINES.items()},
        "NOISE_WEIGHTS": _weights(p.weights),
        "NOISE_LACUNARITY": _float(p.lacunarity), "NOISE_OCTAVES": _float(p.octaves),
        "NOISE_TIME": f"({expr})" if expr is not None else _float(p.time),
        "NOISE_PERIOD": "ivec3({}, {}, {})".format(*p.period),
    }


_ANY = NoiseFunction("any function", 3, 1, "", "", lambda *a, **k: None, frozenset(PARAMS))


@cache
def _body(include: str, hash: int, root: Path) -> tuple[str, dict[str, str]]:
    """The flattened, renamed library text of ``include`` for back-end ``hash`` (files from
    ``root``) and the renames made."""
    defines = glsl_defines(hash=hash)
    entry = f'#version 410 core\n#include "{include}"\n'

    def read(path: str) -> str:
        return entry if path == _ENTRY else (root / path).read_text(encoding="utf-8")

    pre = preprocess(_ENTRY, defines, read=read)
    lines = pre.source.split("\n")
    start = next(i for i, line in enumerate(lines) if line.startswith("#line"))
    text = flatten("\n".join(lines[start:]), defines, files=pre.files,
                   line_stride=LINE_STRIDE, name=include)
    return _rename(text)


def _rename(text: str) -> tuple[str, dict[str, str]]:
    """Prefix every defined name that is neither an entry point, nor a uniform, nor prefixed."""
    defined = defined_names(text)
    entries = set(registry())
    renames: dict[str, str] = {}
    for name, kind in defined.items():
        if name in entries or kind == "uniform" or name.startswith(("noise_", "NOISE_")):
            continue
        if name.startswith("u_noise_"):
            new = "noise_" + name[len("u_noise_"):]
        else:
            new = ("NOISE_" if name[0].isupper() else "noise_") + name
        if new in defined or re.search(rf"\b{new}\b", text):
            raise RuntimeError(f"renaming {name} to {new} would clash (library change?)")
        renames[name] = new
    return _apply(renames, text), renames


def _apply(renames: Mapping[str, str], text: str) -> str:
    if not renames:
        return text
    pattern = re.compile(r"\b(" + "|".join(sorted(renames, key=len, reverse=True)) + r")\b")
    return pattern.sub(lambda m: renames[m.group(1)], text)


def glsl(name: str, *, hash: int = DEFAULT_HASH, seed: int = 0, **params: Any) -> str:
    """Self-contained GLSL text defining ``name`` (e.g. ``float simplex3(vec3 p)``) and all it
    needs, for anyone's shader (module docstring: no ``#version``, ``#include`` or, for
    ``hash`` 2 and 3, uniform; other names prefixed ``noise_``; several exports per shader).

    ``seed`` and ``params`` (the function's own, as :func:`noisefx.noise.sample` takes them:
    ``weights``, ``lacunarity``, ``octaves``, ``period``, ``time``) become ``#define``s at the
    top. ``time`` (flow noise) is a number of seconds (wrapped mod 256 s in float64, exact:
    every rotation repeats then; a constant in the text) or a string naming a GLSL float
    expression of the caller's, e.g. ``"u_time"``, declared before the pasted text; keep its
    value in [0, 256) s, e.g. send ``noisefx.noise.ref_flow.wrap_time(t)``: float32 loses the
    fraction of large times. ``hash=1`` needs ``uniform usampler2D u_noise_perm`` bound to
    :func:`permutation_texture` of the same seed. Unknown function, back-end or parameter, and
    ``origin`` (it needs uniforms): ``ValueError``, one line naming what is allowed.
    """
    fn = check_function(name)
    p, expr = _normalized(fn, hash, seed, params)
    body, renames = _body(fn.include, p.hash, paths.GLSL_ROOT)
    every = glsl_defines(hash=p.hash, seed=p.seed, weights=p.weights[:MAX_OCTAVES],
                         lacunarity=p.lacunarity, octaves=p.octaves, period=p.period,
                         time=expr if expr is not None else p.time)
    used = {"NOISE_HASH", "NOISE_SEED"} | {k for k in every if re.search(rf"\b{k}\b", body)}
    lines = _header(fn, p, body, params, renames)
    lines += [f"#define {k} {v}" for k, v in every.items() if k in used]
    return "\n".join(lines) + "\n\n" + body


def _header(fn: NoiseFunction, p: NoiseParams, body: str, params: Mapping[str, Any],
            renames: Mapping[str, str]) -> list[str]:
    given = ", ".join(f"{k}={v!r}" for k, v in sorted(params.items()))
    call = f'noisefx.noise.glsl("{fn.name}", hash={p.hash}, seed={p.seed}' + \
        (f", {given})" if given else ")")
    match = re.search(rf"^(\w+)\s+{fn.name}\s*\(([^)]*)\)", body, re.M)
    signature = f"{match.group(1)} {fn.name}({match.group(2)})" if match else fn.call
    doc = _apply(renames, fn.doc)
    lines = [f"// {call} - noisefx {_version()}",
             *textwrap.wrap(f"{signature}: {doc}", 96, initial_indent="// ",
                            subsequent_indent="//   "),
             "// Self-contained: no #version, no #include; other names start with noise_ / NOISE_.",
             "// Several exports may share one shader when these defines agree (else: a compile",
             "// error, redefinition of macro)."]
    if p.hash == 1:
        lines += ["// Hash back-end 1 reads `uniform usampler2D u_noise_perm`: bind",
                  f"// noisefx.noise.permutation_texture(ctx, {p.seed}) to it."]
    else:
        lines += ["// No uniforms: seed and parameters are the constants below."]
    return lines


def _version() -> str:
    """The installed noisefx's version (the package itself sits above this layer)."""
    try:
        return metadata.version("noisefx")
    except metadata.PackageNotFoundError:
        return "(not installed)"


def permutation_texture(ctx: moderngl.Context, seed: int = 0) -> moderngl.Texture:
    """Hash back-end 1's 256x257 R8UI permutation texture for ``seed`` in ``ctx`` (a new
    texture, owned by the caller): what ``u_noise_perm`` of ``glsl(name, hash=1, seed=seed)``
    reads (``texelFetch`` only; bind it to a unit and set the uniform to that unit)."""
    seed = int(seed)
    if not 0 <= seed < 2**32:
        raise ValueError(f"seed must be in [0, 2**32), got {seed}")
    tex = ctx.texture((256, 257), 1, perm_texture_data(seed).tobytes(), dtype="u1")
    tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
    return tex
