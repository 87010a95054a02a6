"""The ``particles`` sweep: integrators and step sizes against position error, a stiff field,
and the grid fluid's divergence against pressure iterations.

Issue: "Reference: RK4 at dt/16 over T = 2 s from the same start, in the same field. For Euler
/ RK2 / RK4 x a sweep of dt, record ms per step and mean/max position error; fit the
convergence order (expect ~ 1, 2, 4). A stiff case (high-frequency, high-amplitude vortex
field): Euler without substeps drifts or blows up, the adaptive scheme stays bounded - both in
the table. Also fluid: divergence after projection against iteration count and ms."

Convergence (``kind = convergence``): particles start uniform in [-1, 1]^3 (alive, lifetimes
far beyond T: nobody respawns), are stepped through transform feedback by dt for T = 2 s
(no substeps: ``max_substeps = 1``, so the integrator alone is measured) in a vortex-only
field (no drift, no fluid, no solids), and compared with the reference: the GPU's RK4 at
dt_min / 16 from the same start (:data:`CONVERGENCE_DTS`). Two fields: ``scene`` = the
``particles`` scene's vortex, exact (not baked; scale 0.6 m, amplitude 0.7 m/s, 2 octaves,
clock speed 1), and
``turning`` (scale 1 m, amplitude 0.3 m/s, clock speed 8: eddies turning fast in place, so
the error comes from the field's change in time more than from particles crossing noise
cells). The flow noise is C2 in space (quintic fade), so the velocity (its curl) is only C1:
its second derivatives jump on every lattice plane, and a step that crosses one commits an
O(h^3) error - RK4's global order in the ``scene`` field tends to 3 (measured on the float64
twin too: 3.6, 3.5, 3.1, 3.1, 3.0 between dt = 0.2 and 0.00625 s), while in the ``turning``
field, where particles move a tenth of a cell, it is 4. The float32 floor: the GPU's RK4 at
dt_min / 8 against the reference (both far below truncation error: what is left is round-off);
each integrator's order is the least-squares slope of log(mean error) against log(dt) over
its :data:`FIT_POINTS` smallest dts whose error is at least :data:`FLOOR_MARGIN` x the floor
(the asymptotic end of the range where round-off does not dominate). ``ms_step``: one step of
:data:`TIMING_COUNT` particles with that integrator and field (median); the plotted time is
``ms_step`` x T / dt = the cost of simulating T for that pool.

Stiff (``kind = stiff``): a vortex of scale 0.2 m and amplitude 2 m/s (finest octave's
wavelength lambda = 0.1 m; 0.67 lambda per frame at 2 m/s), frame dt = 1/30 s, each integrator
without substeps and adaptive (CFL substeps, cfl 0.5, max_substeps 8). Over T = 2 s these
trajectories are chaotic (two float32 references at dt/16 and dt/32 part by 0.5 lambda), so
the position error at T says nothing about the integrator; what each scheme does wrong shows
as (1) the error of one frame step against RK4 at dt/16 (mean, max, in lambda) and (2) the
divergence the scheme adds to a divergence-free flow: particles start uniform in [-1.5, 1.5]^3
and after T the index of dispersion (variance / mean) of their counts in lambda/2 cells of
[-0.5, 0.5]^3 - 1 for any volume-preserving map (Poisson stays Poisson), > 1 when the scheme
clusters particles. Bounded: one-frame error <= :data:`BOUNDED_ERROR` lambda, index <=
:data:`BOUNDED_INDEX`, no NaN respawns.

Fluid (``kind = fluid``): :func:`noisefx.effects.particles.fluid.divergence_rows` (the fluid
engineer's measurement) on the scene's grid: a plume run 30 steps, then from that state one
step with each solver and iteration count; max/mean |div u| after it and the step's ms.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import statistics
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from noisefx.effects.particles.bench import Standalone
from noisefx.effects.particles.fluid import divergence_rows
from noisefx.effects.particles.fluid_settings import FluidSettings
from noisefx.effects.particles.limits import INTEGRATORS, STATE_DTYPE
from noisefx.effects.particles.settings import Emitter, ParticlesSettings
from noisefx.effects.particles.vortex import VortexSettings, finest_frequency
from noisefx.passes.api import BuildContext
from noisefx.passes.study import Case, Row, Session, Sweep

Builds = Callable[[], BuildContext]     # a fresh standalone build context per call

T = 2.0                                      # seconds of every convergence run
LIFE = 100.0                                 # lifetimes (s): nobody respawns within T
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
FRAME_DT = 1.0 / 30.0
STIFF_COUNT = {False: 200_000, True: 30_000}
STIFF_T = {False: 2.0, True: 0.5}
STIFF_SUBSTEPS, STIFF_CFL = 8, 0.5
BOUNDED_ERROR, BOUNDED_INDEX = 0.1, 1.2
FLUID_COUNTS = {False: (0, 5, 10, 20, 40, 80), True: (0, 5, 20)}
COLUMNS = ("ms_step", "steps", "mean_err", "max_err", "floor", "fit", "order",
           "err1_mean_lambda", "err1_max_lambda", "dispersion", "nan_respawns",
           "substeps_mean", "substeps_max", "bounded", "max_div", "mean_div", "ms",
           "goal", "met")


def field_settings(name: str, scene_vortex: Any = None) -> Any:
    """The vortex of each study: ``scene`` (``scene_vortex``: the bundled particles scene's,
    exact: not baked), ``turning``, ``stiff``."""
    if name == "scene":
        return dataclasses.replace(scene_vortex, grid=(0, 0, 0))
    return {"turning": VortexSettings(scale=1.0, amplitude=0.3, octaves=2, speed=8.0),
            "stiff": VortexSettings(scale=0.2, amplitude=2.0, octaves=2, speed=1.0)}[name]


def pool_settings(vortex: Any, integrator: str, count: int, max_substeps: int = 1,
                  cfl: float = 0.5) -> Any:
    """A vortex-only pool: one point emitter (never used: lifetimes are LIFE), no drift, no
    fluid, no solids, dt clamped only beyond 10 s."""
    return ParticlesSettings(count=count, emitters=(Emitter(rate=count / LIFE),),
                             integrator=integrator, max_substeps=max_substeps, cfl=cfl,
                             max_dt=10.0, drift=(0.0, 0.0, 0.0),
                             fluid=FluidSettings(enabled=False), vortex=vortex)


def start_state(count: int, half: float = 1.0, seed: int = 3) -> np.ndarray:
    """``count`` particles uniform in [-half, half]^3, alive (age 1 s), lifetime LIFE."""
    rng = np.random.default_rng(seed)
    state = np.zeros(count, dtype=STATE_DTYPE)
    state["pos_age"][:, :3] = rng.uniform(-half, half, (count, 3))
    state["pos_age"][:, 3] = 1.0
    state["vel_life"][:, 3] = LIFE
    return state


def integrate(sa: Standalone, start: np.ndarray, dt: float, duration: float = T) -> np.ndarray:
    """The GPU positions (float64 (N, 3)) after ``duration`` / dt steps from ``start``, the
    clock from t = 0."""
    sa.write(start)
    for k in range(round(duration / dt)):
        sa.step(dt, index=k)
    return sa.state()["pos_age"][:, :3].astype(np.float64)


def position_error(x: np.ndarray, ref: np.ndarray) -> np.ndarray:
    return np.linalg.norm(x - ref, axis=1)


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


# -- the stiff case -----------------------------------------------------------------------------

def dispersion_index(x: np.ndarray, cell: float, half: float = 0.5) -> float:
    """Variance / mean of the particle counts in cubes of ``cell`` over [-half, half]^3."""
    m = round(2 * half / cell)
    inside = np.all(np.abs(x) < half, axis=1)
    idx = np.clip(np.floor((x[inside] + half) / cell).astype(np.int64), 0, m - 1)
    counts = np.bincount((idx[:, 0] * m + idx[:, 1]) * m + idx[:, 2], minlength=m ** 3)
    return float(counts.var() / counts.mean())


def stiff(builds: Builds, integrator: str, adaptive: bool, count: int, duration: float,
          ref: np.ndarray | None = None) -> dict[str, Any]:
    """One scheme in the stiff field: one-frame error (vs ``ref``, default RK4 at dt/16:
    :func:`stiff_reference`), dispersion after ``duration``, counters, ms per step."""
    vortex = field_settings("stiff")
    lam = 1.0 / finest_frequency(vortex)
    substeps = STIFF_SUBSTEPS if adaptive else 1
    start = stiff_start(count)
    ref = stiff_reference(builds, start) if ref is None else ref
    s = pool_settings(vortex, integrator, count, substeps, STIFF_CFL)
    with Standalone(builds(), s, seed=5, dt=FRAME_DT) as sa:
        ctx = sa.ctx
        sa.write(start)
        sa.counters()
        ms = []
        steps = round(duration / FRAME_DT)
        for k in range(steps):
            ctx.finish()
            t0 = time.perf_counter()
            sa.step(FRAME_DT, index=k)
            ctx.finish()
            ms.append((time.perf_counter() - t0) * 1000.0)
            if k == 0:
                err1 = position_error(sa.state()["pos_age"][:, :3].astype(np.float64), ref)
        counters = sa.counters()
        x = sa.state()["pos_age"][:, :3].astype(np.float64)
    moving = count * steps
    out = {"ms_step": statistics.median(ms[1:] if len(ms) > 1 else ms), "steps": steps,
           "err1_mean_lambda": float(err1.mean() / lam), "err1_max_lambda": float(err1.max() / lam),
           "dispersion": dispersion_index(x, lam / 2), "start_dispersion":
           dispersion_index(start["pos_age"][:, :3].astype(np.float64), lam / 2),
           "nan_respawns": int(counters["nan_respawns"]), "finite": bool(np.isfinite(x).all()),
           "substeps_mean": 1.0 + counters["extra_substeps"] / moving,
           "substeps_max": int(counters["max_substeps"])}
    out["bounded"] = bool(out["err1_mean_lambda"] <= BOUNDED_ERROR
                          and out["dispersion"] <= BOUNDED_INDEX
                          and out["nan_respawns"] == 0 and out["finite"])
    return out


def stiff_start(count: int) -> np.ndarray:
    return start_state(count, half=1.5, seed=11)


def stiff_reference(builds: Builds, start: np.ndarray) -> np.ndarray:
    """One frame of RK4 at dt/16 (no substeps) from ``start`` in the stiff field."""
    s = pool_settings(field_settings("stiff"), "rk4", len(start))
    with Standalone(builds(), s, seed=5) as sa:
        return integrate(sa, start, FRAME_DT / 16, FRAME_DT)


# -- the sweep -----------------------------------------------------------------------------------

def _cases(quick: bool) -> list[Case]:
    cases: list[Case] = []
    for field in ("scene", "turning"):
        cases.append(Case(f"{field}: reference", {"kind": "convergence", "field": field}))
    for field in ("scene", "turning"):
        for i in INTEGRATORS:
            for dt in CONVERGENCE_DTS[quick]:
                cases.append(Case(f"{field}: {i} dt {dt:.4g}",
                                  {"kind": "convergence", "field": field, "integrator": i,
                                   "dt": dt, "substeps": 1}))
    for i in INTEGRATORS:
        for adaptive in (False, True):
            cases.append(Case(f"stiff: {i} {'adaptive' if adaptive else 'no substeps'}",
                              {"kind": "stiff", "field": "stiff", "integrator": i,
                               "dt": FRAME_DT,
                               "substeps": STIFF_SUBSTEPS if adaptive else 1}))
    for solver in ("jacobi", "rbgs"):
        for n in FLUID_COUNTS[quick]:
            cases.append(Case(f"fluid: {solver} {n} iterations",
                              {"kind": "fluid", "solver": solver, "iterations": n}))
    cases += [Case(f"GOAL orders {field}", {"kind": "goal", "field": field})
              for field in ("turning", "scene")]
    cases += [Case("GOAL stiff", {"kind": "goal", "field": "stiff"}),
              Case("GOAL fluid", {"kind": "goal", "field": "fluid"})]
    return cases


def _builds(session: Session) -> Builds:
    return lambda: session.build_context("particles")


def _vortex(session: Session, field: str) -> Any:
    """The study's field; ``scene``: the bundled particles scene's vortex (exact)."""
    scene = session.cached("scene vortex", lambda: session.need_scenes().load("particles")
                           .passes["particles"].vortex) if field == "scene" else None
    return field_settings(field, scene)


def _study(session: Session, field: str) -> dict[str, Any]:
    def make() -> dict[str, Any]:
        q = session.quick
        vortex = _vortex(session, field)
        out = convergence(_builds(session), vortex, CONVERGENCE_COUNT[q], CONVERGENCE_DTS[q])
        warm, steps = TIMING_STEPS[q]
        out["ms"] = {i: step_ms(_builds(session), pool_settings(vortex, i, TIMING_COUNT[q]),
                                warm, steps)[0]
                     for i in INTEGRATORS}
        return out
    return session.cached(f"convergence:{field}", make)


def _run(session: Session, case: Case) -> Row:
    s = dict(case.settings)
    kind = s["kind"]
    if kind == "convergence":
        row = _convergence_row(session, case)
    elif kind == "stiff":
        count = STIFF_COUNT[session.quick]
        ref = session.cached("stiff reference",
                             lambda: stiff_reference(_builds(session), stiff_start(count)))
        got = stiff(_builds(session), s["integrator"], s["substeps"] > 1, count,
                    STIFF_T[session.quick], ref)
        extra = {k: got[k] for k in COLUMNS if k in got}
        row = Row(case.label, s, math.nan, math.nan, extra)
    elif kind == "fluid":
        row = _fluid_row(session, case)
    else:
        row = GOALS[s["field"]](session, case)
    session.state.setdefault("rows", []).append(row)
    return row


def _convergence_row(session: Session, case: Case) -> Row:
    s = dict(case.settings)
    study = _study(session, s["field"])
    dts = CONVERGENCE_DTS[session.quick]
    if "integrator" not in s:
        extra = {"steps": round(T / (min(dts) / 16)), "floor": study["floor"],
                 "goal": f"RK4 at dt {min(dts) / 16:g} s (dt_min / 16); mean "
                 f"displacement over T: {study['displacement']:.3f} m; float32 floor (RK4 at "
                 f"dt_min / 8 vs this): {study['floor']:.2e} m"}
        return Row(case.label, s, math.nan, math.nan, extra)
    i, k = s["integrator"], dts.index(s["dt"])
    steps = round(T / s["dt"])
    ms = study["ms"][i]
    err = study["errors"][i][k]
    fit = k in study["fit"][i]
    extra = {"ms_step": ms, "steps": steps, "mean_err": err, "max_err": study["max"][i][k],
             "floor": study["floor"], "fit": fit}
    if fit:
        extra["order"] = study["order"][i]
    plotted = s["field"] == "scene"
    return Row(case.label, s, ms * steps / 1000.0 if plotted else math.nan,
               err if plotted else math.nan, extra)


def _fluid_rows(session: Session) -> list[dict[str, Any]]:
    def make() -> list[dict[str, Any]]:
        q = session.quick
        settings = FluidSettings(cells=(32, 48, 32), lo=(-1.6, 0.0, -1.6), hi=(1.6, 4.8, 1.6))
        build = session.build_context("particles")
        try:
            return divergence_rows(build, settings, FLUID_COUNTS[q],
                                   warm_steps=10 if q else 30, repeats=1 if q else 5)
        finally:
            build.res.release()
    return session.cached("fluid", make)


def _fluid_row(session: Session, case: Case) -> Row:
    s = dict(case.settings)
    got = next(r for r in _fluid_rows(session)
               if r["solver"] == s["solver"] and r["iterations"] == s["iterations"])
    return Row(case.label, s, math.nan, math.nan,
               {"max_div": got["max_div"], "mean_div": got["mean_div"], "ms": got["ms"]})


# -- goals -------------------------------------------------------------------------------------

def _goal(case: Case, goal: str, met: bool | None, **extra: Any) -> Row:
    return Row(case.label, dict(case.settings), math.nan, math.nan,
               {**extra, "goal": goal, "met": met})


def _goal_orders(session: Session, case: Case) -> Row:
    field = case.settings["field"]
    study = _study(session, field)
    dts = CONVERGENCE_DTS[session.quick]
    parts, ok = [], True
    for i in INTEGRATORS:
        order, idx = study["order"][i], study["fit"][i]
        span = (f"dt {min(dts[k] for k in idx):.3g}-{max(dts[k] for k in idx):.3g}" if idx
                else "-")
        parts.append(f"{i} {order:.2f} ({span})")
        ok &= math.isfinite(order) and abs(order - EXPECTED_ORDER[i]) <= ORDER_TOL
    want = f"orders within +-{ORDER_TOL:g} of 1, 2, 4 in the {field} field"
    return _goal(case, f"{want}: {', '.join(parts)}; float32 floor {study['floor']:.1e} m",
                 ok, order=study["order"]["rk4"])


def _stiff_rows(session: Session) -> dict[tuple[str, int], Row]:
    return {(r.settings["integrator"], r.settings["substeps"]): r
            for r in session.state.get("rows", []) if r.settings.get("kind") == "stiff"}


def _goal_stiff(session: Session, case: Case) -> Row:
    rows = _stiff_rows(session)
    want = ("stiff field: Euler without substeps drifts (not bounded) and the adaptive "
            "scheme (CFL substeps) stays bounded")
    if not rows:
        return _goal(case, f"{want}: no rows", None)

    def text(r: Row) -> str:
        e = r.extra
        return (f"{r.settings['integrator']} x{r.settings['substeps']}: one-frame "
                f"{e['err1_mean_lambda']:.3f} lambda, dispersion {e['dispersion']:.2f}, "
                f"{'bounded' if e['bounded'] else 'not bounded'}")
    euler = rows.get(("euler", 1))
    adaptive = [r for (i, n), r in rows.items() if n > 1]
    default = rows.get(("rk2", STIFF_SUBSTEPS))
    met = (euler is not None and not euler.extra["bounded"] and default is not None
           and default.extra["bounded"])
    return _goal(case, f"{want}: " + "; ".join(text(r) for r in rows.values())
                 + f" (default rk2 adaptive {'bounded' if met else 'see rows'}; adaptive "
                 f"bounded: {sum(r.extra['bounded'] for r in adaptive)}/{len(adaptive)})",
                 met)


def _goal_fluid(session: Session, case: Case) -> Row:
    rows = [r for r in session.state.get("rows", []) if r.settings.get("kind") == "fluid"]
    want = "divergence after projection falls with the iteration count"
    if not rows:
        return _goal(case, f"{want}: no rows", None)
    parts, ok = [], True
    for solver in ("jacobi", "rbgs"):
        mine = sorted((r for r in rows if r.settings["solver"] == solver),
                      key=lambda r: r.settings["iterations"])
        values = [r.extra["max_div"] for r in mine]
        ok &= all(b < a for a, b in itertools.pairwise(values))
        parts.append(f"{solver}: " + ", ".join(f"{r.settings['iterations']} it "
                                              f"{r.extra['max_div']:.3g}/s ({r.extra['ms']:.1f} "
                                              "ms)" for r in mine))
    return _goal(case, f"{want} (max |div u|): " + "; ".join(parts), ok)


GOALS = {"turning": _goal_orders, "scene": _goal_orders, "stiff": _goal_stiff,
         "fluid": _goal_fluid}


SWEEP = Sweep(
    name="particles",
    doc="particles: Euler/RK2/RK4 x dt against RK4 at dt/16 (convergence orders), a stiff "
        "vortex (no substeps vs adaptive), the fluid's divergence against pressure iterations",
    cases=_cases,
    run=_run,
    time_label=f"seconds to simulate T = {T:g} s of the pool (ms per step x T / dt; "
               "200,000 particles, --quick 20,000)",
    error_label="mean position error after T against RK4 at dt_min / 16, metres "
                "(scene vortex field)",
    columns=COLUMNS,
    group_by="integrator",
    needs_gl=True,
    notes=(
        "Every run steps a ParticleSimulation by transform feedback outside a scene "
        "(noisefx.effects.particles.bench.Standalone; renderer in the header). Convergence rows "
        f"(`kind = convergence`): {CONVERGENCE_COUNT[False]} particles (--quick "
        f"{CONVERGENCE_COUNT[True]}) uniform in [-1, 1]^3, T = {T:g} s, no substeps, "
        "vortex only; `field` `scene` = the particles scene's vortex, exact (scale 0.6 m, "
        "amplitude 0.7 m/s, 2 octaves; its `grid` bake is left out), `turning` = scale 1 m, "
        "amplitude 0.3 m/s, clock speed 8. "
        "`mean_err` / `max_err`: |x - x_ref| over the particles, metres, against RK4 at "
        "dt_min / 16 (the `reference` row); `floor`: RK4 at dt_min / 8 against it (float32 "
        f"round-off); `fit`: the row is one of the {FIT_POINTS} smallest dts with error >= "
        f"{FLOOR_MARGIN:g} x floor, over which `order` (the least-squares slope of log error "
        "against log dt) was fitted. `ms_step`: median ms of one step of "
        f"{TIMING_COUNT[False]} particles (--quick {TIMING_COUNT[True]}) with that "
        "integrator and field; `seconds` (plotted, scene field only) = ms_step x steps. The "
        "flow noise is C2, its curl C1: RK4's order in the scene field, where particles cross "
        "many noise cells, tends to 3 (see the sweep module); in the turning field it is 4. "
        "Stiff rows: scale 0.2 m, amplitude 2 m/s (finest wavelength lambda 0.1 m), frame dt "
        f"1/30 s, {STIFF_COUNT[False]} particles (--quick {STIFF_COUNT[True]}) uniform in "
        f"[-1.5, 1.5]^3 for {STIFF_T[False]:g} s (--quick {STIFF_T[True]:g}); `substeps` 1 = "
        f"none, {STIFF_SUBSTEPS} = adaptive (cfl {STIFF_CFL:g}); `err1_*_lambda`: the first "
        "frame's position error against RK4 at dt/16, in lambda; `dispersion`: variance / "
        "mean of the counts in lambda/2 cubes over [-0.5, 0.5]^3 at the end (1 for a "
        "divergence-free flow; the start's is ~1); `substeps_mean` per particle and step; "
        f"`bounded`: one-frame error <= {BOUNDED_ERROR:g} lambda, dispersion <= "
        f"{BOUNDED_INDEX:g}, no NaN respawns. Fluid rows: noisefx.effects.particles.fluid."
        "divergence_rows on the scene's grid (32 x 48 x 32 cells over 3.2 x 4.8 x 3.2 m, "
        "plume source, 30 warm steps, --quick 10): max / mean |div u| (1/s) over the fluid "
        "cells after one step with that solver and iteration count from the same state, and "
        "that step's ms (median of 5, --quick 1). Stiff, fluid and goal rows are not plotted."),
)
SWEEPS = (SWEEP,)
