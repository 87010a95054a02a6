"""The particles' GPU step against its float64 twin on a pool in every state the step tells
apart: what ``tests/test_particles_step.py`` and the particles' extreme cases
(:mod:`noisefx.effects.particles.studies.extremes`) compare with.

:func:`settings` is a pool of :data:`N` particles at a far-ish origin with four emitters of
three shapes, three solids and a fast vortex field; :func:`mixed_state` fills it with
particles unborn, born this step, born at the step's end, alive, dying, NaN/Inf-injected and
inside a solid. :func:`twin_match` compares one GPU step with the twin's
(:func:`noisefx.effects.particles.twin.step.step`) and gives each figure by name;
:data:`TWIN_CHECKS` says what must hold of them.

Tolerances (float32 on the GPU vs float64 in the twin): positions within ``POS_REL`` x the
step's displacement + ``POS_ABS`` (float32 rounding of coordinates of a few metres is ~2.4e-7
per operation; the vortex field's own GPU error is ~1e-5 of its value,
tests/test_particles_vortex.py), velocities within that over the time lived, ages within 2
ulp, generations and the hash bit for bit.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from noisefx.effects.particles.fluid_settings import FluidSettings
from noisefx.effects.particles.params import relative_solids
from noisefx.effects.particles.settings import Emitter, ParticlesSettings
from noisefx.effects.particles.studies.standalone import Standalone
from noisefx.effects.particles.twin import step as twin_step
from noisefx.effects.particles.vortex import VortexSettings
from noisefx.passes import solids as geo
from noisefx.passes.solids import Solid

POS_REL = 2e-4          # worst error / (POS_REL disp + POS_ABS) measured 0.22 (RK4)
POS_ABS = 2e-6          # metres: ~8 float32 ulps at |x| ~ 2 m
N = 4096
DT = 0.1                # large enough for CFL substeps in the fast field below

ORIGIN = (10.0, -3.0, 5.0)
SOLIDS = (Solid(shape="sphere", center=(10.0, -2.0, 5.0), radius=0.35),
          Solid(shape="box", center=(10.8, -2.6, 5.2), size=(0.5, 0.3, 0.6),
                rotation=(10, 25, -15)),
          Solid(shape="capsule", center=(9.2, -2.4, 4.7), radius=0.2, length=0.6,
                rotation=(0.0, 40.0, 10.0)))
EMITTERS = (Emitter(shape="disk", center=(10.1, -2.9, 5.2), radius=0.5, normal=(0.3, 0.8, 0.1),
                    rate=3000.0),
            Emitter(shape="disk", center=(9.6, -2.7, 4.8), radius=0.3, normal=(0.0, 1.0, 0.05),
                    rate=1500.0),                        # |n.y| >= 0.9: the other basis branch
            Emitter(shape="sphere", center=(9.5, -1.9, 5.0), radius=0.3, rate=1000.0),
            Emitter(shape="point", center=(10.4, -2.2, 4.6), rate=500.0))
FAST = VortexSettings(scale=0.5, amplitude=2.0, octaves=2)

def settings(**kw: Any) -> ParticlesSettings:
    """The mixed pool's settings (:data:`N` particles at :data:`ORIGIN`, :data:`EMITTERS`, the
    :data:`FAST` vortex, no fluid, RK2 with up to 4 substeps), ``kw`` replacing any."""
    base: dict[str, Any] = dict(
        count=N, origin=ORIGIN, emitters=EMITTERS, integrator="rk2", max_substeps=4, cfl=0.5,
        max_dt=DT, drift=(0.3, 0.2, -0.1), fluid=FluidSettings(enabled=False), vortex=FAST)
    base.update(kw)
    return ParticlesSettings(**base)


def ulp(x: Any) -> np.ndarray:
    """The float32 spacing at each |x|, as float64."""
    return np.spacing(np.abs(np.asarray(x, dtype=np.float32))).astype(np.float64)


# -- the mixed pool ----------------------------------------------------------------------------

KINDS = ("unborn", "born this step", "born at the step's end", "alive", "dying", "nan/inf",
         "inside a solid")


def mixed_state(sa: Standalone, seed: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """A pool in every state the step distinguishes (and the kind of each particle, an index
    into :data:`KINDS`); the particles inside a solid are inside ``sa``'s solids."""
    rng = np.random.default_rng(seed)
    st = sa.state()
    n = len(st)
    life = st["vel_life"][:, 3].astype(np.float64)
    dt = np.float32(DT)
    kind = rng.integers(0, len(KINDS), n)
    age = np.zeros(n)
    age = np.where(kind == 0, -dt - 2.0 * rng.random(n), age)
    age = np.where(kind == 1, -dt * rng.uniform(0.01, 0.99, n), age)
    age = np.where(kind == 2, -float(dt), age)
    age = np.where(kind == 3, (life - dt) * rng.random(n), age)
    age = np.where(kind == 4, life - dt * rng.uniform(0.0, 1.0, n), age)
    age = np.where(kind >= 5, 0.5 * life * rng.random(n), age)
    st["pos_age"][:, 3] = age
    st["pos_age"][:, :3] = rng.uniform(-1.0, 1.0, (n, 3)) + np.array([0.0, 0.6, 0.0])
    st["vel_life"][:, :3] = rng.normal(size=(n, 3))
    st["gen"] = rng.integers(0, 2**32, n, dtype=np.uint64).astype(np.uint32)
    st["gen"][:8] = 0xFFFFFFFF                                 # wraps to 0 on a respawn
    inside = np.flatnonzero(kind == 6)
    st["pos_age"][inside, :3] = just_inside(rng, len(inside), sa.solids, sa.settings.origin)
    bad = np.flatnonzero(kind == 5)
    st["pos_age"][bad[0::5], 0] = np.nan
    st["vel_life"][bad[1::5], 1] = np.inf
    st["pos_age"][bad[2::5], 3] = np.nan
    st["pos_age"][bad[3::5], 2] = -np.inf
    st["vel_life"][bad[4::5], 0] = np.nan
    return st, kind


