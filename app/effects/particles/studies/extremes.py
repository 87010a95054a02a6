"""The particles' stiff and extreme cases: dt 0 and 1 s, a drift of 1e4 m/s, NaN injected into
the state buffer, 1 and 2,000,000 particles, a week-long run and a pool 9.9e6 m out.

Most step the mixed pool of :mod:`noisefx.effects.particles.studies.twin_check` (4096 particles in
every state the step tells apart, three solids, a fast vortex) once on the GPU and once in the
float64 twin and compare them figure by figure (:data:`~.twin_check.TWIN_CHECKS`: generations
bit for bit, ages within 2 ulp, positions and velocities within their tolerances); the dt and
NaN cases run the bundled particles scene with a smaller pool through a scene host. Run by
``tests/test_extremes.py`` and ``noisefx report extremes``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

import numpy as np

from noisefx.effects.particles.params import StepParams
from noisefx.effects.particles.settings import Emitter
from noisefx.effects.particles.studies.standalone import Standalone
from noisefx.effects.particles.studies.twin_check import (
    DT,
    ORIGIN,
    SOLIDS,
    TWIN_CHECKS,
    mixed_state,
    settings,
    twin_match,
)
from noisefx.effects.particles.twin import field as twin_field
from noisefx.effects.particles.twin import step as twin_step
from noisefx.effects.particles.vortex import VortexSettings
from noisefx.noise.ref_flow import wrap_time
from noisefx.passes.extreme import ExtremeCase, Measured
from noisefx.passes.study import Session
from noisefx.schema.fields import plain_document

WEEK_S = 604_800.0
FAR = np.array([9.9e6, 0.0, -9.9e6])       # within the world range, +-1e7 m
NAN_KIND = 5                               # twin_check.KINDS: "nan/inf"


def _mixed(session: Session, solids: tuple[Any, ...] = SOLIDS, **kw: Any) -> Standalone:
    """The mixed pool's standalone simulation (seed 987, dt = DT), ``kw`` replacing settings."""
    return Standalone(session.build_context("particles"), settings(**kw), solids, seed=987,
                      dt=DT)


def _twin_text(m: Mapping[str, Any]) -> str:
    return f"against the twin: positions err/tol {m['pos']:.3g}, velocities {m['vel']:.3g}"



def _scene(session: Session, count: int, rate: float, fps: float | None = None) -> Any:
    """The bundled particles scene at 96x54 with a pool of ``count`` born at ``rate`` per
    second (the same 4 s lifetimes), at ``fps`` if given."""
    base = session.scene("particles")
    raw = plain_document(base.raw)
    raw["render"]["size"] = [96, 54]
    if fps is not None:
        raw["render"]["fps"] = fps
    raw["particles"]["count"] = count
    raw["particles"]["emitters"][0]["rate"] = rate
    return session.document(raw, str(base.source))


def _particles(host: Any) -> Any:
    return next(p for spec, p, _ in host.passes if spec.name == "particles")


def _run_dt_zero(session: Session) -> Measured:
    """A step of dt = 0 on the mixed pool (its NaN/Inf particles made finite first)."""
    with _mixed(session) as sa:
        pool, kind = mixed_state(sa)
        bad = kind == NAN_KIND
        pool["pos_age"][bad] = (0.1, 0.5, -0.2, 0.3)
        pool["vel_life"][bad, :3] = 0.0
        sa.write(pool)
        sa.counters()
        sa.step(0.0, index=3)
        same = sa.state().tobytes() == pool.tobytes()
        counters = sa.counters()
    v = {"unchanged": same, "counters": counters}
    return Measured(v, f"pool {'bit for bit unchanged' if same else 'CHANGED'}; counters "
                       f"{counters}")


def _run_dt_one(session: Session) -> Measured:
    """fps = 1: the host steps 1 s, the particles 0.1 s (max_dt)."""
    cfg = _scene(session, 2000, 500.0, fps=1.0)
    with session.host(cfg) as host:
        host.frame(3)
        sim = _particles(host).simulation
        start = sim.state()
        host.frame(4)
        got = sim.state()
        field = twin_field.simulation_field(sim, 0.3)      # the clock: 3 steps of max_dt
        params = StepParams.of_simulation(sim, 1.0)
        res = twin_step.step(start, params, field)
    alive = start["pos_age"][:, 3] >= 0
    grown = float(np.max(got["pos_age"][alive, 3] - start["pos_age"][alive, 3]))
    m = twin_match(got, res, start, 0.1)
    v = {"dt": float(params.dt), "aged": grown, "finite": bool(np.isfinite(got["pos_age"]).all()),
         "twin": m}
    return Measured(v, f"the step's dt {params.dt:.6g} s, largest age step {grown:.6g} s; "
                       f"{_twin_text(m)}")


