"""One headless context per process and backend, made on first use and kept: what the public
API (:func:`noisefx.noise.sample`, :func:`noisefx.render`, the pytest plugin's renderer string)
uses when the caller passes no context.

Making an EGL context costs ~50-100 ms on llvmpipe and every program compiled in it is lost with
it, so the helpers share one. It is never released before the process ends (the driver frees
it then). :func:`shared_context` makes it current before returning it, and leaves it so; a
caller that keeps it calls ``gl.make_current()`` again before later GL work. moderngl's
``with ctx:`` cannot restore a caller's own context afterwards: on EGL (glcontext 3.3) leaving
the block makes *no* context current, whichever was current before (measured). So a script
that uses its own moderngl context beside noisefx makes it current again
(``ctx.__enter__()``) after a call into noisefx.
"""

from __future__ import annotations

from noisefx.gl.context import GLContext, create_headless, resolve_backend

__all__ = ["shared_context"]

_CONTEXTS: dict[str, GLContext] = {}


def shared_context(backend: str = "auto") -> GLContext:
    """The process's headless context for ``backend`` ("auto", "egl" or "osmesa"; ``auto``
    honours ``NOISEFX_BACKEND``), made once, made current. Raises
    :class:`noisefx.gl.context.ContextError` (one line) when none can be made."""
    key = resolve_backend(backend)
    gl = _CONTEXTS.get(key)
    if gl is None:
        gl = _CONTEXTS[key] = create_headless(key)
    gl.make_current()
    return gl
