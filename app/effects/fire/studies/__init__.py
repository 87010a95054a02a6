"""The fire effect's studies: what ``noisefx report`` and ``noisefx bench`` list for it
(:mod:`.sweep`), its knobs for ``noisefx tune`` (:mod:`.tuning`), its stiff and extreme
cases (:mod:`.extremes`) and the frame-against-twin comparison they and the tests measure
with (:mod:`.twin_check`). Nothing that renders imports this package."""

from __future__ import annotations

from noisefx.effects.fire.studies.sweep import SWEEPS
from noisefx.effects.fire.studies.tuning import TUNING

BENCHES = ()

__all__ = ["BENCHES", "SWEEPS", "TUNING"]