def _run_speed(session: Session) -> Measured:
    """drift [1e4, 0, 0] m/s through one step of the mixed pool."""
    with _mixed(session, drift=(1e4, 0.0, 0.0)) as sa:
        start, _ = mixed_state(sa)
        sa.write(start)
        sa.counters()
        sa.step(DT, index=2)
        got, counters = sa.state(), sa.counters()
        res = sa.twin_step(start, 2, DT)
    moved = res.substep_counts > 0
    vx = got["vel_life"][moved, 0]
    m = twin_match(got, res, start)
    v = {"finite": bool(np.isfinite(got["pos_age"][:, :3]).all()
                        and np.isfinite(got["vel_life"]).all()),
         "max_substeps": counters["max_substeps"], "twin_max_substeps": res.max_substeps,
         "all_capped": bool(np.all(res.substep_counts[moved] == 4)),
         "vx_off": float(np.max(np.abs(vx - 1e4))), "twin": m}
    return Measured(v, f"substeps {counters['max_substeps']:g} (the cap 4) on every moved "
                       f"particle: {v['all_capped']}; |vx - 1e4| <= {v['vx_off']:.3g} m/s; "
                       f"{_twin_text(m)}")


def _run_nan(session: Session) -> Measured:
    """NaN and Inf written into four particles of a running scene's state buffer."""
    cfg = _scene(session, 5000, 1250.0)
    with session.host(cfg) as host:
        host.frame(10)
        p = _particles(host)
        p.counters()
        state = p.simulation.state()
        hit = np.array([3, 17, 1000, 4999])
        state["pos_age"][hit[:2], 0] = np.nan
        state["vel_life"][hit[2], 2] = np.inf
        state["pos_age"][hit[3], 3] = np.nan
        p.simulation.buffers[p.simulation.current].write(state.tobytes())
        host.frame(11)
        counters = p.counters()
        after = p.simulation.state()
    v = {"respawns": counters["nan_respawns"], "injected": len(hit),
         "finite": bool(np.isfinite(after["pos_age"]).all()
                        and np.isfinite(after["vel_life"]).all()),
         "next_generation": bool(np.all(after["gen"][hit] == state["gen"][hit] + 1)),
         "age_zero": bool(np.all(after["pos_age"][hit, 3] == 0.0))}
    return Measured(v, f"{v['respawns']:g} of {len(hit)} respawned and counted; pool finite "
                       f"{v['finite']}")


def _run_one(session: Session) -> Measured:
    """A pool of one particle (a sphere emitter at the origin, 10 per second), 40 steps."""
    s = settings(count=1, emitters=(Emitter(shape="sphere", center=ORIGIN, radius=0.2,
                                            rate=10.0),))
    with Standalone(session.build_context("particles"), s, SOLIDS, seed=1, dt=1 / 30) as sa:
        for _ in range(40):
            start = sa.state()
            sa.step()
        got = sa.state()
        res = sa.twin_step(start, 39)
    m = twin_match(got, res, start, 1 / 30)
    v = {"finite": bool(np.isfinite(got["pos_age"]).all()), "age": float(got["pos_age"][0, 3]),
         "twin": m}
    return Measured(v, f"after 40 steps age {v['age']:.3g} s; {_twin_text(m)}")


def _run_two_million(session: Session) -> Measured:
    """The largest pool (2,000,000, 72 MB per state buffer), the exact vortex, 3 steps."""
    s = settings(count=2_000_000, vortex=VortexSettings(scale=0.6, amplitude=0.35))
    with Standalone(session.build_context("particles"), s, SOLIDS, seed=1, dt=1 / 30) as sa:
        for _ in range(3):
            sa.step()
        got = sa.state()
        counters = sa.counters()
    born = int((got["pos_age"][:, 3] >= 0).sum())
    v = {"born": born, "finite": bool(np.isfinite(got["pos_age"]).all()),
         "respawns": counters["nan_respawns"], "max_substeps": counters["max_substeps"]}
    return Measured(v, f"{born} born in 3 steps (600 expected), finite {v['finite']}, "
                       f"{counters['nan_respawns']:g} NaN respawns")


