"""The landscape effect's studies: what ``noisefx report`` and ``noisefx bench`` list for it
(:mod:`.sweep`, with its view-distance rows in :mod:`.far` and the screen-space error in
:mod:`.error`), its knobs for ``noisefx tune`` (:mod:`.tuning`), its stiff and extreme cases
(:mod:`.extremes`) and the frames and surfaces they and the tests measure against the float64
twins (:mod:`.twin_check`). Nothing that renders imports this package."""

from __future__ import annotations

from noisefx.effects.landscape.studies.sweep import SWEEPS
from noisefx.effects.landscape.studies.tuning import TUNING

BENCHES = ()

__all__ = ["BENCHES", "SWEEPS", "TUNING"]