def just_inside(rng: np.random.Generator, n: int, solids: tuple[Solid, ...] = SOLIDS,
                origin: tuple[float, float, float] = ORIGIN) -> np.ndarray:
    """n simulation-coordinate points 1-5 cm inside the surfaces of ``solids`` (a sphere, a
    box and a capsule, as :data:`SOLIDS`; where a step that crosses a surface ends; deep
    inside, the SDF's normal is singular at a sphere's centre and so is the ramped vortex
    field), a third in each solid."""
    a = relative_solids(solids, origin)
    depth = rng.uniform(0.01, 0.05, n)
    which = np.arange(n) % 3
    q = np.zeros((n, 3))
    for i in range(3):
        sel = which == i
        m = int(sel.sum())
        d = rng.normal(size=(m, 3))
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        k = a.params[i]
        if a.shape[i] == geo.SPHERE:
            q[sel] = d * (k[0] - depth[sel])[:, None]
        elif a.shape[i] == geo.BOX:
            face = rng.integers(0, 3, m)
            local = rng.uniform(-0.8, 0.8, (m, 3)) * k[:3]
            side = np.where(rng.random(m) < 0.5, -1.0, 1.0)
            local[np.arange(m), face] = side * (k[face] - depth[sel])
            q[sel] = local
        else:
            d[:, 0] = 0.0
            d /= np.linalg.norm(d, axis=1, keepdims=True)
            q[sel] = d * (k[1] - depth[sel])[:, None]
            q[sel, 0] = rng.uniform(-k[0], k[0], m)
    world = np.einsum("nab,nb->na", a.axes[which], q) + a.center[which]
    if not np.all(geo.occluders_sdf(a, world) < -0.005):
        raise ValueError("a point meant to be inside a solid is not")
    return world


