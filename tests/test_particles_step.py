"""The particles' transform-feedback step (glsl/particles/step.vert) against its float64 twin
(app/passes/particles/twin.py), its convergence orders, the solids, determinism through the
host, and stiff and extreme inputs.

Tolerances (float32 on the GPU vs float64 in the twin): positions within
``POS_REL`` x the step's displacement + ``POS_ABS`` (float32 rounding of coordinates of a few
metres is ~2.4e-7 per operation; the vortex field's own GPU error is ~1e-5 of its value,
tests/test_particles_vortex.py), velocities within that over the time lived, ages within 2
ulp, generations and the hash bit for bit.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import moderngl
import numpy as np
import pytest

from app.analysis.bench_particles import Standalone
from app.passes.occluders import geometry as geo
from app.passes.occluders.settings import Solid
from app.passes.particles import twin
from app.passes.particles.fluid_settings import FluidSettings
from app.passes.particles.settings import Emitter, ParticlesSettings
from app.passes.particles.vortex import VortexSettings

GLSL = Path(__file__).resolve().parent / "glsl"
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


def settings(**kw) -> ParticlesSettings:
    base = dict(count=N, origin=ORIGIN, emitters=EMITTERS, integrator="rk2", max_substeps=4,
                cfl=0.5, max_dt=DT, drift=(0.3, 0.2, -0.1), fluid=FluidSettings(enabled=False),
                vortex=FAST)
    base.update(kw)
    return ParticlesSettings(**base)


def ulp(x) -> np.ndarray:
    return np.spacing(np.abs(np.asarray(x, dtype=np.float32))).astype(np.float64)


# -- the mixed pool ----------------------------------------------------------------------------

KINDS = ("unborn", "born this step", "born at the step's end", "alive", "dying", "nan/inf",
         "inside a solid")


def mixed_state(sa: Standalone, seed: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """A pool in every state the step distinguishes (and the kind of each particle)."""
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
    st["pos_age"][inside, :3] = just_inside(rng, len(inside))
    bad = np.flatnonzero(kind == 5)
    st["pos_age"][bad[0::5], 0] = np.nan
    st["vel_life"][bad[1::5], 1] = np.inf
    st["pos_age"][bad[2::5], 3] = np.nan
    st["pos_age"][bad[3::5], 2] = -np.inf
    st["vel_life"][bad[4::5], 0] = np.nan
    return st, kind


def just_inside(rng: np.random.Generator, n: int) -> np.ndarray:
    """n simulation-coordinate points 1-5 cm inside the solids' surfaces (where a step that
    crosses a surface ends; deep inside, the SDF's normal is singular at a sphere's centre
    and so is the ramped vortex field), a third in each solid."""
    a = twin.relative_solids(SOLIDS, ORIGIN)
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
    assert np.all(geo.occluders_sdf(a, world) < -0.005)
    return world


def compare(gpu: np.ndarray, res: twin.StepResult, start: np.ndarray, dt: float = DT
            ) -> dict[str, float]:
    """Assert the GPU's step equals the twin's; returns the worst ratios (for the record)."""
    assert np.array_equal(gpu["gen"], res.state["gen"])
    age_g, age_t = gpu["pos_age"][:, 3], res.state["pos_age"][:, 3]
    assert np.array_equal(np.isnan(age_g), np.isnan(age_t))
    ok = ~np.isnan(age_t)
    assert np.all(np.abs(age_g[ok] - age_t[ok]) <= 2 * ulp(start["vel_life"][ok, 3]))
    assert np.array_equal(gpu["vel_life"][:, 3], start["vel_life"][:, 3])
    x = gpu["pos_age"][:, :3].astype(np.float64)
    assert np.isfinite(x).all()
    lived = np.where(res.substep_counts > 0, np.minimum(dt, res.state["pos_age"][:, 3]), 0.0)
    disp = np.linalg.norm(res.v, axis=1) * lived
    err = np.linalg.norm(x - res.x, axis=1)
    tol = POS_REL * disp + POS_ABS
    assert np.all(err <= tol), f"worst position error / tolerance {np.max(err / tol):.3g}"
    v = gpu["vel_life"][:, :3].astype(np.float64)
    moved = lived > 0
    verr = np.linalg.norm(v - res.v, axis=1)
    vtol = np.where(moved, tol / np.where(moved, lived, 1.0), 0.0) + 1e-6
    unmoved = ~moved
    # not moved this step: the velocity is kept (0 after a spawn)
    assert np.array_equal(v[unmoved], res.v[unmoved].astype(np.float32).astype(np.float64))
    assert np.all(verr <= vtol), f"worst velocity error / tolerance {np.max(verr / vtol):.3g}"
    return {"pos": float(np.max(err / tol)), "pos_rel": float(np.max((err - POS_ABS) /
                                                                     np.maximum(disp, 1e-9)))}


@pytest.fixture
def mixed(ctx):
    made = []

    def make(**kw):
        sa = Standalone(ctx, settings(**kw), SOLIDS, seed=987, dt=DT)
        made.append(sa)
        return sa
    yield make
    for sa in made:
        sa.release()


@pytest.mark.parametrize("integrator", ["euler", "rk2", "rk4"])
def test_one_step_equals_the_twin_in_every_state(mixed, integrator: str) -> None:
    """4096 particles (unborn, born this step, born exactly at its end, alive, dying,
    NaN/Inf-injected, inside a solid; four emitters of three shapes; three solids; a far
    origin) through one transform-feedback step and through the twin: generations equal, ages
    within 2 ulp, positions within POS_REL of the displacement + POS_ABS, substeps used."""
    sa = mixed(integrator=integrator)
    start, kind = mixed_state(sa)
    sa.write(start)
    sa.counters()
    sa.step(DT, index=7)
    gpu = sa.state()
    counters = sa.counters()
    res = sa.twin_step(start, 7, DT)
    compare(gpu, res, start)
    assert counters["nan_respawns"] == res.nan_respawns == np.count_nonzero(kind == 5)
    assert counters["max_substeps"] == res.max_substeps == 4          # the cap is reached
    assert abs(counters["substeps"] - res.substeps) <= 1e-3 * res.substeps
    assert 1.2 < res.substeps / np.count_nonzero(res.substep_counts) < 4.0
    # the states did what they should
    age = gpu["pos_age"][:, 3]
    assert np.all(age[kind == 0] < 0) and np.all(age[kind == 2] == 0)
    assert np.all(age[kind == 5] == 0)
    start_gen = start["gen"]
    renewed = gpu["gen"] != start_gen
    assert np.all(renewed[kind == 5]) and not renewed[kind == 0].any()
    assert renewed[kind == 4].mean() > 0.4 and not renewed[kind == 3].any()
    assert np.all(gpu["gen"][:8][renewed[:8]] == 0)                  # 0xFFFFFFFF + 1 wraps
    # solids: every particle the step moved ends outside them (those inside pushed to the
    # surface + SKIN; float32 rounding of the position: 1e-6)
    moved = res.substep_counts > 0
    sdf = geo.occluders_sdf(twin.relative_solids(SOLIDS, ORIGIN),
                            gpu["pos_age"][moved, :3].astype(np.float64))
    assert sdf.min() >= -1e-6
    assert np.count_nonzero(kind[moved] == 6) > 100


def test_one_step_with_the_grid_fluid_equals_the_twin(ctx) -> None:
    """The particles scene's field (drift + vortex + the grid fluid, trilinear from its state
    texture) after 30 steps of a plume: one more step on the GPU and in the twin."""
    s = settings(integrator="rk2", max_dt=0.1, vortex=VortexSettings(scale=0.6, amplitude=0.35),
                 fluid=FluidSettings(cells=(16, 24, 16), lo=(-1.6, 0.0, -1.6),
                                     hi=(1.6, 4.8, 1.6), iterations=20),
                 emitters=(dataclasses.replace(EMITTERS[0], temperature=40.0), *EMITTERS[1:]))
    with Standalone(ctx, s, SOLIDS, seed=3, dt=1.0 / 30.0) as sa:
        for _ in range(30):
            sa.step()
        start = sa.state()
        sa.counters()
        sa.step()
        gpu = sa.state()
        counters = sa.counters()
        fluid = twin.FluidSampler.of(sa.sim.fluid)
        res = sa.twin_step(start, 30)
    x = res.x[res.substep_counts > 0]
    assert np.linalg.norm(fluid(x), axis=1).max() > 0.05       # the fluid moves them
    compare(gpu, res, start, 1.0 / 30.0)
    assert counters["nan_respawns"] == res.nan_respawns == 0
    assert counters["max_substeps"] == res.max_substeps


def test_spawn_positions_match_and_the_hash_is_bit_exact(ctx) -> None:
    """particles_random's hash on the GPU equals twin.random_bits bit for bit (extreme
    seeds, indices and generations included); particles respawned with age 0 sit exactly
    where the twin's spawn_positions puts them (within float32), inside their shape."""
    from app.gl.resources import Resources

    rng = np.random.default_rng(5)
    keys = rng.integers(0, 2**32, (20000, 4), dtype=np.uint64).astype(np.uint32)
    keys[:16] = [[a, b, c, d] for a in (0, 0xFFFFFFFF) for b in (0, 0xFFFFFFFF)
                 for c in (0, 0xFFFFFFFF) for d in (0, 2)]
    res = Resources(ctx)
    try:
        prog = res.program(vertex="test_particles_step/random.vert",
                           varyings=("out_bits", "out_value"), search=(GLSL,))
        fbo = res.framebuffer("probe", [res.texture("probe", (1, 1), 4)])
        vbo = res.buffer("keys", keys.tobytes())
        out = res.buffer("out", reserve=len(keys) * 8)
        vao = res.vertex_array("probe", prog, [(vbo, "4u", "in_key")])
        fbo.use()
        vao.transform(out, moderngl.POINTS, vertices=len(keys))
        got = np.frombuffer(out.read(), dtype=[("bits", "<u4"), ("value", "<f4")])
    finally:
        res.release()
    k = keys.T
    assert np.array_equal(got["bits"], twin.random_bits(*k))
    assert np.array_equal(got["value"].astype(np.float64), twin.particles_random(*k))
    assert 0.0 <= got["value"].min() and got["value"].max() < 1.0

    with Standalone(ctx, settings(), SOLIDS, seed=0xDEADBEEF, dt=DT) as sa:
        start, _ = mixed_state(sa, seed=2)
        sa.write(start)
        sa.step(DT, index=0)
        gpu = sa.state()
        p = sa.params(DT)
    fresh = gpu["pos_age"][:, 3] == 0.0                     # born at the step's end / NaN
    assert np.count_nonzero(fresh) > 800
    index = np.flatnonzero(fresh)
    k = twin.emitter_of(index, p.first)
    want = twin.spawn_positions(p, k, index, gpu["gen"][fresh])
    x = gpu["pos_age"][fresh, :3].astype(np.float64)
    scale = np.linalg.norm(p.center[k], axis=1)[:, None] + p.radius[k][:, None]
    assert np.all(np.abs(x - want) <= 8 * ulp(scale))
    # inside the shapes: disks in their plane within the radius, balls within theirs
    d = x - p.center[k]
    r = np.linalg.norm(d, axis=1)
    assert np.all(r <= p.radius[k] * (1 + 1e-6) + 1e-6)
    disk = p.shape[k] == 1
    assert np.all(np.abs(np.sum(d[disk] * p.normal[k[disk]], axis=1)) < 1e-6)
    assert np.all(r[p.shape[k] == 0] < 1e-6)
    assert set(np.unique(k)) == {0, 1, 2, 3}
