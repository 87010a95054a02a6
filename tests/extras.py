"""Skipping a test that needs one of noisefx's optional extras when it is not installed.

``need_extra("report")`` at a module's top skips the whole module, inside a test only that
test; the reason names the extra and how to install it. The extras and the module each one
brings are pyproject.toml's ``[project.optional-dependencies]`` (CI installs them all, so
there these tests run).
"""

from __future__ import annotations

from types import ModuleType

import pytest

EXTRAS = {"bench": "pyfastnoiselite", "report": "matplotlib", "demo": "imgui_bundle",
          "video": "av"}


def need_extra(extra: str) -> ModuleType:
    """The module that the extra ``extra`` installs, or skip: "needs the 'bench' extra
    (pyfastnoiselite): pip install 'noisefx[bench]'"."""
    __tracebackhide__ = True     # the skip is reported at the test's line, not here
    module = EXTRAS[extra]
    return pytest.importorskip(module, reason=f"needs the {extra!r} extra ({module}): "
                                              f"pip install 'noisefx[{extra}]'")
