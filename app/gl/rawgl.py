"""The few GL calls moderngl does not wrap, through the context's own function pointers (clip
control, depth clamping, float depth storage, depth blits, glGetIntegerv).

``proc_of(ctx)`` finds the lookup that :class:`noisefx.gl.context.GLContext` stored on the moderngl
context (EGL, OSMesa and glfw each have their own; an OSMesa context must not get libGL's
pointers). A context made elsewhere has none: callers then fall back (standard depth).
"""

from __future__ import annotations

import ctypes
from collections.abc import Callable
from typing import Any

import moderngl

GL_TEXTURE_2D = 0x0DE1
GL_DEPTH_COMPONENT = 0x1902
GL_DEPTH_COMPONENT32F = 0x8CAC
GL_FLOAT = 0x1406
GL_TEXTURE_INTERNAL_FORMAT = 0x1003
GL_READ_FRAMEBUFFER, GL_DRAW_FRAMEBUFFER = 0x8CA8, 0x8CA9
GL_DEPTH_BUFFER_BIT = 0x100
GL_NEAREST = 0x2600
GL_LOWER_LEFT = 0x8CA1
GL_NEGATIVE_ONE_TO_ONE, GL_ZERO_TO_ONE = 0x935E, 0x935F
GL_DEPTH_CLAMP = 0x864F

_PROC_KEY = "noisefx.proc"
_u, _i = ctypes.c_uint, ctypes.c_int


def remember_proc(ctx: moderngl.Context, proc: Callable[[str], int]) -> None:
    """Store ``proc`` (GL name -> function pointer) on ``ctx`` for :func:`proc_of`."""
    extra = ctx.extra if isinstance(ctx.extra, dict) else {}
    extra[_PROC_KEY] = proc
    ctx.extra = extra


def proc_of(ctx: moderngl.Context) -> Callable[[str], int] | None:
    extra = ctx.extra
    return extra.get(_PROC_KEY) if isinstance(extra, dict) else None


class RawGL:
    """ctypes wrappers for clip control, depth clamping, float depth storage and depth
    blits."""

    def __init__(self, ctx: moderngl.Context, proc: Callable[[str], int]) -> None:
        self.ctx = ctx

        def fn(name: str, *args: Any) -> Any:
            ptr = proc(name)
            return ctypes.CFUNCTYPE(None, *args)(ptr) if ptr else None

        self._clip = fn("glClipControl", _u, _u)
        self._bind_tex = fn("glBindTexture", _u, _u)
        self._tex_image = fn("glTexImage2D", _u, _i, _i, _i, _i, _i, _u, _u, ctypes.c_void_p)
        self._level = fn("glGetTexLevelParameteriv", _u, _i, _u, ctypes.POINTER(_i))
        self._bind_fb = fn("glBindFramebuffer", _u, _u)
        self._blit = fn("glBlitFramebuffer", _i, _i, _i, _i, _i, _i, _i, _i, _u, _u)
        self._get_int = fn("glGetIntegerv", _u, ctypes.POINTER(_i))
        self._enable = fn("glEnable", _u)
        self._disable = fn("glDisable", _u)

    @classmethod
    def of(cls, ctx: moderngl.Context) -> RawGL | None:
        proc = proc_of(ctx)
        return cls(ctx, proc) if proc else None

    @property
    def has_clip_control(self) -> bool:
        """Whether glClipControl may be called: core in OpenGL 4.5, or through
        GL_ARB_clip_control below it. The pointer alone says nothing: eglGetProcAddress may
        return one for a function the context does not support (EGL 1.5, section 3.10), so
        the version or the extension string decides."""
        supported = (self.ctx.version_code >= 450
                     or "GL_ARB_clip_control" in self.ctx.extensions)
        return self._clip is not None and supported

    def clip_control(self, zero_to_one: bool) -> None:
        """Depth range of NDC: [0, 1] (reversed-Z) or GL's default [-1, 1]."""
        if self._clip is not None:
            self._clip(GL_LOWER_LEFT, GL_ZERO_TO_ONE if zero_to_one else GL_NEGATIVE_ONE_TO_ONE)

    def depth_clamp(self, on: bool) -> None:
        """``GL_DEPTH_CLAMP`` on or off (GL 3.2 core): with it on, primitives are not clipped
        at the near and far planes and their window depth is clamped to the depth range
        instead (moderngl has no flag for it)."""
        call = self._enable if on else self._disable
        if call is not None:
            call(GL_DEPTH_CLAMP)

    def integer(self, enum: int, default: int) -> int:
        """``glGetIntegerv(enum)`` (limits moderngl's ``ctx.info`` lacks), ``default`` when the
        driver does not know the enum."""
        if self._get_int is None:
            return default
        value = _i(-1)
        self._get_int(enum, ctypes.byref(value))
        _ = self.ctx.error            # clear a GL_INVALID_ENUM
        return value.value if value.value > 0 else default

    def integers(self, enum: int, count: int = 1) -> tuple[int, ...] | None:
        """``glGetIntegerv(enum)`` as ``count`` values (state to save and put back), None when
        the driver has no glGetIntegerv or does not know the enum."""
        if self._get_int is None:
            return None
        values = (_i * max(count, 4))(*([-1] * max(count, 4)))
        self._get_int(enum, values)
        if self.ctx.error != "GL_NO_ERROR":
            return None
        return tuple(values[:count])

    def make_depth32f(self, texture: moderngl.Texture) -> bool:
        """Re-specify a moderngl depth texture's storage as 32-bit float; True on success."""
        if self._bind_tex is None or self._tex_image is None:
            return False
        w, h = texture.size
        self._bind_tex(GL_TEXTURE_2D, texture.glo)
        self._tex_image(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT32F, w, h, 0, GL_DEPTH_COMPONENT,
                        GL_FLOAT, None)
        fmt = _i(0)
        if self._level is not None:
            self._level(GL_TEXTURE_2D, 0, GL_TEXTURE_INTERNAL_FORMAT, ctypes.byref(fmt))
        self._bind_tex(GL_TEXTURE_2D, 0)
        return fmt.value == GL_DEPTH_COMPONENT32F

    def blit_depth(self, src: moderngl.Framebuffer, dst: moderngl.Framebuffer,
                   size: tuple[int, int]) -> None:
        """Copy the depth of ``src`` into ``dst`` (same size and format); rebinds ``src``."""
        w, h = size
        self._bind_fb(GL_READ_FRAMEBUFFER, src.glo)
        self._bind_fb(GL_DRAW_FRAMEBUFFER, dst.glo)
        self._blit(0, 0, w, h, 0, 0, w, h, GL_DEPTH_BUFFER_BIT, GL_NEAREST)
        src.use()  # moderngl's idea of the bound framebuffer is right again