def _clock_slack(sa: Standalone, start: np.ndarray, index: int, res: Any) -> np.ndarray:
    """Per particle, how far the twin's step ``index`` moves when its time shifts by one
    float32 spacing of the flow clock there (metres): the GPU forms each substep's clock as
    float32 ``u_noise_time + speed dt_offset`` (glsl/particles/vortex.glsl), so its clock is
    only that fine (1.5e-5 s on [128, 256) s); the twin's is exact."""
    t = index * DT
    clock = float(np.float32(wrap_time(sa.settings.vortex.speed * t)))
    spacing = float(np.spacing(np.float32(clock))) / max(sa.settings.vortex.speed, 1e-30)
    slack = np.zeros(len(start))
    for shift in (-spacing, spacing):
        moved = twin_step.step(start, sa.params(DT), twin_field.simulation_field(sa.sim,
                                                                                 t + shift))
        slack = np.maximum(slack, np.linalg.norm(moved.x - res.x, axis=1))
    return slack


def _pair(sa: Standalone, start: np.ndarray, index: int) -> tuple[np.ndarray, np.ndarray, Any]:
    """The GPU steps ``index`` and ``index + 1`` from the same ``start``, and the twin of the
    first."""
    out = []
    for k in (index, index + 1):
        sa.write(start)
        sa.counters()
        sa.step(DT, index=k)
        out.append(sa.state())
    return out[0], out[1], sa.twin_step(start, index, DT)


def _run_week(session: Session) -> Measured:
    """The mixed pool stepped at t = 604800 s (step 6048000 of 0.1 s; the flow clock wrapped
    mod 256 s is 128 s there) and at t = 0: each against the twin's step at its time, and a
    step 0.1 s later moves the particles as differently there as at t = 0 (the clock is
    wrapped in float64 before float32). At 128 s the GPU's float32 clock is 1.5e-5 s coarse,
    and in the fast vortex that moves the twin by up to 2.4e-4 m: with that slack the
    positions are within tolerance (measured err/tol 0.28; 1.90 without it, 0.06 at t = 0)."""
    index = round(WEEK_S / DT)
    with _mixed(session) as sa:
        start, _ = mixed_state(sa)
        a0, b0, r0 = _pair(sa, start, 0)
        a1, b1, r1 = _pair(sa, start, index)
        slack = _clock_slack(sa, start, index, r1)
    moved = r0.substep_counts > 0

    def change(a: np.ndarray, b: np.ndarray) -> float:
        d = a["pos_age"][moved, :3].astype(np.float64) - b["pos_age"][moved, :3]
        return float(np.mean(np.linalg.norm(d, axis=1)))

    c0, c1 = change(a0, b0), change(a1, b1)
    m0, m1 = twin_match(a0, r0, start), twin_match(a1, r1, start, slack=slack)
    plain = twin_match(a1, r1, start)
    v = {"t": index * DT, "start": c0, "late": c1, "ratio": c1 / c0 if c0 > 0 else float("nan"),
         "twin": m1, "twin_at_0": m0, "pos_without_slack": plain["pos"],
         "slack_max": float(slack.max())}
    return Measured(v, f"t = {index * DT:g} s (clock 128 s): positions err/tol {m1['pos']:.3g} "
                       f"with the clock's float32 slack (<= {v['slack_max']:.2g} m), "
                       f"{plain['pos']:.3g} without; at t = 0 {m0['pos']:.3g}; a step 0.1 s "
                       f"later moves {c1:.3g} m against {c0:.3g} m at t = 0 "
                       f"(ratio {v['ratio']:.2f})")


def _run_far(session: Session) -> Measured:
    """The mixed pool with its origin, emitters and solids moved by (9.9e6, 0, -9.9e6) m."""
    def moved(p: tuple[float, ...]) -> tuple[float, ...]:
        return tuple(float(x) for x in np.asarray(p, dtype=np.float64) + FAR)

    base = settings()
    emitters = tuple(dataclasses.replace(e, center=moved(e.center)) for e in base.emitters)
    solids = tuple(dataclasses.replace(s, center=moved(s.center)) for s in SOLIDS)
    with _mixed(session, solids, origin=moved(ORIGIN), emitters=emitters) as sa:
        start, _ = mixed_state(sa)
        sa.write(start)
        sa.step(DT, index=7)
        got = sa.state()
        res = sa.twin_step(start, 7, DT)
    m = twin_match(got, res, start)
    v = {"origin_x": float(sa.settings.origin[0]), "twin": m}
    return Measured(v, f"origin x {v['origin_x']:.7g} m; {_twin_text(m)}")


