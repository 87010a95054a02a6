"""The particles effect's studies: what ``noisefx report`` and ``noisefx bench`` list for it."""

from __future__ import annotations

from noisefx.effects.particles.bench import BENCHES
from noisefx.effects.particles.sweeps import SWEEPS

__all__ = ["BENCHES", "SWEEPS"]
