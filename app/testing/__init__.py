"""Golden-image testing for anyone's scenes: the comparison rules and the pytest plugin.

``compare(actual, expected, tolerance=None)`` measures two 8-bit images (no GL, no files);
``assert_matches_golden(image, path, ...)`` compares with a golden PNG, writes it on update and
leaves failure images; the pytest plugin (:mod:`noisefx.testing.plugin`, loaded automatically)
gives tests the ``golden`` fixture and ``--update-goldens``. :data:`DEFAULT` is for a golden made
by the same renderer, :data:`CROSS_DRIVER` for one made by another; the reasons for every number
are in :mod:`noisefx.testing.rules`. docs/testing-your-scenes.md shows a whole project.

Importing this package is cheap (pytest imports it in every session through the plugin): the
names below are loaded from their modules on first use.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from noisefx.testing import constants as _constants

if TYPE_CHECKING:
    from noisefx.testing.golden import (
        Golden,
        assert_matches_golden,
        renderer_file,
    )
    from noisefx.testing.rules import (
        CROSS_DRIVER,
        DEFAULT,
        Comparison,
        Tolerance,
        compare,
        largest_cluster,
    )

__all__ = ["CROSS_DRIVER", "DEFAULT", "DIFF_GAIN", "UPDATE_COMMAND", "Comparison", "Golden",
           "Tolerance", "assert_matches_golden", "compare", "largest_cluster", "renderer_file"]

DIFF_GAIN = _constants.DIFF_GAIN
"""Magnification of a failure's diff image: a difference of 16 levels shows at full brightness."""

UPDATE_COMMAND = _constants.UPDATE_COMMAND
"""The command a missing golden's message names (it writes the goldens and renderer files)."""

_HOME = {"CROSS_DRIVER": "rules", "DEFAULT": "rules", "Comparison": "rules",
         "Tolerance": "rules", "compare": "rules", "largest_cluster": "rules",
         "Golden": "golden",
         "assert_matches_golden": "golden", "renderer_file": "golden"}


def __getattr__(name: str) -> Any:
    """The public names, imported from their modules on first use (PEP 562)."""
    home = _HOME.get(name)
    if home is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{home}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    """The module's names, the lazily loaded ones included."""
    return sorted({*globals(), *__all__})
