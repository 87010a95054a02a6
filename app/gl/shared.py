"""One headless context per process and backend, made on first use and kept: what the public
API (:func:`noisefx.noise.sample`, :func:`noisefx.render`, the pytest plugin's renderer string)
uses when the caller passes no context.

Making an EGL context costs ~50-100 ms on llvmpipe and every program compiled in it is lost with
it, so the helpers share one. It is never released before the process ends (the driver frees
it then); :func:`shared_context` makes it current again before returning it, since a caller's
own context may have been made current in between.
"""

from __future__ import annotations

from noisefx.gl.context import GLContext, create_headless, resolve_backend

__all__ = ["shared_context"]

_CONTEXTS: dict[str, GLContext] = {}


def shared_context(backend: str = "auto") -> GLContext:
    """The process's headless context for ``backend`` ("auto", "egl" or "osmesa"; ``auto``
    honours ``NOISEFX_BACKEND``), made once and made current. Raises
    :class:`noisefx.gl.context.ContextError` (one line) when none can be made."""
    key = resolve_backend(backend)
    gl = _CONTEXTS.get(key)
    if gl is None:
        gl = _CONTEXTS[key] = create_headless(key)
    gl.make_current()
    return gl
