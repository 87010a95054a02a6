"""Setting a pass's declared GL state, and putting GL's defaults back after it.

The host calls :func:`apply` before every pass and :func:`restore` after it, so blending, depth
and culling never leak from one pass (or frame) into the next. Only this module touches those
switches; passes declare what they need (:class:`GLState`).
"""

from __future__ import annotations

from dataclasses import dataclass

import moderngl

from noisefx.gl.depth import DepthConvention
from noisefx.gl.rawgl import RawGL


@dataclass(frozen=True)
class GLState:
    """The GL state a pass draws with; the host sets it before the pass and restores the
    defaults after (so nothing leaks into the next pass or frame).

    ``blend``: None, "additive" (ONE, ONE), "premultiplied" (ONE, ONE_MINUS_SRC_ALPHA) or
    "alpha" (SRC_ALPHA, ONE_MINUS_SRC_ALPHA). ``cull``: None, "back" or "front". The depth
    comparison follows the host's depth convention (reversed-Z: GREATER). ``depth_clamp``:
    GL_DEPTH_CLAMP (primitives not clipped at the near and far planes, their depth clamped
    instead), for a pass whose fragment shader writes its own depth and discards what lies
    outside near..far (the occluders rasterize bounding boxes that may cross the far plane);
    set through raw GL (:mod:`noisefx.gl.rawgl`), so a context without its function pointers
    draws without it. ``at_far``: the depth test also passes at equal depth (reversed-Z:
    GEQUAL, else LEQUAL), so a full-screen pass drawn at the far plane (the sky) covers only
    the pixels still at the clear depth.
    """

    depth_test: bool = False
    depth_write: bool = False
    blend: str | None = None
    cull: str | None = None
    program_point_size: bool = False
    depth_clamp: bool = False
    at_far: bool = False

    def __post_init__(self) -> None:
        if self.blend not in (None, "additive", "premultiplied", "alpha"):
            raise ValueError(f"unknown blend mode {self.blend!r}")
        if self.cull not in (None, "back", "front"):
            raise ValueError(f"unknown cull mode {self.cull!r}")


_BLEND = {
    "additive": (moderngl.ONE, moderngl.ONE),
    "premultiplied": (moderngl.ONE, moderngl.ONE_MINUS_SRC_ALPHA),
    "alpha": (moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA),
}
_CULL = {"back": "back", "front": "front"}


def apply(ctx: moderngl.Context, fbo: moderngl.Framebuffer, state: GLState,
          depth: DepthConvention, raw: RawGL | None = None) -> None:
    """Enable exactly what ``state`` asks for and bind ``fbo`` (moderngl keeps the depth write
    mask on the framebuffer and sets it when the framebuffer is bound); ``raw`` sets what
    moderngl has no switch for (depth clamping)."""
    flags = moderngl.NOTHING
    if state.depth_test:
        flags |= moderngl.DEPTH_TEST
        ctx.depth_func = depth.func + ("=" if state.at_far else "")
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
    if raw is not None:
        raw.depth_clamp(state.depth_clamp)
    fbo.depth_mask = state.depth_write
    fbo.use()


def restore(ctx: moderngl.Context, fbo: moderngl.Framebuffer, raw: RawGL | None = None
            ) -> None:
    """GL's defaults for everything :func:`apply` or a pass may have changed; ``fbo`` (the
    scene's) bound again with depth writes on (and depth clamping off, through ``raw``)."""
    ctx.enable_only(moderngl.NOTHING)
    if raw is not None:
        raw.depth_clamp(False)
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
