"""What running the grid fluid at a lower rate than the particles costs in error
(``[particles.fluid] step_every``): the fluid advances every N particle steps by N steps'
time and its field is held in between, so the particles see a field that is both integrated
with a longer step and up to N - 1 steps old.

:func:`fluid_rate_rows` measures it the way the particles feel it. From a warmed plume (the
given sources and solids: the particles scene's emitters and ball in the sweep), each rate N
runs ``steps`` particle steps of ``dt``; after every particle step k the velocity the
particles would sample (the state after the last fluid step) is compared with a reference
run at every step with half the step (``dt / 2``, two fluid steps per particle step) at the
end of step k. The error is the RMS of the difference over all face velocities and all k,
divided by the reference's RMS speed over the same: a relative error of the seen field. A
plume is unsteady, so the instantaneous fields of two runs part even when their statistics
agree; two statistics are given too: the relative RMS difference of the time-mean fields
over the run and the ratio of mean kinetic energies. N = 1 is the scene's own time
discretisation error against dt / 2, the scale the others are read against. The ms per
particle step is the median fluid step's ms divided by N.
"""

from __future__ import annotations

import dataclasses
import statistics
import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from noisefx.effects.particles.fluid import FluidGrid, FluidSource
from noisefx.effects.particles.fluid_settings import FluidSettings
from noisefx.passes.api import BuildContext
from noisefx.passes.solids import Solid


def _velocity(grid: FluidGrid) -> np.ndarray:
    """The state's face velocities as float64 (the padding texels are zero in both runs)."""
    return grid.state_array()[..., :3].astype(np.float64)


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    """RMS of a - b over RMS of b."""
    return float(np.sqrt(np.mean((a - b) ** 2) / max(np.mean(b * b), 1e-300)))


def fluid_rate_rows(build: BuildContext, settings: FluidSettings,
                    sources: Sequence[FluidSource], rates: Sequence[int], steps: int = 60,
                    warm_steps: int = 30, dt: float = 1.0 / 30.0, repeats: int = 5,
                    solids: Sequence[Solid] = (), origin: Any = (0.0, 0.0, 0.0)
                    ) -> list[dict[str, Any]]:
    """One row per rate N in ``rates``: ``rate``; ``rel_rms``, the seen field's relative RMS
    error against the dt / 2 reference; ``mean_rel``, the same for the time-mean fields;
    ``ke_ratio``, mean kinetic energy over the reference's; ``fluid_ms``, one fluid step of
    N dt (median of at least ``repeats``); ``ms_per_step`` = ``fluid_ms / N``. ``steps``
    must be a multiple of every N. ``solids`` and ``origin`` as the scene's fluid has them
    (:class:`~noisefx.effects.particles.fluid.FluidGrid`). Grids are made in ``build``
    (released with it by the caller)."""
    if any(steps % n for n in rates):
        raise ValueError(f"{steps} steps: not a multiple of every rate in {list(rates)}")
    settings = dataclasses.replace(settings, step_every=1)
    ctx = build.ctx
    sources = list(sources)
    grid = FluidGrid(build, settings, solids, origin)
    for _ in range(warm_steps):
        grid.step(dt, sources)
    start = grid.snapshot()
    reference = []
    for _ in range(steps):
        grid.step(dt / 2, sources)
        grid.step(dt / 2, sources)
        reference.append(_velocity(grid))
    scale = float(np.sqrt(np.mean([np.mean(r * r) for r in reference])))
    rows = []
    for n in rates:
        grid.restore(start)
        seen, times = [], []
        for k in range(steps):
            if k % n == 0:
                ctx.finish()
                t0 = time.perf_counter()
                grid.step(dt * n, sources)
                ctx.finish()
                times.append((time.perf_counter() - t0) * 1000.0)
                current = _velocity(grid)          # what the particles see until the next
            seen.append(current)
        for _ in range(max(repeats - len(times), 0)):       # enough timed steps at high N
            snap = grid.snapshot()
            ctx.finish()
            t0 = time.perf_counter()
            grid.step(dt * n, sources)
            ctx.finish()
            times.append((time.perf_counter() - t0) * 1000.0)
            grid.restore(snap)
        fluid_ms = statistics.median(times)
        squares = [float(np.mean((s - r) ** 2)) for s, r in zip(seen, reference, strict=True)]
        energy = float(np.mean([np.mean(s * s) for s in seen]))
        rows.append({"rate": int(n), "rel_rms": float(np.sqrt(np.mean(squares))) / scale,
                     "mean_rel": _rel(np.mean(seen, axis=0), np.mean(reference, axis=0)),
                     "ke_ratio": energy / scale ** 2, "fluid_ms": fluid_ms,
                     "ms_per_step": fluid_ms / n, "reference_rms": scale})
    return rows
