"""Shared test fixtures: one headless GL context factory, the golden-image switch.

``ctx`` is a moderngl context from one session-wide headless context (EGL unless
``NOISEFX_BACKEND`` says otherwise); after every test that used it, ``ctx.error`` must be
``GL_NO_ERROR``. Tests seed every random source themselves.
"""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from noisefx.gl.context import GLContext, create_headless


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption("--update-goldens", action="store_true", default=False,
                     help="rewrite tests/golden/*.png from the current renderer (look at them!)")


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
def update_goldens(request: pytest.FixtureRequest) -> bool:
    return bool(request.config.getoption("--update-goldens"))
