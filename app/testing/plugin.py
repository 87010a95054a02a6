"""The noisefx pytest plugin: the ``golden`` fixture and ``--update-goldens``.

Registered as the ``pytest11`` entry point ``noisefx``, so pytest loads it in every session
once noisefx is installed (``-p no:noisefx`` turns it off; with
``PYTEST_DISABLE_PLUGIN_AUTOLOAD`` set, ``-p noisefx`` turns it on). Importing it is cheap:
numpy, Pillow and GL are imported by the fixture, not here.

* ``--update-goldens``: write or rewrite the goldens and their renderer files instead of
  comparing (look at them before committing).
* ``--goldens-dir DIR`` (relative to the invocation folder), else the ini key
  ``noisefx_goldens_dir`` (default ``tests/golden``, relative to the rootdir): where goldens are.
* ``noisefx_results_dir`` (default ``.noisefx-results``, relative to the rootdir): failure
  images go to ``<results>/<test name>/<name>.actual.png``, ``.expected.png``, ``.diff.png``.
* fixtures ``golden`` (:class:`noisefx.testing.Golden`), ``update_goldens`` (bool) and
  ``golden_renderer`` (``str | None``: this run's ``GL_RENDERER``; None asks the shared headless
  context when needed; override it in a conftest to name the context your tests render with).

The options and fixtures are registered by each pytest-xdist worker too (it loads entry points
like any session), and every worker resolves the same folders.
"""

from __future__ import annotations

import hashlib
import re
from pathlib import Path
from typing import TYPE_CHECKING

import pytest

if TYPE_CHECKING:
    from noisefx.testing.golden import Golden

__all__ = ["golden", "golden_renderer", "goldens_dir", "pytest_addoption",
           "pytest_report_header", "results_dir", "update_goldens"]

_UNSAFE = re.compile(r"[^A-Za-z0-9_.\-]+")


def pytest_addoption(parser: pytest.Parser) -> None:
    """Register ``--update-goldens``, ``--goldens-dir`` and the ini keys."""
    group = parser.getgroup("noisefx", "noisefx golden images")
    group.addoption("--update-goldens", action="store_true", default=False,
                    help="write or rewrite the goldens (and their renderer files) from this "
                         "run instead of comparing; look at them before committing")
    group.addoption("--goldens-dir", metavar="DIR", default=None,
                    help="folder of the golden images (default: the ini key "
                         "noisefx_goldens_dir)")
    parser.addini("noisefx_goldens_dir", default="tests/golden",
                  help="folder of the golden images, relative to the rootdir "
                       "(default tests/golden)")
    parser.addini("noisefx_results_dir", default=".noisefx-results",
                  help="folder for the images of failed golden comparisons, relative to the "
                       "rootdir (default .noisefx-results)")


def pytest_report_header(config: pytest.Config) -> str | None:
    """A header line when goldens are being rewritten (nothing otherwise)."""
    if config.getoption("--update-goldens"):
        return f"noisefx: --update-goldens: rewriting the goldens in {goldens_dir(config)}"
    return None


def goldens_dir(config: pytest.Config) -> Path:
    """Where the goldens are: ``--goldens-dir`` or the ini key ``noisefx_goldens_dir``."""
    option = config.getoption("--goldens-dir")
    if option:
        return config.invocation_params.dir / option
    return config.rootpath / str(config.getini("noisefx_goldens_dir"))


def results_dir(config: pytest.Config, test_name: str) -> Path:
    """The folder for ``test_name``'s failure images, under ``noisefx_results_dir``."""
    folder = _UNSAFE.sub("_", test_name).strip("._") or "test"
    if len(folder) > 100:
        folder = f"{folder[:90]}-{hashlib.sha1(folder.encode()).hexdigest()[:8]}"
    return config.rootpath / str(config.getini("noisefx_results_dir")) / folder


@pytest.fixture
def update_goldens(request: pytest.FixtureRequest) -> bool:
    """True when pytest runs with ``--update-goldens``."""
    return bool(request.config.getoption("--update-goldens"))


@pytest.fixture
def golden_renderer() -> str | None:
    """This run's renderer string for the goldens; None: the shared headless context's,
    asked only when needed. Override in a conftest to name the context the tests render with."""
    return None


@pytest.fixture
def golden(request: pytest.FixtureRequest, update_goldens: bool,
           golden_renderer: str | None) -> Golden:
    """``golden(name, image, tolerance=None)``: compare ``image`` with
    ``<goldens dir>/<name>.png`` (or write it with ``--update-goldens``)."""
    from noisefx.testing.golden import Golden  # lazy: numpy and Pillow only for a golden test

    return Golden(goldens_dir=goldens_dir(request.config),
                  results_dir=results_dir(request.config, request.node.name),
                  update=update_goldens, renderer=golden_renderer)
