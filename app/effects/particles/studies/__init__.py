"""The particles effect's studies: what ``noisefx report`` and ``noisefx bench`` list for it
(the ``particles`` sweep, :mod:`.sweep`, one module per study: :mod:`.convergence`,
:mod:`.stiff`, :mod:`.fluid`, :mod:`.fluid_rate`, sharing :mod:`.common`; the benchmark,
:mod:`.bench` with :mod:`.scaling`), its knobs for ``noisefx tune`` (:mod:`.tuning`), its
stiff and extreme cases (:mod:`.extremes`), the mixed pool the GPU step is checked against
its twin on (:mod:`.twin_check`) and a pool outside any scene (:mod:`.standalone`), which
they and the tests step. Nothing that renders imports this package."""

from __future__ import annotations

from noisefx.effects.particles.studies.bench import BENCHES
from noisefx.effects.particles.studies.sweep import SWEEPS
from noisefx.effects.particles.studies.tuning import TUNING

__all__ = ["BENCHES", "SWEEPS", "TUNING"]
