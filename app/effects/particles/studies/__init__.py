"""The particles effect's studies: what ``noisefx report`` and ``noisefx bench`` list for it
(the ``particles`` sweep, :mod:`.sweep`, one module per study: :mod:`.convergence`,
:mod:`.stiff`, :mod:`.fluid`, :mod:`.fluid_rate`, sharing :mod:`.common`; the benchmark,
:mod:`.bench` with :mod:`.scaling`; the step's profile and its fixed part's cheaper settings,
:mod:`.profile`), its knobs for ``noisefx tune`` (:mod:`.tuning`), its
stiff and extreme cases (:mod:`.extremes`), the mixed pool the GPU step is checked against
its twin on (:mod:`.twin_check`) and a pool outside any scene (:mod:`.standalone`), which
they and the tests step. Nothing that renders imports this package."""

from __future__ import annotations

from noisefx.effects.particles.studies import profile
from noisefx.effects.particles.studies.bench import BENCHES as STEP_BENCHES
from noisefx.effects.particles.studies.sweep import SWEEPS
from noisefx.effects.particles.studies.tuning import TUNING

BENCHES = (*STEP_BENCHES, *profile.BENCHES)

__all__ = ["BENCHES", "SWEEPS", "TUNING"]
