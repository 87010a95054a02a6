"""The convergence study of the particles sweep (``kind = convergence``): Euler, RK2 and RK4
against step size, and their fitted orders.

Particles start uniform in [-1, 1]^3 (alive, lifetimes far beyond T: nobody respawns), are
stepped through transform feedback by dt for T = 2 s (no substeps: ``max_substeps = 1``, so
the integrator alone is measured) in a vortex-only field (no drift, no fluid, no solids), and
compared with the reference: the GPU's RK4 at dt_min / 16 from the same start
(:data:`CONVERGENCE_DTS`). Two fields: ``scene`` = the ``particles`` scene's vortex, exact
(not baked; scale 0.6 m, amplitude 0.7 m/s, 2 octaves, clock speed 1), and ``turning``
(scale 1 m, amplitude 0.3 m/s, clock speed 8: eddies turning fast in place, so the error
comes from the field's change in time more than from particles crossing noise cells). The
flow noise is C2 in space (quintic fade), so the velocity (its curl) is only C1: its second
derivatives jump on every lattice plane, and a step that crosses one commits an O(h^3) error -
RK4's global order in the ``scene`` field tends to 3 (measured on the float64 twin too: 3.6,
3.5, 3.1, 3.1, 3.0 between dt = 0.2 and 0.00625 s), while in the ``turning`` field, where
particles move a tenth of a cell, it is 4. The float32 floor: the GPU's RK4 at dt_min / 8
against the reference (both far below truncation error: what is left is round-off); each
integrator's order is the least-squares slope of log(mean error) against log(dt) over its
:data:`FIT_POINTS` smallest dts whose error is at least :data:`FLOOR_MARGIN` x the floor (the
asymptotic end of the range where round-off does not dominate). ``ms_step``: one step of
:data:`TIMING_COUNT` particles with that integrator and field (median); the plotted time is
``ms_step`` x T / dt = the cost of simulating T for that pool.
"""

from __future__ import annotations

import math
import statistics
import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from noisefx.effects.particles.limits import INTEGRATORS
from noisefx.effects.particles.studies.common import (
    FRAME_DT,
    Builds,
    T,
    builds,
    field_settings,
    goal_row,
    integrate,
    pool_settings,
    position_error,
    start_state,
)
from noisefx.effects.particles.studies.standalone import Standalone
from noisefx.passes.study import Case, Row, Session

# steps over T (dt = T / n, about sqrt(2) apart): dt 0.2 .. 0.0125 s (--quick 0.2 .. 0.05)
CONVERGENCE_STEPS = {False: (10, 14, 20, 28, 40, 57, 80, 113, 160), True: (10, 14, 20, 28, 40)}
CONVERGENCE_DTS = {q: tuple(T / n for n in steps) for q, steps in CONVERGENCE_STEPS.items()}
CONVERGENCE_COUNT = {False: 4096, True: 1024}
TIMING_COUNT = {False: 200_000, True: 20_000}
TIMING_STEPS = {False: (3, 10), True: (1, 3)}   # warm-up, timed
FIT_POINTS = 3
FLOOR_MARGIN = 10.0
EXPECTED_ORDER = {"euler": 1.0, "rk2": 2.0, "rk4": 4.0}
ORDER_TOL = 0.3
FIELDS = ("scene", "turning")                   # the rows' order; the goals': turning first


def fit_order(dts: Sequence[float], errors: Sequence[float]) -> float:
    """Least-squares slope of log(error) against log(dt)."""
    return float(np.polyfit(np.log(np.asarray(dts)), np.log(np.asarray(errors)), 1)[0])


def fit_range(dts: Sequence[float], errors: Sequence[float], floor: float,
              points: int = FIT_POINTS, margin: float = FLOOR_MARGIN) -> list[int]:
    """Indices (ascending) of the ``points`` smallest dts whose error is >= margin x floor."""
    usable = [i for i, e in enumerate(errors) if e >= margin * floor and math.isfinite(e)]
    return sorted(sorted(usable, key=lambda i: dts[i])[:points])


def convergence(builds: Builds, vortex: Any, count: int, dts: Sequence[float],
                integrators: Sequence[str] = INTEGRATORS) -> dict[str, Any]:
    """The convergence study of one field (``vortex``: :func:`field_settings`): reference,
    floor, and per integrator and dt the mean/max error; the fitted orders and their dt
    ranges."""
    start = start_state(count)
    out: dict[str, Any] = {"errors": {}, "max": {}}
    sims = {i: Standalone(builds(), pool_settings(vortex, i, count), seed=5)
            for i in integrators}
    try:
        if "rk4" not in sims:
            sims["rk4"] = Standalone(builds(), pool_settings(vortex, "rk4", count), seed=5)
        dmin = min(dts)
        ref = integrate(sims["rk4"], start, dmin / 16)
        out["floor"] = float(position_error(integrate(sims["rk4"], start, dmin / 8),
                                            ref).mean())
        out["displacement"] = float(position_error(ref, start["pos_age"][:, :3]).mean())
        for i in integrators:
            errs = [position_error(integrate(sims[i], start, dt), ref) for dt in dts]
            out["errors"][i] = [float(e.mean()) for e in errs]
            out["max"][i] = [float(e.max()) for e in errs]
    finally:
        for sa in sims.values():
            sa.release()
    out["fit"], out["order"] = {}, {}
    for i in integrators:
        idx = fit_range(dts, out["errors"][i], out["floor"])
        out["fit"][i] = idx
        out["order"][i] = (fit_order([dts[k] for k in idx], [out["errors"][i][k] for k in idx])
                           if len(idx) >= 2 else math.nan)
    return out


