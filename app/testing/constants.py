"""The plain constants of :mod:`noisefx.testing`, in a module that imports nothing, so the
package and its modules can share them without an import cycle (documented where the package
exports them)."""

from __future__ import annotations

__all__ = ["DIFF_GAIN", "UPDATE_COMMAND"]

DIFF_GAIN = 16
"""Magnification of a failure's diff image: a difference of 16 levels shows at full brightness."""

UPDATE_COMMAND = "pytest --update-goldens"
"""The command a missing golden's message names (it writes the goldens and renderer files)."""
