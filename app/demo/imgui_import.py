"""Importing Dear ImGui (``imgui_bundle``, the optional ``demo`` extra) safely.

Measured (imgui-bundle 1.93): importing ``imgui_bundle`` sets ``PYGLFW_LIBRARY`` to the libglfw
it ships, so a ``glfw`` imported after it binds that library instead of the one the glfw package
found. :func:`load_imgui` therefore imports ``glfw`` first (the window's own library stays in
use) and puts ``PYGLFW_LIBRARY`` back as it was, so nothing later (a subprocess, a late import)
sees imgui_bundle's choice.
"""

from __future__ import annotations

import os
from types import ModuleType

PANEL_HINT = "noisefx: the panel needs the demo extra: pip install 'noisefx[demo]'"
_ENV = "PYGLFW_LIBRARY"


def load_imgui() -> ModuleType | None:
    """``imgui_bundle.imgui``, or None when imgui_bundle is not installed (or fails to load)."""
    try:
        import glfw  # noqa: F401  (first: binds the glfw package to its own library)
    except Exception:  # ImportError, or no libglfw: the headless panel needs no glfw
        pass
    saved = os.environ.get(_ENV)
    try:
        from imgui_bundle import imgui
    except Exception:  # ImportError (no extra), or its native module failing to load
        return None
    finally:
        if saved is None:
            os.environ.pop(_ENV, None)
        else:
            os.environ[_ENV] = saved
    return imgui