def step_ms(builds: Builds, settings: Any, warm: int, steps: int, dt: float = FRAME_DT,
            half: float = 1.0) -> tuple[float, dict[str, float]]:
    """Median ms of one GPU step of ``settings``' pool (started uniform in [-half, half]^3),
    and the counters of the timed steps."""
    with Standalone(builds(), settings, seed=5, dt=dt) as sa:
        ctx = sa.ctx
        sa.write(start_state(settings.count, half))
        for k in range(warm):
            sa.step(dt, index=k)
        sa.counters()
        times = []
        for k in range(warm, warm + steps):
            ctx.finish()
            t0 = time.perf_counter()
            sa.step(dt, index=k)
            ctx.finish()
            times.append((time.perf_counter() - t0) * 1000.0)
        return statistics.median(times), sa.counters()


# -- the sweep's cases, rows and goal ----------------------------------------------------------

def reference_cases() -> list[Case]:
    """The reference rows, one per field."""
    return [Case(f"{field}: reference", {"kind": "convergence", "field": field})
            for field in FIELDS]


def cases(quick: bool) -> list[Case]:
    """One row per field, integrator and dt."""
    return [Case(f"{field}: {i} dt {dt:.4g}", {"kind": "convergence", "field": field,
                                               "integrator": i, "dt": dt, "substeps": 1})
            for field in FIELDS for i in INTEGRATORS for dt in CONVERGENCE_DTS[quick]]


def goal_cases() -> list[Case]:
    """The orders' goals, the turning field's first."""
    return [Case(f"GOAL orders {field}", {"kind": "goal", "field": field})
            for field in ("turning", "scene")]


def _vortex(session: Session, field: str) -> Any:
    """The study's field; ``scene``: the bundled particles scene's vortex (exact)."""
    scene = session.cached("scene vortex", lambda: session.need_scenes().load("particles")
                           .passes["particles"].vortex) if field == "scene" else None
    return field_settings(field, scene)


def study(session: Session, field: str) -> dict[str, Any]:
    """The convergence study of ``field`` and each integrator's ms per step, once per run."""
    def make() -> dict[str, Any]:
        q = session.quick
        vortex = _vortex(session, field)
        out = convergence(builds(session), vortex, CONVERGENCE_COUNT[q], CONVERGENCE_DTS[q])
        warm, steps = TIMING_STEPS[q]
        out["ms"] = {i: step_ms(builds(session), pool_settings(vortex, i, TIMING_COUNT[q]),
                                warm, steps)[0]
                     for i in INTEGRATORS}
        return out
    return session.cached(f"convergence:{field}", make)


def row(session: Session, case: Case) -> Row:
    """A reference row (no integrator) or one integrator's at one dt."""
    s = dict(case.settings)
    result = study(session, s["field"])
    dts = CONVERGENCE_DTS[session.quick]
    if "integrator" not in s:
        extra = {"steps": round(T / (min(dts) / 16)), "floor": result["floor"],
                 "goal": f"RK4 at dt {min(dts) / 16:g} s (dt_min / 16); mean "
                 f"displacement over T: {result['displacement']:.3f} m; float32 floor (RK4 at "
                 f"dt_min / 8 vs this): {result['floor']:.2e} m"}
        return Row(case.label, s, math.nan, math.nan, extra)
    i, k = s["integrator"], dts.index(s["dt"])
    steps = round(T / s["dt"])
    ms = result["ms"][i]
    err = result["errors"][i][k]
    fit = k in result["fit"][i]
    extra = {"ms_step": ms, "steps": steps, "mean_err": err, "max_err": result["max"][i][k],
             "floor": result["floor"], "fit": fit}
    if fit:
        extra["order"] = result["order"][i]
    plotted = s["field"] == "scene"
    return Row(case.label, s, ms * steps / 1000.0 if plotted else math.nan,
               err if plotted else math.nan, extra)


def goal(session: Session, case: Case) -> Row:
    """Each integrator's fitted order within :data:`ORDER_TOL` of 1, 2, 4."""
    field = case.settings["field"]
    result = study(session, field)
    dts = CONVERGENCE_DTS[session.quick]
    parts, ok = [], True
    for i in INTEGRATORS:
        order, idx = result["order"][i], result["fit"][i]
        span = (f"dt {min(dts[k] for k in idx):.3g}-{max(dts[k] for k in idx):.3g}" if idx
                else "-")
        parts.append(f"{i} {order:.2f} ({span})")
        ok &= math.isfinite(order) and abs(order - EXPECTED_ORDER[i]) <= ORDER_TOL
    want = f"orders within +-{ORDER_TOL:g} of 1, 2, 4 in the {field} field"
    return goal_row(case, f"{want}: {', '.join(parts)}; float32 floor {result['floor']:.1e} m",
                    ok, order=result["order"]["rk4"])
