"""Where the shipped data lives: ``glsl/`` and ``assets/``.

In a source checkout they sit beside the package (``<repo>/glsl``); a wheel installs them inside
the package (``app/glsl``, ``app/assets``, see pyproject's package-dir mapping). Both layouts are
found without any environment variable, so an installed ``noisefx`` works from any directory.
"""

from __future__ import annotations

from pathlib import Path

_PKG = Path(__file__).resolve().parent


def _data_dir(name: str) -> Path:
    for candidate in (_PKG / name, _PKG.parent / name):
        if candidate.is_dir():
            return candidate
    raise FileNotFoundError(f"noisefx data folder '{name}' not found beside {_PKG}")


GLSL_ROOT: Path = _data_dir("glsl")
ASSETS_ROOT: Path = _data_dir("assets")
SCENES_ROOT: Path = ASSETS_ROOT / "scenes"
