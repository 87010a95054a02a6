"""The particles' transform-feedback step (glsl/particles/step.vert) against its float64 twin
(app/effects/particles/twin/: step.py, field.py, random.py; its parameters from params.py, the
same object the GPU's uniforms come from), its convergence orders, the solids, determinism through
the host, and respawns. The stiff and extreme inputs (dt 0 and 1 s, speed 1e4, NaN, 1 and
2,000,000 particles, a week, 9.9e6 m out) are declared in
``noisefx.effects.particles.studies.extremes`` and run by tests/test_extremes.py.

The mixed pool and the comparison with the twin are
``noisefx.effects.particles.studies.twin_check`` (shared with those cases). Tolerances (float32
on the GPU vs float64 in the twin): positions within ``POS_REL`` x the step's displacement +
``POS_ABS`` (float32 rounding of coordinates of a few metres is ~2.4e-7 per operation; the
vortex field's own GPU error is ~1e-5 of its value, tests/test_particles_vortex.py), velocities
within that over the time lived, ages within 2 ulp, generations and the hash bit for bit.
"""

from __future__ import annotations

import dataclasses
import itertools
import re
from pathlib import Path

import moderngl
import numpy as np
import pytest

from noisefx.effects.particles.emitters import emitter_of
from noisefx.effects.particles.fluid_settings import FluidSettings
from noisefx.effects.particles.params import StepParams, relative_solids
from noisefx.effects.particles.settings import ParticlesSettings
from noisefx.effects.particles.studies.standalone import Standalone
from noisefx.effects.particles.studies.twin_check import (
    DT,
    EMITTERS,
    FAST,
    ORIGIN,
    POS_ABS,
    SOLIDS,
    mixed_state,
    settings,
    twin_match,
    ulp,
)
from noisefx.effects.particles.twin import field as twin_field
from noisefx.effects.particles.twin import random as twin_random
from noisefx.effects.particles.twin import step as twin_step
from noisefx.effects.particles.vortex import VortexSettings
from noisefx.passes import solids as geo
from noisefx.scene.loader import load_scene
from noisefx.scene.standalone import standalone_build

GLSL = Path(__file__).resolve().parent / "glsl"
# convergence: the textbook orders of Euler, midpoint RK2, classic RK4, within ORDER_TOL (fits
# over 3 dts of a float32 run: measured 1.00, 2.00, 3.95; 0.3 still tells each from the next)
ORDERS = {"euler": 1.0, "rk2": 2.0, "rk4": 4.0}
ORDER_TOL = 0.3


def standalone(ctx, settings, solids=(), **kwargs) -> Standalone:
    """A :class:`Standalone` pool in its own standalone build context (released with it)."""
    return Standalone(standalone_build(ctx, "particles"), settings, solids, **kwargs)


def compare(gpu: np.ndarray, res: twin_step.StepResult, start: np.ndarray, dt: float = DT
            ) -> dict[str, float]:
    """Assert the GPU's step equals the twin's, every figure of
    ``noisefx.effects.particles.studies.twin_check.twin_match``; returns the worst ratios (for the
    record)."""
    m = twin_match(gpu, res, start, dt)
    for key in ("gen", "nan_ages", "ages", "life", "finite"):
        assert m[key], key
    assert m["pos"] <= 1.0, f"worst position error / tolerance {m['pos']:.3g}"
    assert m["unmoved_velocity"]
    assert m["vel"] <= 1.0, f"worst velocity error / tolerance {m['vel']:.3g}"
    return {"pos": m["pos"], "pos_rel": m["pos_rel"]}


