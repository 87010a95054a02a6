"""The fluid study of the particles sweep (``kind = fluid``): the grid fluid's divergence after
projection against the pressure solver and its iteration count, and the step's ms.

:func:`noisefx.effects.particles.fluid.divergence_rows` (the fluid engineer's measurement) on
the scene's grid (:data:`GRID`): a plume run 30 steps (--quick 10), then from that state one
step with each solver and iteration count (:data:`FLUID_COUNTS`); max/mean |div u| after it
and the step's ms (median of 5, --quick 1).
"""

from __future__ import annotations

import itertools
import math
from typing import Any

from noisefx.effects.particles.fluid import divergence_rows
from noisefx.effects.particles.fluid_settings import FluidSettings
from noisefx.effects.particles.sweeps.common import goal_row, rows_of_kind
from noisefx.passes.study import Case, Row, Session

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
