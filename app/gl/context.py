"""OpenGL contexts: headless EGL, headless OSMesa (fallback) and a glfw window.

Every path yields a :class:`GLContext`: a moderngl context plus the backend name and a function
pointer lookup (for the few queries moderngl does not wrap, see :func:`gl_limits`). Headless
contexts have no usable default framebuffer: passes render into their own targets.

Failures become :class:`ContextError` with one line naming what is missing and what to do.
Backend choice: ``create_headless("auto" | "egl" | "osmesa")``; ``auto`` honours the environment
variable ``NOISEFX_BACKEND`` and otherwise tries EGL, then OSMesa. On machines with several EGL
devices, glcontext's ``GLCONTEXT_DEVICE_INDEX`` picks one (check the renderer string).
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import moderngl

from noisefx.gl.rawgl import remember_proc

MIN_GL = 400  # tessellation shaders need OpenGL 4.0
BACKENDS = ("auto", "egl", "osmesa")
ENV_BACKEND = "NOISEFX_BACKEND"

# GL enums moderngl's ctx.info does not report
_GL_LIMITS = {
    "GL_MAX_TESS_GEN_LEVEL": 0x8E7E,
    "GL_MAX_PATCH_VERTICES": 0x8E7D,
    "GL_MAX_TRANSFORM_FEEDBACK_BUFFERS": 0x8E70,
    "GL_MAX_TRANSFORM_FEEDBACK_SEPARATE_ATTRIBS": 0x8C8B,
    "GL_MAX_TRANSFORM_FEEDBACK_INTERLEAVED_COMPONENTS": 0x8C8A,
}


class ContextError(Exception):
    """No suitable OpenGL context; the message is one line with a remedy."""


@dataclass
class GLContext:
    """A live moderngl context and how it was made."""

    ctx: moderngl.Context
    backend: str                      # "egl", "osmesa" or "window"
    proc: Callable[[str], int]        # GL function pointer lookup
    _release: list[Callable[[], None]] = field(default_factory=list, repr=False)

    def __post_init__(self) -> None:
        remember_proc(self.ctx, self.proc)   # for noisefx.gl.rawgl (clip control, float depth)

    @property
    def renderer(self) -> str:
        return str(self.ctx.info["GL_RENDERER"])

    @property
    def version(self) -> str:
        return str(self.ctx.info["GL_VERSION"])

    def make_current(self) -> None:
        """Make this context current on this thread and leave it so.

        (moderngl's ``with ctx:`` restores the previously current context on exit, which for a
        fresh standalone context can be *none*; callers that want it to stay current use this.)
        """
        self.ctx.__enter__()

    def release(self) -> None:
        """Destroy the context (idempotent)."""
        while self._release:
            self._release.pop()()


def resolve_backend(backend: str) -> str:
    """The backend to try: an explicit choice wins, then ``NOISEFX_BACKEND``, then ``auto``."""
    if backend == "auto":
        backend = os.environ.get(ENV_BACKEND, "auto").strip().lower() or "auto"
        if backend not in BACKENDS:
            raise ContextError(f"{ENV_BACKEND}={backend!r} is not one of {', '.join(BACKENDS)}")
    if backend not in BACKENDS:
        raise ContextError(f"unknown backend {backend!r}: use one of {', '.join(BACKENDS)}")
    return backend


def create_headless(backend: str = "auto") -> GLContext:
    """A headless GL >= 4.0 core context; ``auto`` tries EGL then OSMesa."""
    choice = resolve_backend(backend)
    if choice == "egl":
        return _create_egl()
    if choice == "osmesa":
        return _create_osmesa()
    errors = []
    for make in (_create_egl, _create_osmesa):
        try:
            return make()
        except ContextError as exc:
            errors.append(str(exc))
    raise ContextError("no headless OpenGL: " + " | ".join(errors))


def _check_version(ctx: moderngl.Context, backend: str) -> None:
    if ctx.version_code < MIN_GL:
        renderer = ctx.info.get("GL_RENDERER", "?")
        raise ContextError(f"{backend}: OpenGL {ctx.version_code / 100:.1f} on {renderer}; "
                           "noisefx needs OpenGL 4.0 core (tessellation): update Mesa or drivers")


# -- EGL -------------------------------------------------------------------------------------

def _egl_proc() -> Callable[[str], int]:
    name = ctypes.util.find_library("EGL") or "libEGL.so.1"
    lib = ctypes.CDLL(name)
    lib.eglGetProcAddress.restype = ctypes.c_void_p
    lib.eglGetProcAddress.argtypes = [ctypes.c_char_p]
    return lambda fn: lib.eglGetProcAddress(fn.encode()) or 0


def _create_egl() -> GLContext:
    try:
        ctx = moderngl.create_context(standalone=True, backend="egl", require=MIN_GL)
    except ValueError as exc:  # "Requested OpenGL version 400, got version 330"
        raise ContextError(f"egl: {exc}; noisefx needs OpenGL 4.0 core (tessellation)") from None
    except Exception as exc:  # glcontext raises plain Exceptions for a missing libEGL etc.
        raise ContextError(f"egl unavailable ({str(exc).strip() or type(exc).__name__}): "
                           "install libegl1 and libegl-mesa0, or use --backend osmesa") from None
    _check_version(ctx, "egl")
    return GLContext(ctx, "egl", _egl_proc(), [ctx.release])


# -- OSMesa ----------------------------------------------------------------------------------

_OSMESA_FORMAT, _OSMESA_RGBA = 0x22, 0x1908
_OSMESA_DEPTH_BITS, _OSMESA_STENCIL_BITS = 0x30, 0x31
_OSMESA_PROFILE, _OSMESA_CORE_PROFILE = 0x33, 0x34
_OSMESA_MAJOR, _OSMESA_MINOR = 0x36, 0x37
_GL_UNSIGNED_BYTE = 0x1401


class _OSMesaLoader:
    """What moderngl needs from a foreign context: function pointers and enter/exit/release."""

    def __init__(self, lib: ctypes.CDLL) -> None:
        self.lib = lib

    def load_opengl_function(self, name: str) -> int:
        return self.lib.OSMesaGetProcAddress(name.encode()) or 0

    def __enter__(self) -> None:
        return None

    def __exit__(self, *args: object) -> None:
        return None

    def release(self) -> None:
        return None


def _load_osmesa() -> ctypes.CDLL:
    candidates = [os.environ.get("NOISEFX_OSMESA_LIBRARY", ""), "libOSMesa.so.8",
                  ctypes.util.find_library("OSMesa") or "", "libOSMesa.so.6"]
    for name in filter(None, candidates):
        try:
            lib = ctypes.CDLL(name)
        except OSError:
            continue
        lib.OSMesaCreateContextAttribs.restype = ctypes.c_void_p
        lib.OSMesaCreateContextAttribs.argtypes = [ctypes.POINTER(ctypes.c_int), ctypes.c_void_p]
        lib.OSMesaMakeCurrent.restype = ctypes.c_ubyte
        lib.OSMesaMakeCurrent.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_int,
                                          ctypes.c_int, ctypes.c_int]
        lib.OSMesaGetProcAddress.restype = ctypes.c_void_p
        lib.OSMesaGetProcAddress.argtypes = [ctypes.c_char_p]
        lib.OSMesaDestroyContext.argtypes = [ctypes.c_void_p]
        return lib
    raise ContextError("osmesa unavailable: libOSMesa not found; install it with "
                       "`apt-get install libosmesa6` (or set NOISEFX_OSMESA_LIBRARY)")


def _create_osmesa() -> GLContext:
    lib = _load_osmesa()
    attrs = (ctypes.c_int * 13)(_OSMESA_FORMAT, _OSMESA_RGBA, _OSMESA_DEPTH_BITS, 24,
                                _OSMESA_STENCIL_BITS, 8, _OSMESA_PROFILE, _OSMESA_CORE_PROFILE,
                                _OSMESA_MAJOR, 4, _OSMESA_MINOR, 5, 0)
    handle = lib.OSMesaCreateContextAttribs(attrs, None)
    if not handle:  # fall back to 4.0, the least noisefx can work with
        attrs[9], attrs[11] = 4, 0
        handle = lib.OSMesaCreateContextAttribs(attrs, None)
    if not handle:
        raise ContextError("osmesa: could not create an OpenGL 4.x core context "
                           "(Mesa too old?); try --backend egl")
    # OSMesa needs a colour buffer to make a context current; we render into our own FBOs.
    buffer = (ctypes.c_ubyte * (4 * 4 * 4))()
    if not lib.OSMesaMakeCurrent(handle, buffer, _GL_UNSIGNED_BYTE, 4, 4):
        lib.OSMesaDestroyContext(handle)
        raise ContextError("osmesa: OSMesaMakeCurrent failed; try --backend egl")
    loader = _OSMesaLoader(lib)
    try:
        ctx = moderngl.create_context(context=loader, standalone=True, require=MIN_GL)
    except ValueError as exc:
        lib.OSMesaDestroyContext(handle)
        raise ContextError(f"osmesa: {exc}; noisefx needs OpenGL 4.0 core") from None
    _check_version(ctx, "osmesa")

    def release() -> None:
        ctx.release()
        lib.OSMesaDestroyContext(handle)
        keep.clear()

    keep = [buffer, loader]  # the buffer must outlive the context
    return GLContext(ctx, "osmesa", loader.load_opengl_function, [release])


# -- limits ----------------------------------------------------------------------------------

def gl_limits(gl: GLContext) -> dict[str, Any]:
    """The limits later passes depend on (tessellation, patches, transform feedback, compute)."""
    info = gl.ctx.info
    limits: dict[str, Any] = {}
    get = gl.proc("glGetIntegerv")
    if get:
        fn = ctypes.CFUNCTYPE(None, ctypes.c_uint, ctypes.POINTER(ctypes.c_int))(get)
        for name, enum in _GL_LIMITS.items():
            value = ctypes.c_int(-1)
            fn(enum, ctypes.byref(value))
            limits[name] = value.value
        _ = gl.ctx.error  # clear a GL_INVALID_ENUM a driver without an enum may raise
    for name in ("GL_MAX_COMPUTE_WORK_GROUP_COUNT", "GL_MAX_COMPUTE_WORK_GROUP_SIZE",
                 "GL_MAX_TEXTURE_SIZE", "GL_MAX_UNIFORM_BLOCK_SIZE", "GL_MAX_SAMPLES"):
        if name in info:
            value = info[name]
            limits[name] = list(value) if isinstance(value, tuple) else value
    return limits
