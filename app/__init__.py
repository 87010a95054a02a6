"""noisefx: GPU Perlin/simplex noise and the real-time effects built on it.

The public API (docs/api.md; everything else is internal and may change):

* :func:`render` / :class:`Renderer`: frames of a scene as numpy arrays, equal to
  ``noisefx capture`` pixel for pixel;
* :mod:`noisefx.noise`: the noise functions, sampled into numpy (``sample``) or exported as
  self-contained GLSL for your own shader (``glsl``);
* :func:`glsl_path` / :func:`resolve`: the GLSL library for shaders that prefer
  ``#include "noisefx/..."``;
* :mod:`noisefx.testing`: the golden-image rules and a pytest plugin (``golden`` fixture,
  ``--update-goldens``).

``import noisefx`` is cheap: the names above are imported on first use (PEP 562), because
pytest loads the plugin, and so this package, in every session of every environment that has
noisefx installed (importing the renderer costs ~0.25 s: moderngl, the scene schema and every
effect).
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

__version__ = "0.2.0"
"""This release of noisefx (PEP 440; CHANGELOG.md says what changed)."""

if TYPE_CHECKING:
    from noisefx import noise, testing
    from noisefx.capture.renderer import Renderer, render
    from noisefx.gl.resolve import glsl_path, resolve

__all__ = ["Renderer", "__version__", "glsl_path", "noise", "render", "resolve", "testing"]

_LAZY = {"Renderer": "noisefx.capture.renderer", "render": "noisefx.capture.renderer",
         "glsl_path": "noisefx.gl.resolve", "resolve": "noisefx.gl.resolve"}
_MODULES = frozenset({"noise", "testing"})


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name]), name)
    elif name in _MODULES:
        value = importlib.import_module(f"noisefx.{name}")
    else:
        raise AttributeError(f"module 'noisefx' has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})
