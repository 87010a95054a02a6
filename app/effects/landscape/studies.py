"""The landscape effect's studies: what ``noisefx report`` and ``noisefx bench`` list for it."""

from __future__ import annotations

from noisefx.effects.landscape.sweep import SWEEPS

BENCHES = ()

__all__ = ["BENCHES", "SWEEPS"]
