"""The ``particles`` sweep: integrators and step sizes against position error, a stiff field,
and the grid fluid's divergence against pressure iterations - one module per study.

Issue: "Reference: RK4 at dt/16 over T = 2 s from the same start, in the same field. For Euler
/ RK2 / RK4 x a sweep of dt, record ms per step and mean/max position error; fit the
convergence order (expect ~ 1, 2, 4). A stiff case (high-frequency, high-amplitude vortex
field): Euler without substeps drifts or blows up, the adaptive scheme stays bounded - both in
the table. Also fluid: divergence after projection against iteration count and ms."

- :mod:`~noisefx.effects.particles.sweeps.common`: the pools, start states and fields the
  studies share;
- :mod:`~noisefx.effects.particles.sweeps.convergence`: Euler / RK2 / RK4 x dt against RK4 at
  dt_min / 16, the fitted orders and their goal;
- :mod:`~noisefx.effects.particles.sweeps.stiff`: a stiff vortex, no substeps against
  adaptive, and its goal;
- :mod:`~noisefx.effects.particles.sweeps.fluid`: the fluid's divergence against the pressure
  iterations, and its goal;
- :mod:`~noisefx.effects.particles.sweeps.sweep`: the :class:`~noisefx.passes.study.Sweep`
  declaration (cases in order, columns, notes).
"""

from noisefx.effects.particles.sweeps.sweep import SWEEP, SWEEPS

__all__ = ["SWEEP", "SWEEPS"]
