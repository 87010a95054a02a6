"""A bare moderngl program that includes nothing of noisefx: the caller's GLSL text (exports,
a resolved source) pasted above a transform-feedback vertex shader that evaluates one of
several noise calls per draw at the given points and hands the values back.

The vertex shader reads a point as ``vec4 a_p`` (the first ``dim`` components are ``p``),
``uniform int u_which`` picks the call, ``out vec4 v_out`` holds the value (padded with 0).
Several functions share one program (one compile for all: llvmpipe compiles a program once,
on first draw, in ~0.2-0.6 s).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import moderngl
import numpy as np

from noisefx.noise import NoiseInfo

_SWIZZLE = {2: "xy", 3: "xyz", 4: "xyzw"}
_PAD = {1: "vec4(r, 0.0, 0.0, 0.0)", 2: "vec4(r, 0.0, 0.0)", 3: "vec4(r, 0.0)", 4: "r"}


def vertex_source(text: str, fns: Sequence[NoiseInfo], version: str = "#version 410 core"
                  ) -> str:
    """``text`` (GLSL defining the functions) and a ``main`` calling ``fns[u_which]``; with
    ``version`` None the text is expected to start with its own ``#version``."""
    branches = []
    for k, f in enumerate(fns):
        body = f.call if ";" in f.call else f"r = {f.call};"
        branches.append(f"    if (u_which == {k}) {{ {f.point_type} p = a_p.{_SWIZZLE[f.dim]}; "
                        f"{f.result_type} r; {body} v_out = {_PAD[f.out]}; }}")
    head = [version] if version else []
    return "\n".join([*head, text, "in vec4 a_p;", "uniform int u_which;", "out vec4 v_out;",
                      "void main()", "{", "    v_out = vec4(0.0);", *branches, "}", ""])


def evaluate(ctx: moderngl.Context, source: str, fns: Sequence[NoiseInfo], points: np.ndarray,
             setup: Callable[[Any], None] | None = None) -> dict[str, np.ndarray]:
    """Compile ``source`` (from :func:`vertex_source`), run every call at ``points`` (N, 4
    float32) and return name -> float64 values, (N,) or (N, out) like ``noisefx.noise.sample``.
    ``setup(program)`` sets the caller's own uniforms / textures first. Everything made is
    released."""
    prog = ctx.program(vertex_shader=source, varyings=["v_out"])
    pts = np.ascontiguousarray(points, dtype=np.float32)
    made: list[Any] = [prog]
    try:
        fbo = ctx.simple_framebuffer((1, 1))     # a draw needs a complete framebuffer
        vbo = ctx.buffer(pts.tobytes())
        out = ctx.buffer(reserve=pts.nbytes)
        vao = ctx.vertex_array(prog, [(vbo, "4f", "a_p")])
        made += [vao, out, vbo, fbo]
        fbo.use()
        if setup is not None:
            setup(prog)
        values = {}
        for k, f in enumerate(fns):
            if "u_which" in prog:
                prog["u_which"].value = k
            vao.transform(out, moderngl.POINTS, vertices=len(pts))
            got = np.frombuffer(out.read(), np.float32).reshape(-1, 4)[:, : f.out]
            values[f.name] = got[:, 0].astype(np.float64) if f.out == 1 else \
                got.astype(np.float64)
        return values
    finally:
        if ctx.fbo in made:
            ctx.detect_framebuffer(0).use()
        for obj in made:
            obj.release()