def twin_match(gpu: np.ndarray, res: twin_step.StepResult, start: np.ndarray, dt: float = DT,
               slack: np.ndarray | None = None) -> dict[str, Any]:
    """The GPU's step ``gpu`` from ``start`` against the twin's ``res``, figure by figure
    (:data:`TWIN_CHECKS` says what must hold): generations equal (``gen``), NaN ages where the
    twin's are (``nan_ages``), ages within 2 ulp of the lifetime (``ages``), the twin's
    lifetimes (finite ones kept, NaN/inf ones reset: ``life``), positions finite
    (``finite``), the worst position error / (POS_REL x the step's displacement + POS_ABS)
    (``pos``; ``pos_rel``: the relative part alone), velocities of the
    particles the step did not move kept exactly (``unmoved_velocity``), the worst velocity
    error / its tolerance (``vel``). ``slack`` (N,) metres, when given, widens each particle's
    position tolerance (and its velocity tolerance by slack / time lived): what a known
    float32 limit of the GPU's inputs moves the twin by (the flow clock's spacing, in the
    week-long case)."""
    age_g, age_t = gpu["pos_age"][:, 3], res.state["pos_age"][:, 3]
    ok = ~np.isnan(age_t)
    kept = np.isfinite(start["vel_life"][:, 3])
    x = gpu["pos_age"][:, :3].astype(np.float64)
    lived = np.where(res.substep_counts > 0, np.minimum(dt, res.state["pos_age"][:, 3]), 0.0)
    disp = np.linalg.norm(res.v, axis=1) * lived
    err = np.linalg.norm(x - res.x, axis=1)
    tol = POS_REL * disp + POS_ABS + (0.0 if slack is None else slack)
    v = gpu["vel_life"][:, :3].astype(np.float64)
    moved = lived > 0
    verr = np.linalg.norm(v - res.v, axis=1)
    vtol = np.where(moved, tol / np.where(moved, lived, 1.0), 0.0) + 1e-6
    unmoved = ~moved
    with np.errstate(invalid="ignore"):
        pos, vel = float(np.max(err / tol)), float(np.max(verr / vtol))
    return {
        "gen": bool(np.array_equal(gpu["gen"], res.state["gen"])),
        "nan_ages": bool(np.array_equal(np.isnan(age_g), np.isnan(age_t))),
        "ages": bool(np.all(np.abs(age_g[ok] - age_t[ok])
                            <= 2 * ulp(res.state["vel_life"][ok, 3]))),
        # the twin's lifetimes; a finite one is kept, a NaN/inf one reset to the emitter's
        "life": bool(np.array_equal(gpu["vel_life"][:, 3], res.state["vel_life"][:, 3])
                     and np.array_equal(gpu["vel_life"][kept, 3], start["vel_life"][kept, 3])),
        "finite": bool(np.isfinite(x).all()),
        "pos": pos if np.isfinite(pos) else float("inf"),
        "pos_rel": float(np.max((err - POS_ABS) / np.maximum(disp, 1e-9))),   # no slack
        # not moved this step: the velocity is kept (0 after a spawn)
        "unmoved_velocity": bool(np.array_equal(
            v[unmoved], res.v[unmoved].astype(np.float32).astype(np.float64))),
        "vel": vel if np.isfinite(vel) else float("inf"),
    }


TWIN_CHECKS: Mapping[str, Callable[[Mapping[str, Any]], bool]] = {
    "generations equal": lambda m: m["gen"],
    "NaN ages where the twin's are": lambda m: m["nan_ages"],
    "ages within 2 ulp": lambda m: m["ages"],
    "lifetimes kept": lambda m: m["life"],
    "positions finite": lambda m: m["finite"],
    "positions within tolerance": lambda m: m["pos"] <= 1.0,
    "unmoved velocities kept": lambda m: m["unmoved_velocity"],
    "velocities within tolerance": lambda m: m["vel"] <= 1.0,
}


def twin_failures(match: Mapping[str, Any]) -> list[str]:
    """The :data:`TWIN_CHECKS` that do not hold for a :func:`twin_match`."""
    return [text for text, check in TWIN_CHECKS.items() if not check(match)]
