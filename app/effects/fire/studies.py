"""The fire effect's studies: what ``noisefx report`` and ``noisefx bench`` list for
it, and its knobs for ``noisefx tune``."""

from __future__ import annotations

from noisefx.effects.fire.sweep import SWEEPS
from noisefx.effects.fire.tuning import TUNING

BENCHES = ()

__all__ = ["BENCHES", "SWEEPS", "TUNING"]
