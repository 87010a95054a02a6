"""Setting a pass's declared GL state, and putting GL's defaults back after it.

The host calls :func:`apply` before every pass and :func:`restore` after it, so blending, depth
and culling never leak from one pass (or frame) into the next. Only this module touches those
switches; passes declare what they need (:class:`noisefx.passes.api.GLState`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import moderngl

if TYPE_CHECKING:
    from noisefx.gl.depth import DepthConvention
    from noisefx.passes.api import GLState

_BLEND = {
    "additive": (moderngl.ONE, moderngl.ONE),
    "premultiplied": (moderngl.ONE, moderngl.ONE_MINUS_SRC_ALPHA),
    "alpha": (moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA),
}
_CULL = {"back": "back", "front": "front"}


def apply(ctx: moderngl.Context, fbo: moderngl.Framebuffer, state: GLState,
          depth: DepthConvention) -> None:
    """Enable exactly what ``state`` asks for and bind ``fbo`` (moderngl keeps the depth write
    mask on the framebuffer and sets it when the framebuffer is bound)."""
    flags = moderngl.NOTHING
    if state.depth_test:
        flags |= moderngl.DEPTH_TEST
        ctx.depth_func = depth.func
    if state.blend is not None:
        flags |= moderngl.BLEND
        ctx.blend_func = _BLEND[state.blend]
        ctx.blend_equation = moderngl.FUNC_ADD
    if state.cull is not None:
        flags |= moderngl.CULL_FACE
        ctx.cull_face = _CULL[state.cull]
    if state.program_point_size:
        flags |= moderngl.PROGRAM_POINT_SIZE
    ctx.enable_only(flags)
    fbo.depth_mask = state.depth_write
    fbo.use()


def restore(ctx: moderngl.Context, fbo: moderngl.Framebuffer) -> None:
    """GL's defaults for everything :func:`apply` or a pass may have changed; ``fbo`` (the
    scene's) bound again with depth writes on."""
    ctx.enable_only(moderngl.NOTHING)
    fbo.depth_mask = True
    fbo.color_mask = (True, True, True, True)
    fbo.use()
    ctx.depth_func = "<"
    ctx.blend_func = (moderngl.ONE, moderngl.ZERO)
    ctx.blend_equation = moderngl.FUNC_ADD
    ctx.cull_face = "back"
    ctx.front_face = "ccw"
    ctx.wireframe = False
    ctx.point_size = 1.0
    ctx.line_width = 1.0
