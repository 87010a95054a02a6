"""The reference pass: a fixed full-screen ALU-bound shader of ours, timed beside a benchmark.

Frame times alone are not comparable across runs: another machine, another driver build or a
busy machine changes them all. ``bench ... --json`` therefore times this pass in the same run
and records its milliseconds (and the load average before and after); a scene's ratio to it is
what a second run on other hardware should reproduce for ALU-bound work. The shader
(``glsl/study/reference.frag``) reads nothing and never changes: 16 rounds of a hash and a few
transcendental calls per pixel at :data:`REFERENCE_SIZE`.
"""

from __future__ import annotations

import os
import statistics
from typing import Any

import moderngl

from noisefx.gl.shaders import ShaderCache
from noisefx.gl.timing import WARMUP_S, time_gpu

REFERENCE_SIZE = (640, 360)
REFERENCE_SHADER = "study/reference.frag"


def reference_ms(ctx: Any, size: tuple[int, int] = REFERENCE_SIZE, repeats: int = 9) -> float:
    """Median milliseconds of one reference pass at ``size`` (wall clock around
    ``ctx.finish()``, after a warm-up)."""
    program = ShaderCache(ctx).program(vertex="common/fullscreen.vert",
                                       fragment=REFERENCE_SHADER)
    target = ctx.texture(size, 4)
    fbo = ctx.framebuffer(color_attachments=[target])
    vao = ctx.vertex_array(program, [])
    previous = ctx.fbo
    try:
        fbo.use()
        times = time_gpu(ctx, lambda: vao.render(moderngl.TRIANGLES, vertices=3),
                         repeats=repeats, warmup=2, warmup_s=WARMUP_S)
        return statistics.median(times) * 1000.0
    finally:
        # never leave a released framebuffer bound (moderngl rebinds ctx.fbo after making
        # any framebuffer: GL_INVALID_OPERATION later); framebuffer 0 is always valid
        (previous if previous is not None else ctx.detect_framebuffer(0)).use()
        for obj in (vao, fbo, target, program):
            obj.release()


def load_average() -> list[float]:
    """The 1, 5 and 15 minute load averages (empty where the platform has none)."""
    try:
        return [round(v, 2) for v in os.getloadavg()]
    except OSError:
        return []