@pytest.fixture
def mixed(ctx):
    made = []

    def make(**kw):
        sa = standalone(ctx, settings(**kw), SOLIDS, seed=987, dt=DT)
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
    assert abs(counters["extra_substeps"] - res.extra_substeps) <= 1e-3 * res.substeps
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
    sdf = geo.occluders_sdf(relative_solids(SOLIDS, ORIGIN),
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
    with standalone(ctx, s, SOLIDS, seed=3, dt=1.0 / 30.0) as sa:
        for _ in range(30):
            sa.step()
        start = sa.state()
        sa.counters()
        sa.step()
        gpu = sa.state()
        counters = sa.counters()
        fluid = twin_field.FluidSampler.of(sa.sim.fluid)
        res = sa.twin_step(start, 30)
    x = res.x[res.substep_counts > 0]
    assert np.linalg.norm(fluid(x), axis=1).max() > 0.05       # the fluid moves them
    compare(gpu, res, start, 1.0 / 30.0)
    assert counters["nan_respawns"] == res.nan_respawns == 0
    assert counters["max_substeps"] == res.max_substeps


BAKED_FLUID = FluidSettings(cells=(16, 24, 16), lo=(-1.6, 0.0, -1.6), hi=(1.6, 4.8, 1.6),
                            iterations=10)


def baked_settings(**kw) -> ParticlesSettings:
    return settings(integrator="rk2", max_dt=0.1, fluid=BAKED_FLUID,
                    vortex=VortexSettings(scale=0.6, amplitude=0.7, grid=(16, 24, 16)),
                    emitters=(dataclasses.replace(EMITTERS[0], temperature=40.0),
                              *EMITTERS[1:]), **kw)


def test_one_step_with_the_baked_grid_equals_the_twin(ctx) -> None:
    """vortex.grid bakes vortex + fluid once per step: the baked texture equals the exact
    twin (vortex + fluid sampler) at the cell centres, and one step sampling it (GL LINEAR,
    clamped beyond the box, frozen over the step) equals the twin's."""
    with standalone(ctx, baked_settings(), SOLIDS, seed=3, dt=1.0 / 30.0) as sa:
        for _ in range(30):
            sa.step()
        start = sa.state()
        sa.counters()
        sa.step()
        gpu = sa.state()
        counters = sa.counters()
        res = sa.twin_step(start, 30)
        sim = sa.sim
        want = twin_field.bake(sim.settings, 30 / 30.0, sim.seed, sim.solids,
                         fluid=twin_field.FluidSampler.of(sim.fluid)).values
        values = sim.bake.values().astype(np.float64)
    assert np.abs(values - want).max() <= 2e-5 * np.abs(want).max()
    compare(gpu, res, start, 1.0 / 30.0)
    assert counters["nan_respawns"] == res.nan_respawns == 0
    assert counters["max_substeps"] == res.max_substeps


def test_the_baked_field_is_not_exactly_divergence_free(ctx) -> None:
    """Trilinear interpolation of the divergence-free vortex on the particles scene's grid
    (32 x 48 x 32 cells of 0.1 m over its fluid box; its vortex: scale 0.6 m, 2 octaves):
    div u relative to |grad u| (RMS over 4000 points inside the box; central differences
    h = 1e-4 m on the float64 twins): exact field 1.2e-7, baked 0.135 (0.245 with 0.2 m
    cells, 0.066 with 0.05 m: first order in the cell size) - a pool advected through the
    baked field is not incompressible."""
    s = settings(integrator="rk2", vortex=VortexSettings(scale=0.6, amplitude=0.7,
                                                         grid=(32, 48, 32)),
                 fluid=dataclasses.replace(BAKED_FLUID, enabled=False))
    with standalone(ctx, s, (), seed=3, dt=1.0 / 30.0) as sa:
        sa.step()
        baked = twin_field.BakedSampler.of(sa.sim.bake)
        exact = twin_field.scene_field(s, 0.0, sa.sim.seed)
    rng = np.random.default_rng(9)
    lo, hi = np.asarray(BAKED_FLUID.lo), np.asarray(BAKED_FLUID.hi)
    x = rng.uniform(lo + 0.3, hi - 0.3, (4000, 3))
    h = 1e-4

    def gradient(f) -> np.ndarray:
        cols = [(f(x + h * e) - f(x - h * e)) / (2 * h) for e in np.eye(3)]
        return np.stack(cols, axis=-1)                       # [n, component, axis]

    ratios = {}
    for name, f in (("exact", lambda p: exact(p, 0.0)), ("baked", baked)):
        g = gradient(f)
        div = np.trace(g, axis1=1, axis2=2)
        ratios[name] = float(np.sqrt(np.mean(div ** 2) / np.mean(np.sum(g ** 2, axis=(1, 2)))))
    assert ratios["exact"] < 1e-5
    assert 0.05 < ratios["baked"] < 0.3, ratios


def test_the_gpu_and_the_twin_step_with_the_same_parameters(mixed) -> None:
    """The step program's uniforms are the values the twin steps with (one derivation,
    StepParams), and those are the settings': the emitters relative to the far origin in
    float32, unit normals, and cfl / finest frequency = 0.5 / (2 / 0.5 m) = 0.125 m (the
    vortex's second octave; no fluid)."""
    sa = mixed()
    p, prog, n = sa.params(DT), sa.sim.program, len(EMITTERS)

    def read(name: str, dtype: str, width: int = 1) -> np.ndarray:
        return np.frombuffer(prog[name].read(), dtype=dtype).reshape(-1, width)[:n].squeeze()

    centre = np.array([e.center for e in EMITTERS]) - np.array(ORIGIN)
    normal = np.array([e.normal for e in EMITTERS])
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    assert np.array_equal(read("u_emitter_center", "<f4", 3), centre.astype(np.float32))
    assert np.array_equal(read("u_emitter_center", "<f4", 3), p.center.astype(np.float32))
    assert np.array_equal(read("u_emitter_normal", "<f4", 3), normal.astype(np.float32))
    assert np.array_equal(read("u_emitter_normal", "<f4", 3), p.normal.astype(np.float32))
    assert np.array_equal(read("u_emitter_radius", "<f4"), p.radius.astype(np.float32))
    assert list(read("u_emitter_shape", "<i4")) == list(p.shape) == [1, 1, 2, 0]
    assert list(read("u_emitter_first", "<i4")) == list(p.first) == list(sa.sim.layout.first)
    assert prog["u_emitter_count"].value == n
    assert prog["u_cfl_length"].value == p.cfl_length == float(np.float32(0.125))
    assert prog["u_max_substeps"].value == p.max_substeps == 4
    assert p.dt == float(np.float32(DT)) and p.seed == 987


def test_spawn_positions_match_and_the_hash_is_bit_exact(ctx) -> None:
    """particles_random's hash on the GPU equals twin_random.random_bits bit for bit (extreme
    seeds, indices and generations included); particles respawned with age 0 sit exactly
    where the twin's spawn_positions puts them (within float32), inside their shape."""
    from noisefx.gl.resources import Resources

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
    assert np.array_equal(got["bits"], twin_random.random_bits(*k))
    assert np.array_equal(got["value"].astype(np.float64), twin_random.particles_random(*k))
    assert 0.0 <= got["value"].min() and got["value"].max() < 1.0

    with standalone(ctx, settings(), SOLIDS, seed=0xDEADBEEF, dt=DT) as sa:
        start, _ = mixed_state(sa, seed=2)
        sa.write(start)
        sa.step(DT, index=0)
        gpu = sa.state()
        p = sa.params(DT)
    fresh = gpu["pos_age"][:, 3] == 0.0                     # born at the step's end / NaN
    assert np.count_nonzero(fresh) > 800
    index = np.flatnonzero(fresh)
    k = emitter_of(index, p.first)
    want = twin_step.spawn_positions(p, k, index, gpu["gen"][fresh])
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


# -- convergence -------------------------------------------------------------------------------

def test_convergence_orders_on_the_gpu(ctx) -> None:
    """Euler, RK2, RK4 through transform feedback against RK4 at dt_min / 16 over T = 2 s
    from the same start (1024 particles, vortex only, no respawn, no solids, no substeps).
    ``turning`` field (scale 1 m, 0.3 m/s, clock speed 8: particles move a tenth of a noise
    cell): orders 1, 2, 4 within 0.3, fitted over the 3 smallest of dt = 2 s / (10, 14, 20,
    28, 40) whose error is >= 10x the float32 floor (RK4 at dt_min / 8 against the reference,
    7e-7 m): Euler and RK2 over dt 0.05-0.1, RK4 over 0.071-0.14 (at 0.05 it is within 4x
    the floor); measured 1.00, 2.00, 3.95. ``scene`` field (the particles scene's vortex,
    exact, 0.7 m/s: particles cross many noise cells), dt = 2 s / (20 .. 80): RK2 2 within
    0.3 (measured 1.82 over dt 0.025-0.05), RK4 limited to ~3 (measured 3.36) - the curl of
    C2 noise is C1 and every lattice plane a step crosses costs O(h^3) (the float64 twin: 3.6
    -> 3.0 from dt 0.2 to 0.006 in a 0.4 m/s field)."""
    from noisefx.effects.particles.studies.common import field_settings
    from noisefx.effects.particles.studies.convergence import convergence

    dts = [2.0 / n for n in (10, 14, 20, 28, 40)]
    builds = lambda: standalone_build(ctx, "particles")  # noqa: E731
    turning = convergence(builds, field_settings("turning"), 1024, dts)
    for i, want in ORDERS.items():
        assert abs(turning["order"][i] - want) <= ORDER_TOL, (i, turning["order"][i])
        assert len(turning["fit"][i]) == 3
        errors = turning["errors"][i]
        assert all(b < a for a, b in itertools.pairwise(errors))
    assert turning["floor"] < 1e-5
    vortex = load_scene("particles").passes["particles"].vortex
    scene = convergence(builds, field_settings("scene", vortex), 1024,
                        [2.0 / n for n in (20, 28, 40, 57, 80)], integrators=("rk2", "rk4"))
    assert abs(scene["order"]["rk2"] - 2.0) <= ORDER_TOL
    assert 2.7 <= scene["order"]["rk4"] <= 3.7


# -- scenes through the host -------------------------------------------------------------------

def scene_text(count: int = 20_000, rate: float = 5000.0, extra: str = "") -> str:
    """The bundled particles scene with a smaller pool (the same 4 s lifetimes)."""
    from noisefx import paths

    text = (paths.SCENES_ROOT / "particles.toml").read_text()
    assert "count = 200000" in text and "rate = 50000.0" in text
    text = text.replace("count = 200000", f"count = {count}")
    text = text.replace("rate = 50000.0", f"rate = {rate!r}")
    return text.replace("size = [640, 360]", "size = [96, 54]") + extra


def load_text(tmp_path: Path, text: str, name: str = "scene.toml"):
    from noisefx.scene.loader import load_scene

    path = tmp_path / name
    path.write_text(text)
    return load_scene(str(path)), path


def particles_pass(host):
    return next(p for spec, p, _ in host.passes if spec.name == "particles")


def test_after_500_steps_no_particle_is_inside_an_occluder_and_they_pass_the_ball(
        ctx, tmp_path: Path) -> None:
    """The particles scene (10,000 particles, its fluid, baked vortex, ball and ground)
    stepped 500 times (16.7 s): every born particle outside both solids (SDF >= -1e-4 m), and
    the plume goes around the ball: particles beside it at its height and above its top
    (with 20,000: ~2900 above 1.9 m at frame 500, nearly all off the axis - a wake)."""
    from tests.frames import hosted

    cfg, _ = load_text(tmp_path, scene_text(count=10_000, rate=2500.0))
    with hosted(ctx, cfg) as host:
        host.frame(500)
        sim = particles_pass(host).simulation
        state = sim.state()
        counters = particles_pass(host).counters()
    born = state["pos_age"][:, 3] >= 0
    x = state["pos_age"][born, :3].astype(np.float64)
    assert np.isfinite(x).all() and born.mean() > 0.99
    sdf = geo.occluders_sdf(relative_solids(sim.solids, sim.origin), x)
    assert sdf.min() >= -1e-4, sdf.min()
    r = np.hypot(x[:, 0], x[:, 2])
    above = x[:, 1] > 1.9                                  # higher than the ball's top
    beside = (np.abs(x[:, 1] - 1.5) < 0.2) & (r > 0.4) & (r < 0.8)
    assert above.sum() > 500 and beside.sum() > 500, (above.sum(), beside.sum())
    assert counters["nan_respawns"] == 0


def test_frame_n_is_the_same_whatever_came_before(ctx, tmp_path: Path) -> None:
    """Frame 24's pool after frames 0..23, alone from a reset, and rewound from a snapshot
    (snapshot_every = 8: frames 24, then 13, then 24 again) is the same bit for bit, and so
    is its image; the demo shows host.frame's state (the same code path)."""
    from tests.frames import hosted

    cfg, _ = load_text(tmp_path, scene_text())
    with hosted(ctx, cfg) as host:
        for i in range(25):
            host.frame(i)
        seq, seq_rgb = particles_pass(host).simulation.state(), host.read_rgb()
    with hosted(ctx, cfg) as host:
        host.frame(24)
        alone, alone_rgb = particles_pass(host).simulation.state(), host.read_rgb()
    cfg8, _ = load_text(tmp_path, scene_text(extra="").replace(
        "seed = 13", "seed = 13\nsnapshot_every = 8"), "snap.toml")
    with hosted(ctx, cfg8) as host:
        host.frame(24)
        host.frame(13)
        assert host.stepper.last.restored == 8
        mid = particles_pass(host).simulation.state()
        host.frame(24)        # forward past the snapshot the first frame(24) took: restored
        assert host.stepper.last.restored == 24 and host.stepper.last.steps == 0
        snap = particles_pass(host).simulation.state()
    with hosted(ctx, cfg) as host:
        host.frame(13)
        assert mid.tobytes() == particles_pass(host).simulation.state().tobytes()
    assert seq.tobytes() == alone.tobytes() == snap.tobytes()
    assert np.array_equal(seq_rgb, alone_rgb)
    assert (seq["pos_age"][:, 3] >= 0).sum() > 1000          # something was simulated


def test_frame_n_is_the_same_in_two_processes(ctx, tmp_path: Path) -> None:
    """``noisefx capture --frame 20`` in two subprocesses writes the same PNG, equal to the
    frame rendered here."""
    from tests.frames import hosted
    from tests.scenes import read_png, run_cli

    cfg, path = load_text(tmp_path, scene_text())
    images = []
    for k in range(2):
        out = tmp_path / f"out{k}"
        result = run_cli("capture", str(path), "--frame", "20", "--out", str(out))
        assert result.returncode == 0, result.stderr
        images.append(read_png(out / "frame_00020.png"))
    with hosted(ctx, cfg) as host:
        host.frame(20)
        here = host.read_rgb()
    assert np.array_equal(images[0], images[1])
    assert np.array_equal(images[0], here)
    assert images[0].max() > images[0].min()


# -- stiff and extreme, respawns ---------------------------------------------------------------

# dt 0 and 1 s, speed 1e4, NaN injection, 1 and 2,000,000 particles, a week, 9.9e6 m out: the
# particles' extreme cases, declared in noisefx.effects.particles.studies.extremes and run by
# tests/test_extremes.py.


def test_the_vortex_clock_advances_by_the_clamped_step(ctx, tmp_path: Path) -> None:
    """fps = 1 with max_dt 0.1: the particles move 0.1 s per step, and so does the vortex's
    flow-noise clock - step k starts at t = k x 0.1 s, not at the host's k x 1 s (the eddies
    would turn 10x faster than the particles move through them). The exact field (grid =
    [0, 0, 0]): step 3 on the GPU equals the twin at t = 0.3 s, and the twin at the host's
    3 s differs from it by far more than the tolerance. The baked field (the scene's grid)
    equals the twin's bake at 0.3 s. Frame 4 alone equals frame 4 after 0..3."""
    from noisefx.effects.particles.params import step_time
    from tests.frames import hosted

    text = scene_text(count=2000, rate=500.0).replace("fps = 30.0", "fps = 1.0")
    cfg, _ = load_text(tmp_path, text.replace("grid = [32, 48, 32]", "grid = [0, 0, 0]"))
    with hosted(ctx, cfg) as host:
        host.frame(3)
        sim = particles_pass(host).simulation
        start = sim.state()
        host.frame(4)
        got = sim.state()
        assert step_time(sim.settings, 3, 1.0) == pytest.approx(0.3)
        params = StepParams.of_simulation(sim, 1.0)
        res = twin_step.step(start, params, twin_field.simulation_field(sim, 0.3))
        host_clock = twin_step.step(start, params, twin_field.simulation_field(sim, 3.0))
    with hosted(ctx, cfg) as host:
        host.frame(4)
        alone = particles_pass(host).simulation.state()
    assert alone.tobytes() == got.tobytes()
    moved = res.substep_counts > 0
    apart = np.linalg.norm(host_clock.x - res.x, axis=1)[moved]
    assert moved.sum() > 100 and np.median(apart) > 100 * POS_ABS      # the clocks differ
    compare(got, res, start, 0.1)
    # the per-step bake (the scene's key bakes mix two clocks: tests/test_particles_vortex_bake)
    per_step = re.sub(r"bake_every = \d+", "bake_every = 1", text)
    assert "bake_every = 1" in per_step
    baked_cfg, _ = load_text(tmp_path, per_step, "baked.toml")
    with hosted(ctx, baked_cfg) as host:
        host.frame(4)                                       # baked at step 3's start
        sim = particles_pass(host).simulation
        values = sim.bake.values().astype(np.float64)
        fluid = twin_field.FluidSampler.of(sim.fluid)
        want = twin_field.bake(sim.settings, 0.3, sim.seed, sim.solids, fluid=fluid).values
        late = twin_field.bake(sim.settings, 3.0, sim.seed, sim.solids, fluid=fluid).values
    assert np.abs(values - want).max() <= 2e-5 * np.abs(want).max()
    assert np.abs(late - want).max() > 0.1 * np.abs(want).max()


@pytest.mark.parametrize("speed", [np.nan, np.inf])
def test_a_nan_or_infinite_field_takes_max_substeps_and_respawns(mixed, speed: float) -> None:
    """A NaN or infinite velocity field (a NaN / infinite drift here, as a blown-up fluid would
    give): the CFL count ceil(|u| T / cfl_length) is NaN or +inf, and GLSL's clamp() of NaN
    is undefined. Both take max_substeps (the cap, as any speed beyond it does), on the GPU
    and in the twin, and every particle the step moved breaks and respawns, counted."""
    sa = mixed(drift=(speed, 0.0, 0.0))
    start, kind = mixed_state(sa)
    sa.write(start)
    sa.counters()
    sa.step(DT, index=2)
    got, counters = sa.state(), sa.counters()
    with np.errstate(invalid="ignore"):             # the twin's noise at non-finite points
        res = sa.twin_step(start, 2, DT)
    moved = res.substep_counts > 0
    assert moved.sum() > 1000 and np.all(res.substep_counts[moved] == 4)
    assert counters["max_substeps"] == res.max_substeps == 4
    assert counters["extra_substeps"] == res.extra_substeps == 3 * moved.sum()
    bad = np.count_nonzero(kind == 5)
    assert counters["nan_respawns"] == res.nan_respawns == bad + moved.sum()
    assert np.isfinite(got["pos_age"]).all() and np.isfinite(got["vel_life"]).all()
    compare(got, res, start)


def test_a_pool_over_the_buffer_limit_is_one_error_naming_it(ctx) -> None:
    """2,000,000 particles need 68 MiB per state buffer (the extreme case
    "2,000,000 particles" builds and steps them): with the limit at 64 MiB the pool is a
    ParticleError naming it."""
    from noisefx.effects.particles import particles as pp

    s = settings(count=2_000_000, vortex=VortexSettings(scale=0.6, amplitude=0.35))
    limit = pp.MAX_BUFFER_BYTES
    try:
        pp.MAX_BUFFER_BYTES = 1 << 26                      # 64 MiB: 2M particles need 68
        with pytest.raises(pp.ParticleError, match="64 MiB"):
            standalone(ctx, s, SOLIDS)
    finally:
        pp.MAX_BUFFER_BYTES = limit


def test_the_first_particle_of_each_emitter_starts_at_its_emitter(mixed) -> None:
    """Particle j of an emitter is born at j / rate; j = 0 (age -1e-30 in the initial pool:
    a -0.0 read as alive and it lived its first life from the simulation origin) is spawned
    in step 0 like the others, generation 1."""
    sa = mixed(drift=(0.0, 0.0, 0.0))
    start = sa.state()
    first = np.array(sa.sim.layout.first)
    assert np.all(start["pos_age"][first, 3] < 0)
    sa.step(DT, index=0)
    got = sa.state()
    compare(got, sa.twin_step(start, 0, DT), start)
    p = sa.params()
    d = np.linalg.norm(got["pos_age"][first, :3] - p.center, axis=1)
    reach = p.radius + 3.0 * DT * FAST.amplitude * 4          # the emitter + a step's motion
    assert np.all(got["gen"][first] == 1) and np.all(d <= reach), d
    assert np.all(np.linalg.norm(got["pos_age"][first, :3], axis=1) > 0.1)  # not at 0


def test_a_respawned_particle_keeps_its_spawn_the_next_step(mixed) -> None:
    """A NaN respawn leaves age 0 at the spawn of gen + 1; the next step moves it from
    there (no second birth), and a dt = 0 step leaves it as it is."""
    sa = mixed()
    pool, _ = mixed_state(sa)
    pool["pos_age"][:, 3] = 0.5
    pool["pos_age"][:10, 0] = np.nan
    sa.write(pool)
    sa.step(DT, index=0)
    once = sa.state()
    assert np.all(once["pos_age"][:10, 3] == 0) and np.all(once["gen"][:10] == pool["gen"][:10] + 1)
    sa.step(0.0, index=1)
    assert sa.state().tobytes() == once.tobytes()
    sa.step(DT, index=1)
    twice = sa.state()
    assert np.array_equal(twice["gen"][:10], once["gen"][:10])
    assert np.allclose(twice["pos_age"][:10, 3], DT)
    moved = np.linalg.norm(twice["pos_age"][:10, :3] - once["pos_age"][:10, :3], axis=1)
    speed = np.linalg.norm(twice["vel_life"][:10, :3], axis=1)
    assert np.allclose(moved, speed * DT, rtol=1e-4, atol=1e-6)


def test_a_nan_or_infinite_lifetime_is_respawned_and_counted(mixed) -> None:
    """A lifetime that is NaN, +inf or -inf (a corrupted buffer) would never let its particle
    die (``age >= life`` is false or never true): it respawns like a NaN position does -
    counted in ``nan_respawns``, generation + 1, age 0 at its emitter's fresh spawn - and
    gets its emitter's lifetime back (share / rate, as the initial pool has it). GPU and twin
    agree, and the next step moves it as an ordinary particle."""
    sa = mixed()
    pool, kind = mixed_state(sa)
    pool["pos_age"][kind == 5] = (0.1, 0.1, 0.1, 0.25)     # no other NaN/Inf: only lives
    pool["vel_life"][kind == 5, :3] = 0.0
    life = sa.state()["vel_life"][:, 3].copy()      # the emitters' lifetimes
    hit = np.array([5, 400, 1777, 2900, 4095])
    values = (np.nan, np.inf, -np.inf, np.nan, np.inf)
    alive = np.setdiff1d(np.arange(len(pool)), hit)
    pool["pos_age"][hit, 3] = 0.5                   # alive, mid-life
    pool["vel_life"][hit, 3] = values
    sa.write(pool)
    sa.counters()
    sa.step(DT, index=4)
    gpu, counters = sa.state(), sa.counters()
    res = sa.twin_step(pool, 4, DT)
    assert counters["nan_respawns"] == res.nan_respawns == len(hit)
    assert np.array_equal(gpu["vel_life"][:, 3], res.state["vel_life"][:, 3])
    assert np.array_equal(gpu["vel_life"][hit, 3], life[hit])
    assert np.array_equal(gpu["vel_life"][alive, 3], pool["vel_life"][alive, 3])
    assert np.all(gpu["gen"][hit] == pool["gen"][hit] + 1)
    assert np.all(gpu["pos_age"][hit, 3] == 0.0)
    compare(gpu, res, pool)
    sa.step(DT, index=5)
    again = sa.state()
    assert np.array_equal(again["gen"][hit], gpu["gen"][hit])
    assert np.allclose(again["pos_age"][hit, 3], DT)
    assert sa.counters()["nan_respawns"] == 0
