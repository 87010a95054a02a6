"""The fluid study of the particles sweep (``kind = fluid``): the grid fluid's divergence after
projection against the pressure solver and its iteration count, and the step's ms.

:func:`divergence_rows` (the fluid's own measurement) on the scene's grid
(:data:`GRID`): a plume run 30 steps (--quick 10), then from that state one step with each
solver and iteration count (:data:`FLUID_COUNTS`); max/mean |div u| after it and the step's
ms (median of 5, --quick 1). :func:`plume_source` is its emitter and the tests',
:func:`fluid_step_ms` the median ms of one step.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import statistics
import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from noisefx.effects.particles.fluid import FluidGrid, FluidSource
from noisefx.effects.particles.fluid_settings import FluidSettings
from noisefx.effects.particles.studies.common import goal_row, rows_of_kind
from noisefx.passes.api import BuildContext
from noisefx.passes.solids import Solid
from noisefx.study.harness import Case, Row, Session

# -- the measurement ---------------------------------------------------------------------------

def plume_source(settings: FluidSettings, temperature: float = 1.0) -> FluidSource:
    """A hot ball on the box's floor, centred, an eighth of the box's width across: the
    benchmark's and the tests' emitter."""
    lo, hi = np.asarray(settings.lo), np.asarray(settings.hi)
    centre = ((lo[0] + hi[0]) / 2, lo[1] + 0.1 * (hi[1] - lo[1]), (lo[2] + hi[2]) / 2)
    return FluidSource(tuple(map(float, centre)), float(0.125 * (hi[0] - lo[0])), temperature)


def fluid_step_ms(build: BuildContext, settings: FluidSettings | None = None,
                  steps: int = 20, warmup: int = 5, solids: Sequence[Solid] = (),
                  dt: float = 1.0 / 30.0) -> float:
    """Median wall-clock ms of one :meth:`FluidGrid.step` (around ``ctx.finish()``) with the
    plume source, after ``warmup`` steps (the default settings unless given); the grid is
    made in ``build`` (a standalone build context; released with it by the caller)."""
    settings = settings or FluidSettings()
    ctx = build.ctx
    grid = FluidGrid(build, settings, solids)
    sources = [plume_source(settings)]
    for _ in range(warmup):
        grid.step(dt, sources)
    times = []
    for _ in range(steps):
        ctx.finish()
        start = time.perf_counter()
        grid.step(dt, sources)
        ctx.finish()
        times.append((time.perf_counter() - start) * 1000.0)
    return statistics.median(times)


def divergence_rows(build: BuildContext, settings: FluidSettings | None = None,
                    counts: Sequence[int] = (0, 5, 10, 20, 40, 80),
                    solvers: Sequence[str] = ("jacobi", "rbgs"), warm_steps: int = 30,
                    repeats: int = 5, dt: float = 1.0 / 30.0) -> list[dict[str, Any]]:
    """The sweep "divergence after projection against iteration count and ms": a plume is
    run ``warm_steps`` steps (the settings' own solver and iterations), then from that same
    state one step with each solver and count; per row the max and mean |div u| (1/s) after
    it and the step's median ms over ``repeats`` runs from the same state. The grids are
    made in ``build`` (a standalone build context; released with it by the caller)."""
    settings = settings or FluidSettings()
    ctx = build.ctx
    rows = []
    warm = FluidGrid(build, settings)
    sources = [plume_source(settings)]
    for _ in range(warm_steps):
        warm.step(dt, sources)
    start_state = warm.snapshot()
    for solver in solvers:
        grid = FluidGrid(build, dataclasses.replace(settings, solver=solver))
        for count in counts:
            times = []
            for _ in range(repeats):
                grid.restore(start_state)
                ctx.finish()
                t0 = time.perf_counter()
                grid.step(dt, sources, iterations=count)
                ctx.finish()
                times.append((time.perf_counter() - t0) * 1000.0)
            top, mean = grid.divergence()
            rows.append({"solver": solver, "iterations": int(count), "max_div": top,
                         "mean_div": mean, "ms": statistics.median(times)})
    return rows


# -- the study ---------------------------------------------------------------------------------

FLUID_COUNTS = {False: (0, 5, 10, 20, 40, 80), True: (0, 5, 20)}
SOLVERS = ("jacobi", "rbgs")
GRID = FluidSettings(cells=(32, 48, 32), lo=(-1.6, 0.0, -1.6), hi=(1.6, 4.8, 1.6))


def cases(quick: bool) -> list[Case]:
    """One row per solver and iteration count."""
    return [Case(f"fluid: {solver} {n} iterations",
                 {"kind": "fluid", "solver": solver, "iterations": n})
            for solver in SOLVERS for n in FLUID_COUNTS[quick]]


def goal_cases() -> list[Case]:
    return [Case("GOAL fluid", {"kind": "goal", "field": "fluid"})]


def measured(session: Session) -> list[dict[str, Any]]:
    """:func:`divergence_rows` for every solver and count, once per run."""
    def make() -> list[dict[str, Any]]:
        q = session.quick
        build = session.build_context("particles")
        try:
            return divergence_rows(build, GRID, FLUID_COUNTS[q],
                                   warm_steps=10 if q else 30, repeats=1 if q else 5)
        finally:
            build.res.release()
    return session.cached("fluid", make)


def row(session: Session, case: Case) -> Row:
    """One solver and iteration count: max / mean |div u| and the step's ms."""
    s = dict(case.settings)
    got = next(r for r in measured(session)
               if r["solver"] == s["solver"] and r["iterations"] == s["iterations"])
    return Row(case.label, s, math.nan, math.nan,
               {"max_div": got["max_div"], "mean_div": got["mean_div"], "ms": got["ms"]})


def goal(session: Session, case: Case) -> Row:
    """The divergence falls with every step up in the iteration count, for both solvers."""
    rows = rows_of_kind(session, "fluid")
    want = "divergence after projection falls with the iteration count"
    if not rows:
        return goal_row(case, f"{want}: no rows", None)
    parts, ok = [], True
    for solver in SOLVERS:
        mine = sorted((r for r in rows if r.settings["solver"] == solver),
                      key=lambda r: r.settings["iterations"])
        values = [r.extra["max_div"] for r in mine]
        ok &= all(b < a for a, b in itertools.pairwise(values))
        parts.append(f"{solver}: " + ", ".join(f"{r.settings['iterations']} it "
                                              f"{r.extra['max_div']:.3g}/s ({r.extra['ms']:.1f} "
                                              "ms)" for r in mine))
    return goal_row(case, f"{want} (max |div u|): " + "; ".join(parts), ok)
