"""Shared test fixtures: one headless GL context factory.

``ctx`` is a moderngl context from one session-wide headless context (EGL unless
``NOISEFX_BACKEND`` says otherwise); after every test that used it, ``ctx.error`` must be
``GL_NO_ERROR``. Tests seed every random source themselves. The goldens (the ``golden``
fixture, ``--update-goldens``) come from noisefx's own pytest plugin, ``noisefx.testing.plugin``;
``golden_renderer`` here names this context's renderer, so the plugin makes no second context.

``--gl41`` runs the tests marked ``gl41`` (the goldens and the bad-input tests) under the GL
4.1 profile (``tests/gl_profile.py``): Mesa overridden to what macOS offers, set in every
test process before its context is made.
"""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from noisefx.gl.context import GLContext, create_headless
from tests import gl_profile

pytest_plugins = ["pytester"]   # tests/test_golden_plugin.py runs the plugin in throwaway projects


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption("--gl41", action="store_true",
                     help="run the tests marked gl41 on Mesa overridden to OpenGL 4.1 without "
                     "compute, storage buffers, image load/store and clip control")


def pytest_configure(config: pytest.Config) -> None:
    # in the controller and in every xdist worker (they get the same options), before any
    # fixture makes a context: Mesa reads the overrides when a context is created
    if config.getoption("--gl41"):
        gl_profile.enter()


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    if not config.getoption("--gl41"):
        return
    keep = [item for item in items if item.get_closest_marker("gl41") is not None]
    dropped = [item for item in items if item.get_closest_marker("gl41") is None]
    if dropped:
        config.hook.pytest_deselected(items=dropped)
    items[:] = keep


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
    # and bound on the default framebuffer: an earlier test may have left moderngl's bound
    # framebuffer one made while another context was current (a noisefx call without ctx=, a
    # command run in process), a name this context does not have, which moderngl binds again
    # after making any framebuffer (GL_INVALID_OPERATION in glBindFramebuffer, seen once in CI
    # in tests/test_upscale.py)
    gl.ctx.detect_framebuffer(0).use()
    _ = gl.ctx.error  # start clean
    yield gl.ctx
    assert gl.ctx.error == "GL_NO_ERROR"


@pytest.fixture(scope="session")
def session_sampler(gl: GLContext) -> Iterator[object]:
    """One GPU noise sampler for the session (programs compile once per function)."""
    from noisefx.noise.sampler import NoiseSampler

    gl.make_current()   # its objects must be the session context's, whatever a test made current
    gl.ctx.detect_framebuffer(0).use()      # and not re-bind one of another (see ctx)
    s = NoiseSampler(gl.ctx)
    yield s
    gl.make_current()
    s.release()


@pytest.fixture
def sampler(gl: GLContext, session_sampler: object) -> object:
    """The session's sampler, its context current: a test before may have left another one
    current (a command run in process makes and drops its own), and GL objects made or bound
    there belong to that context (a framebuffer name of it, bound later here, was
    GL_INVALID_OPERATION in glBindFramebuffer)."""
    gl.make_current()
    return session_sampler


@pytest.fixture
def golden_renderer(gl: GLContext) -> str:
    """The renderer the goldens are compared against: the session context's, which renders them."""
    return gl.renderer