def _twin_checks(prefix: str = "twin") -> dict[str, Any]:
    """The twin comparison's checks, reading ``value[prefix]``."""
    return {f"{text}": (lambda v, c=check: c(v[prefix])) for text, check in TWIN_CHECKS.items()}


EXTREMES: tuple[ExtremeCase, ...] = (
    ExtremeCase(
        "dt 0", "a step of dt = 0 leaves a finite pool (every state but NaN/Inf) bit for bit "
        "as it was and counts nothing", _run_dt_zero,
        {"pool unchanged": lambda v: v["unchanged"],
         "nothing counted": lambda v: v["counters"] == {"nan_respawns": 0.0,
                                                        "max_substeps": 1.0,
                                                        "extra_substeps": 0.0}}),
    ExtremeCase(
        "dt 1 s", "fps = 1: the host steps 1 s, the particles 0.1 s (max_dt): ages, births and "
        "the motion match the twin's step of 0.1 s", _run_dt_one,
        {"clamped to 0.1 s": lambda v: abs(v["dt"] - 0.1) <= 1e-7,
         "aged at most 0.1 s": lambda v: v["aged"] <= 0.1 + 1e-6,
         "finite": lambda v: v["finite"], **_twin_checks()}),
    ExtremeCase(
        "speed 1e4", "drift [1e4, 0, 0] m/s: every particle finite, moved ~1e4 m/s x its time "
        "(within 50 m/s: the vortex, the solids' push-out), substeps at max_substeps (4), and "
        "equal to the twin", _run_speed,
        {"finite": lambda v: v["finite"],
         "substeps capped": lambda v: v["max_substeps"] == 4 == v["twin_max_substeps"]
         and v["all_capped"],
         "moved at 1e4 m/s": lambda v: v["vx_off"] < 50.0, **_twin_checks()}),
    ExtremeCase(
        "NaN injection", "NaN/Inf written into 4 particles of a running scene: all 4 respawned "
        "(next generation, age 0) and counted by the pass, the pool finite", _run_nan,
        {"counted": lambda v: v["respawns"] == v["injected"], "finite": lambda v: v["finite"],
         "next generation": lambda v: v["next_generation"], "age 0": lambda v: v["age_zero"]}),
    ExtremeCase(
        "1 particle", "a pool of one: 40 steps, finite, alive, the last step equal to the twin's",
        _run_one,
        {"finite": lambda v: v["finite"], "alive": lambda v: v["age"] >= 0, **_twin_checks()}),
    ExtremeCase(
        "2,000,000 particles", "the largest pool (72 MB per state buffer) builds and steps (the "
        "exact vortex): 3 steps of 1/30 s at 6000 particles/s (+ the first of each emitter at "
        "t = 0) bear 600 +-8, finite, no NaN respawn", _run_two_million,
        {"600 +-8 born": lambda v: abs(v["born"] - 600) <= 8, "finite": lambda v: v["finite"],
         "no NaN respawn": lambda v: v["respawns"] == 0,
         "stepped": lambda v: v["max_substeps"] >= 1}),
    ExtremeCase(
        "a week-long run, t = 604800 s", "the mixed pool stepped at t = 604800 s equals the "
        "twin's step at that time within the tolerance plus what one float32 spacing of the "
        "GPU's flow clock moves the twin (the clock is 128 s there, mod 256 s), equals it at "
        "t = 0 within the plain tolerance, and a step 0.1 s later moves it about as "
        "differently as at t = 0 (within 3x: wrapped in float64, not frozen in float32)",
        _run_week,
        {**_twin_checks(), **{f"{k} at t = 0": c for k, c in _twin_checks("twin_at_0").items()},
         "still animates, within 3x": lambda v: 1 / 3 < v["ratio"] < 3}),
    ExtremeCase(
        "origin 9.9e6 m out", "the mixed pool with its origin, emitters and solids moved by "
        "(9.9e6, 0, -9.9e6) m: one step equals the twin's (positions are metres from the "
        "origin; the vortex through the far-origin split)", _run_far,
        {"moved": lambda v: v["origin_x"] > 9.8e6, **_twin_checks()}),
)
