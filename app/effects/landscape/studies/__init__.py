"""The landscape effect's studies: what ``noisefx report`` and ``noisefx bench`` list for it
(:mod:`.sweep`, with its view-distance rows in :mod:`.far` and the screen-space error in
:mod:`.error`; :mod:`.normals`, the normal split against every octave per pixel), its knobs
for ``noisefx tune`` (:mod:`.tuning`), its stiff and extreme cases (:mod:`.extremes`) and the
frames and surfaces they and the tests measure against the float64 twins (:mod:`.twin_check`).
Nothing that renders imports this package."""

from __future__ import annotations

from noisefx.effects.landscape.studies import normals, sweep
from noisefx.effects.landscape.studies.tuning import TUNING

SWEEPS = sweep.SWEEPS + normals.SWEEPS
BENCHES = ()

__all__ = ["BENCHES", "SWEEPS", "TUNING"]
