"""The particles effect's studies: what ``noisefx report`` and ``noisefx bench`` list for
it, and its knobs for ``noisefx tune``."""

from __future__ import annotations

from noisefx.effects.particles.bench import BENCHES
from noisefx.effects.particles.sweeps import SWEEPS
from noisefx.effects.particles.tuning import TUNING

__all__ = ["BENCHES", "SWEEPS", "TUNING"]
