"""The fluid-rate study of the particles sweep (``kind = fluid_rate``): what advancing the
grid fluid only every N particle steps (``[particles.fluid] step_every``) costs in error and
saves in ms, on the bundled particles scene's own fluid, emitters and solids. The fluid
advances every N particle steps by N steps' time and its field is held in between, so the
particles see a field that is both integrated with a longer step and up to N - 1 steps old.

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

The sweep: a 1 s warm-up, then 2 s (--quick 1 s) at each rate. The goal row reads a rate as
safe where its errors (the seen field's, the time-mean field's and the kinetic energy's) stay
within :data:`SAFE_FACTOR` times the scene's own step's (rate 1 against dt / 2; for the
energy at least :data:`SAFE_ENERGY`).
"""

from __future__ import annotations

import dataclasses
import math
import statistics
import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from noisefx.effects.particles.fluid import FluidGrid, FluidSource
from noisefx.effects.particles.fluid_settings import FluidSettings
from noisefx.effects.particles.particles import fluid_sources
from noisefx.effects.particles.studies.common import FRAME_DT, goal_row, rows_of_kind
from noisefx.passes.api import BuildContext
from noisefx.passes.solids import Solid
from noisefx.passes.study import Case, Row, Session

# -- the measurement ---------------------------------------------------------------------------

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


# -- the study ---------------------------------------------------------------------------------

RATES = {False: (1, 2, 3, 4), True: (1, 2)}
STEPS = {False: 60, True: 30}            # particle steps of 1/30 s after the warm-up
SAFE_FACTOR = 2.0                        # a rate's errors within 2x the scene step's own
SAFE_ENERGY = 0.05                       # the energy: at least 5 % allowed


def cases(quick: bool) -> list[Case]:
    """One row per rate."""
    return [Case(f"fluid rate: every {n} step{'s' if n > 1 else ''}",
                 {"kind": "fluid_rate", "rate": n})
            for n in RATES[quick]]


def goal_cases() -> list[Case]:
    return [Case("GOAL fluid rate", {"kind": "goal", "field": "fluid_rate"})]


def measured(session: Session) -> list[dict[str, Any]]:
    """:func:`fluid_rate_rows` for every rate, once per run."""
    def make() -> list[dict[str, Any]]:
        q = session.quick
        scenes = session.need_scenes()
        config = scenes.load("particles")
        scene = config.passes["particles"]
        build = session.build_context("particles")
        try:
            return fluid_rate_rows(build, scene.fluid, fluid_sources(scene), RATES[q],
                                   steps=STEPS[q], warm_steps=30, dt=FRAME_DT,
                                   repeats=1 if q else 5,
                                   solids=scenes.services(config).solids,
                                   origin=scene.origin)
        finally:
            build.res.release()
    return session.cached("fluid_rate", make)


def row(session: Session, case: Case) -> Row:
    """One rate: the seen field's error, the statistics' and the ms per particle step (not
    plotted: the sweep's axes are the convergence rows' seconds and metres)."""
    s = dict(case.settings)
    got = next(r for r in measured(session) if r["rate"] == s["rate"])
    return Row(case.label, s, math.nan, math.nan,
               {"rel_rms": got["rel_rms"], "mean_rel": got["mean_rel"],
                "ke_ratio": got["ke_ratio"], "ms": got["ms_per_step"]})


def safe(rate: Row, own: Row) -> bool:
    """Whether ``rate``'s errors stay within SAFE_FACTOR x ``own``'s (rate 1's), its energy's
    too (|ratio - 1|, with SAFE_ENERGY allowed however close rate 1 came)."""
    energy = max(SAFE_FACTOR * abs(own.extra["ke_ratio"] - 1.0), SAFE_ENERGY)
    return (all(rate.extra[k] <= SAFE_FACTOR * own.extra[k] for k in ("rel_rms", "mean_rel"))
            and abs(rate.extra["ke_ratio"] - 1.0) <= energy)


def goal(session: Session, case: Case) -> Row:
    """Which rates are safe on the scene's plume; holds when rate 1 is (the measure is sane:
    the scene's own step against dt / 2)."""
    rows = sorted(rows_of_kind(session, "fluid_rate"), key=lambda r: r.settings["rate"])
    want = (f"a rate is safe where its errors (the seen field, the time-mean field, the "
            f"energy) stay within {SAFE_FACTOR:g}x the scene step's own (rate 1 against dt / "
            f"2; the energy within {SAFE_ENERGY:.0%} at least)")
    if not rows or rows[0].settings["rate"] != 1:
        return goal_row(case, f"{want}: no rate-1 row", None)
    own = rows[0]
    ok = [r.settings["rate"] for r in rows if safe(r, own)]
    parts = [f"every {r.settings['rate']}: {r.extra['rel_rms']:.1%} seen, "
             f"{r.extra['mean_rel']:.1%} mean, energy x{r.extra['ke_ratio']:.2f}, "
             f"{r.extra['ms']:.1f} ms/step" for r in rows]
    verdict = "safe: every " + ", ".join(map(str, ok))
    return goal_row(case, f"{want}. {verdict}. " + "; ".join(parts), bool(ok) and ok[0] == 1
                    and not math.isnan(own.extra["rel_rms"]))
