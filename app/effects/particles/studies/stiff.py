"""The stiff study of the particles sweep (``kind = stiff``): each integrator without
substeps and adaptive in a high-frequency, high-amplitude vortex.

A vortex of scale 0.2 m and amplitude 2 m/s (finest octave's wavelength lambda = 0.1 m; 0.67
lambda per frame at 2 m/s), frame dt = 1/30 s, each integrator without substeps and adaptive
(CFL substeps, cfl 0.5, max_substeps 8). Over T = 2 s these trajectories are chaotic (two
float32 references at dt/16 and dt/32 part by 0.5 lambda), so the position error at T says
nothing about the integrator; what each scheme does wrong shows as (1) the error of one frame
step against RK4 at dt/16 (mean, max, in lambda) and (2) the divergence the scheme adds to a
divergence-free flow: particles start uniform in [-1.5, 1.5]^3 and after T the index of
dispersion (variance / mean) of their counts in lambda/2 cells of [-0.5, 0.5]^3 - 1 for any
volume-preserving map (Poisson stays Poisson), > 1 when the scheme clusters particles.
Bounded: one-frame error <= :data:`BOUNDED_ERROR` lambda, index <= :data:`BOUNDED_INDEX`, no
NaN respawns.
"""

from __future__ import annotations

import math
import statistics
import time
from typing import Any

import numpy as np

from noisefx.effects.particles.limits import INTEGRATORS
from noisefx.effects.particles.studies.common import (
    FRAME_DT,
    Builds,
    builds,
    field_settings,
    goal_row,
    integrate,
    pool_settings,
    position_error,
    rows_of_kind,
    start_state,
)
from noisefx.effects.particles.studies.standalone import Standalone
from noisefx.effects.particles.vortex import finest_frequency
from noisefx.passes.study import Case, Row, Session

STIFF_COUNT = {False: 200_000, True: 30_000}
STIFF_T = {False: 2.0, True: 0.5}
STIFF_SUBSTEPS, STIFF_CFL = 8, 0.5
BOUNDED_ERROR, BOUNDED_INDEX = 0.1, 1.2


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
    """The stiff study's start: ``count`` particles uniform in [-1.5, 1.5]^3."""
    return start_state(count, half=1.5, seed=11)


def stiff_reference(builds: Builds, start: np.ndarray) -> np.ndarray:
    """One frame of RK4 at dt/16 (no substeps) from ``start`` in the stiff field."""
    s = pool_settings(field_settings("stiff"), "rk4", len(start))
    with Standalone(builds(), s, seed=5) as sa:
        return integrate(sa, start, FRAME_DT / 16, FRAME_DT)


# -- the sweep's cases, rows and goal ----------------------------------------------------------

def cases(quick: bool) -> list[Case]:
    """Each integrator without substeps and adaptive."""
    return [Case(f"stiff: {i} {'adaptive' if adaptive else 'no substeps'}",
                 {"kind": "stiff", "field": "stiff", "integrator": i, "dt": FRAME_DT,
                  "substeps": STIFF_SUBSTEPS if adaptive else 1})
            for i in INTEGRATORS for adaptive in (False, True)]


def goal_cases() -> list[Case]:
    return [Case("GOAL stiff", {"kind": "goal", "field": "stiff"})]


def row(session: Session, case: Case, columns: tuple[str, ...]) -> Row:
    """One scheme's row (its ``columns`` of :func:`stiff`'s results); the reference is made
    once per run."""
    s = dict(case.settings)
    count = STIFF_COUNT[session.quick]
    ref = session.cached("stiff reference",
                         lambda: stiff_reference(builds(session), stiff_start(count)))
    got = stiff(builds(session), s["integrator"], s["substeps"] > 1, count,
                STIFF_T[session.quick], ref)
    extra = {k: got[k] for k in columns if k in got}
    return Row(case.label, s, math.nan, math.nan, extra)


def goal(session: Session, case: Case) -> Row:
    """Euler without substeps not bounded, the default RK2 with substeps bounded."""
    rows = {(r.settings["integrator"], r.settings["substeps"]): r
            for r in rows_of_kind(session, "stiff")}
    want = ("stiff field: Euler without substeps drifts (not bounded) and the adaptive "
            "scheme (CFL substeps) stays bounded")
    if not rows:
        return goal_row(case, f"{want}: no rows", None)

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
    return goal_row(case, f"{want}: " + "; ".join(text(r) for r in rows.values())
                    + f" (default rk2 adaptive {'bounded' if met else 'see rows'}; adaptive "
                    f"bounded: {sum(r.extra['bounded'] for r in adaptive)}/{len(adaptive)})",
                    met)
