"""Shared test fixtures: one headless GL context factory.

``ctx`` is a moderngl context from one session-wide headless context (EGL unless
``NOISEFX_BACKEND`` says otherwise); after every test that used it, ``ctx.error`` must be
``GL_NO_ERROR``. Tests seed every random source themselves. The goldens (the ``golden``
fixture, ``--update-goldens``) come from noisefx's own pytest plugin, ``noisefx.testing.plugin``;
``golden_renderer`` here names this context's renderer, so the plugin makes no second context.
"""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from noisefx.gl.context import GLContext, create_headless

pytest_plugins = ["pytester"]   # tests/test_golden_plugin.py runs the plugin in throwaway projects


@pytest.fixture(scope="session")
def gl() -> Iterator[GLContext]:
    """The session's headless context (fails, not skips, when none can be made)."""
    context = create_headless("auto")
    yield context
    context.release()


@pytest.fixture
def ctx(gl: GLContext) -> Iterator[object]:
    """The moderngl context; asserts the test left no GL error behind."""
    gl.make_current()  # even if an earlier test made (and dropped) another context
    _ = gl.ctx.error  # start clean
    yield gl.ctx
    assert gl.ctx.error == "GL_NO_ERROR"


@pytest.fixture(scope="session")
def sampler(gl: GLContext) -> Iterator[object]:
    """One GPU noise sampler for the session (programs compile once per function)."""
    from noisefx.noise.sampler import NoiseSampler

    s = NoiseSampler(gl.ctx)
    yield s
    s.release()


@pytest.fixture
def golden_renderer(gl: GLContext) -> str:
    """The renderer the goldens are compared against: the session context's, which renders them."""
    return gl.renderer
