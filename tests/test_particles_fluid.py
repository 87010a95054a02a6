"""The particles' grid fluid (app/effects/particles/fluid.py, glsl/particles/fluid/*.comp,
glsl/particles/fluid_sample.glsl) against its float64 twin (twin/fluid.py) and its
physical promises.

Tolerances and why:
* one GPU step vs the float64 twin: |gpu - twin| <= 4e-6 x (the channel's largest |value|) +
  1e-7. Float32 rounding (6e-8 relative) through the ~20 dependent operations of a
  back-trace and a trilinear sample, a few source / buoyancy terms and 7 pressure iterations
  (each a contraction, so errors do not grow); the twin gets the float32 state and source
  uniforms the GPU gets. Measured <= 6e-7 of the largest velocity at dt = 0.1 s, 1.4e-6 at
  dt = 1 s (back-traces across the grid), 2.3e-7 of the largest temperature, 5e-7 of the
  largest pressure.
* the cells' pressure diagonal: 1e-6 relative (one float32 division; measured 2.6e-8).
* fluid_sample.glsl vs the twin's trilinear sampler of the same state: 2e-6 x max |u| on
  llvmpipe (it filters float textures with float weights; measured ~1e-7); elsewhere 5e-3 x
  max |u|: GPU texture units weight with 8 fractional bits (an error up to 2^-9 of the
  difference between neighbouring values).
"""

from __future__ import annotations

import dataclasses
import itertools
from pathlib import Path

import moderngl
import numpy as np
import pytest

from noisefx import paths
from noisefx.effects.particles import fluid as fl
from noisefx.effects.particles.fluid_settings import FluidSettings
from noisefx.effects.particles.studies.fluid import divergence_rows, fluid_step_ms, plume_source
from noisefx.effects.particles.twin import fluid as twin_fluid
from noisefx.gl.shaders import preprocess
from noisefx.passes.api import LIBRARY_DEFINES
from noisefx.passes.solids import Solid
from noisefx.scene.docs import reference_markdown
from noisefx.scene.standalone import standalone_build
from noisefx.schema.fields import spec_fields, validate_section
from noisefx.schema.kinds import Context, SceneError

GLSL = Path(__file__).resolve().parent / "glsl"
SMALL = FluidSettings(cells=(16, 24, 16))
TINY = FluidSettings(cells=(8, 10, 6), lo=(-1.0, 0.0, -0.5), hi=(1.0, 2.0, 1.0), iterations=7,
                     buoyancy=0.5, cooling=0.5, dissipation=0.2, ambient=3.0)
ORIGIN = np.array([1000.0, 5.0, -2000.0])      # far from the world origin: sim = world - it
SPHERE = (Solid(shape="sphere", center=(1000.3, 6.0, -1999.8), radius=0.45),)
BOX = (Solid(shape="box", center=(999.5, 5.6, -2000.0), size=(0.5, 0.4, 0.7),
             rotation=(10.0, 30.0, -20.0)),)
DT = 1.0 / 30.0
COUNTS = (0, 5, 20, 80)


@pytest.fixture
def build(ctx):
    b = standalone_build(ctx, "particles")
    yield b
    b.res.release()


def grid(build, settings: FluidSettings = SMALL, solids=(), origin=(0.0, 0.0, 0.0)):
    return fl.FluidGrid(build, settings, solids, origin)


def fields(g: fl.FluidGrid) -> twin_fluid.Fields:
    return twin_fluid.from_state(g.state_array())


def random_state(rng, geo: twin_fluid.Geometry, ambient: float) -> twin_fluid.Fields:
    nx, ny, nz = geo.cells
    u, v, w = (rng.normal(size=s) for s in ((nx + 1, ny, nz), (nx, ny + 1, nz), (nx, ny, nz + 1)))
    t = ambient + 2.0 * rng.random((nx, ny, nz))
    return twin_fluid.Fields(np.where(geo.free[0], u, 0.0), np.where(geo.free[1], v, 0.0),
                    np.where(geo.free[2], w, 0.0), np.where(geo.solid, ambient, t))


# -- settings ----------------------------------------------------------------------------------


def parse(raw: dict) -> FluidSettings:
    ctx = Context("scene.toml", Path("."), (Path("."),))
    return validate_section(FluidSettings, raw, ctx, "particles.fluid")


def test_settings_defaults_every_key_documented() -> None:
    s = parse({})
    assert s == FluidSettings()
    assert s.enabled and s.cells == (32, 48, 32) and s.solver == "rbgs"
    assert s.iterations == 10 and s.warm_start and s.open_top and s.vorticity == 0.0
    assert s.relaxation == 1.6
    assert s.cell_size == (0.0625, 0.0625, 0.0625)
    for f in spec_fields(FluidSettings):     # each key's doc reaches the users' reference, whole
        doc = f.metadata["spec"].doc
        assert doc and doc in reference_row("[particles.fluid]", f.name), f.name


@pytest.mark.parametrize(("raw", "key", "needle"), [
    ({"hi": [1.0, 0.0, 1.0]}, "particles.fluid.hi", "on every axis; not on y"),
    ({"lo": [2.0, 0.0, 3.0]}, "particles.fluid.hi", "not on x, z"),
    ({"cells": [3, 8, 8]}, "particles.fluid.cells", "4..128"),
    ({"cells": [8, 129, 8]}, "particles.fluid.cells", "4..128"),
    ({"cells": [8, 8]}, "particles.fluid.cells", "got 2 elements"),
    ({"solver": "gauss"}, "particles.fluid.solver", '"jacobi", "rbgs"'),
    ({"iterations": -1}, "particles.fluid.iterations", "0..1000"),
    ({"max_speed": 0.0}, "particles.fluid.max_speed", "> 0"),
    ({"relaxation": 2.0}, "particles.fluid.relaxation", "1..1.95"),
])
def test_bad_settings_name_the_key(raw: dict, key: str, needle: str) -> None:
    with pytest.raises(SceneError) as err:
        parse(raw)
    assert err.value.key == key and needle in str(err.value), str(err.value)
    assert "\n" not in str(err.value)


# -- geometry ----------------------------------------------------------------------------------


@pytest.mark.parametrize("solids", [(), SPHERE, BOX, SPHERE + BOX], ids=["none", "sphere", "box",
                                                                        "both"])
@pytest.mark.parametrize("open_top", [True, False])
def test_cell_info_matches_the_float64_twin(build, solids, open_top: bool) -> None:
    """Solid cells from the occluders' SDF at the cell centres (world = sim + origin), the
    free faces and the pressure diagonal, as the twin computes them from the float64 SDF."""
    s = dataclasses.replace(TINY, open_top=open_top)
    g = grid(build, s, solids, ORIGIN)
    solid = g.solid_cells().transpose(2, 1, 0)
    twin = twin_fluid.solid_cells(s, solids, ORIGIN)
    assert (solid == twin).all()
    assert solid.sum() == {(): 0, SPHERE: 32, BOX: 12, SPHERE + BOX: 44}[solids]
    geo = twin_fluid.geometry(s, solid)
    info = g.info_array().transpose(2, 1, 0, 3)
    nx, ny, nz = s.cells
    np.testing.assert_allclose(info[:nx, :ny, :nz, 1], geo.inv_diag, rtol=1e-6)
    bits = info[..., 2].astype(np.int64)
    for a in range(3):
        got = ((bits >> a) & 1).astype(bool)
        want = np.zeros(got.shape, dtype=bool)
        want[tuple(slice(0, n) for n in geo.free[a].shape)] = geo.free[a]
        assert (got == want).all(), a
    # the open top's faces above fluid cells are the only free wall faces
    assert geo.free[1][:, ny].any() == open_top
    assert not geo.free[0][0].any() and not geo.free[0][nx].any()


# -- one step against the twin -----------------------------------------------------------------


CASES = {
    "advection only": dict(iterations=0, buoyancy=0.0, cooling=0.0, dissipation=0.0,
                           warm_start=False),
    "jacobi": dict(solver="jacobi"),
    "rbgs": dict(solver="rbgs"),
    "rbgs plain": dict(solver="rbgs", relaxation=1.0),
    "jacobi vorticity": dict(solver="jacobi", vorticity=2.0),
    "rbgs vorticity closed": dict(solver="rbgs", vorticity=2.0, open_top=False),
    "rbgs dt 1 s": dict(solver="rbgs", vorticity=1.0),
}
SOURCES = [fl.FluidSource((0.0, 0.3, 0.0), 0.5, 40.0, (0.5, 1.0, 0.0)),
           fl.FluidSource((-0.5, 1.5, 0.5), 0.3, -5.0, (0.0, 0.0, -2.0))]


@pytest.mark.parametrize("case", list(CASES))
def test_one_step_matches_the_float64_twin(build, case: str) -> None:
    """Every texel of the state and the pressure after one GPU step from a random divergent
    state, against the twin's step from the same float32 state (8 x 10 x 6 cells, a sphere,
    two sources with pushes; "advection only": transport alone, nothing else moves)."""
    s = dataclasses.replace(TINY, **CASES[case])
    dt = 1.0 if case.endswith("1 s") else 0.1
    sources = [] if case == "advection only" else SOURCES
    g = grid(build, s, SPHERE, ORIGIN)
    geo = twin_fluid.geometry(s, g.solid_cells().transpose(2, 1, 0))
    rng = np.random.default_rng(7)
    state = twin_fluid.to_state(random_state(rng, geo, s.ambient), s.ambient).astype(np.float32)
    p0 = rng.normal(size=s.cells[::-1]) * 0.01 * ~g.solid_cells()
    p0 = p0.astype(np.float32)
    g.restore(state.tobytes() + (p0.tobytes() if s.warm_start else b""))
    g.step(dt, sources)
    spheres, values = fl.source_arrays(sources, g.h, s.max_speed)
    f32 = lambda x: x.astype(np.float32).astype(np.float64)    # noqa: E731
    want, p_want = twin_fluid.step(state.astype(np.float64), geo, s, dt, f32(spheres), f32(values),
                          p0.transpose(2, 1, 0).astype(np.float64))
    got = g.state_array().astype(np.float64)
    scale = np.abs(want).reshape(-1, 4).max(axis=0)
    err = np.abs(got - want).reshape(-1, 4).max(axis=0)
    assert (err <= 4e-6 * scale + 1e-7).all(), (err, scale)
    assert not np.allclose(got, state, atol=1e-3)           # the step did something
    p_got = g.pressure_array().transpose(2, 1, 0)
    assert np.abs(p_got - p_want).max() <= 4e-6 * np.abs(p_want).max() + 1e-9


# -- the projection ----------------------------------------------------------------------------


def test_divergence_falls_as_iterations_rise_and_red_black_is_faster(build) -> None:
    """One step from the same plume state (30 steps in, 16 x 24 x 16 cells), projected from
    p = 0 by 0, 5, 20, 80 iterations: |div u| (max and mean over the fluid cells) falls with
    every count for Jacobi, plain red-black Gauss-Seidel and the default over-relaxed one;
    Gauss-Seidel ends lower than Jacobi at every count (mean; the max from 20), and
    over-relaxation (1.6) lowers the max further. Measured max 0.381 -> 0.063 / 0.026 /
    0.0071 Jacobi, 0.068 / 0.018 / 0.0042 Gauss-Seidel, 0.024 / 0.0052 / 0.0020 SOR."""
    s = dataclasses.replace(SMALL, warm_start=False)
    rows = divergence_rows(build, dataclasses.replace(s, relaxation=1.0), counts=COUNTS,
                              repeats=1, warm_steps=30)
    rows += [dict(r, solver="sor") for r in divergence_rows(
        build, s, counts=COUNTS, solvers=("rbgs",), repeats=1, warm_steps=30)]
    by = {(r["solver"], r["iterations"]): r for r in rows}
    for solver in ("jacobi", "rbgs", "sor"):
        for key in ("max_div", "mean_div"):
            seq = [by[solver, n][key] for n in COUNTS]
            assert all(a > b for a, b in itertools.pairwise(seq)), (solver, key, seq)
        assert by[solver, 80]["max_div"] < 0.02 * by[solver, 0]["max_div"]
    for n in (5, 20, 80):
        assert by["rbgs", n]["mean_div"] < by["jacobi", n]["mean_div"]
        assert by["sor", n]["max_div"] < 0.7 * by["rbgs", n]["max_div"]
    for n in (20, 80):
        assert by["rbgs", n]["max_div"] < 0.8 * by["jacobi", n]["max_div"]


def test_warm_start_leaves_less_divergence(build) -> None:
    """The default warm start (the last step's pressure as the first guess) after the same
    30 plume steps: less divergence at 20 iterations than from p = 0."""
    cold, warm = (divergence_rows(build, dataclasses.replace(SMALL, warm_start=w),
                                    counts=(20,), solvers=("rbgs",), repeats=1)[0]
                  for w in (False, True))
    assert warm["max_div"] < 0.5 * cold["max_div"]
    assert warm["mean_div"] < 0.5 * cold["mean_div"]


# -- physics -----------------------------------------------------------------------------------


def test_a_hot_source_rises_and_stays_finite_for_200_steps(build) -> None:
    g = grid(build)
    src = plume_source(SMALL)
    for _ in range(200):
        g.step(DT, [src])
    st = g.state_array()
    assert np.isfinite(st).all()
    f = twin_fluid.from_state(st)
    centres = twin_fluid.cell_centres(SMALL)
    above = ((np.hypot(centres[..., 0] - src.center[0], centres[..., 2] - src.center[2])
              < src.radius) & (centres[..., 1] > src.center[1]))
    v_centre = 0.5 * (f.v[:, :-1] + f.v[:, 1:])
    assert v_centre[above].mean() > 0.3                  # m/s (measured 0.75)
    assert f.t[above].mean() > SMALL.ambient + 0.05       # heat carried up (measured 0.22)
    assert np.abs(st[..., :3]).max() <= SMALL.max_speed * 1.5
    top, mean = g.divergence()
    # 1/s, against velocity gradients of ~10 1/s (measured 0.0033 / 0.0011)
    assert top < 0.02 and mean < 5e-3


def test_no_flow_into_a_solid_sphere(build) -> None:
    """A sphere over the plume: every face of a solid cell has zero normal velocity (free
    slip: nothing holds the tangential flow beside it), solid cells stay at ambient, the
    plume goes around (warm air beside the sphere's equator, measured 0.059 with the
    source at 1 after 8 s; slow cooling, so that it gets there)."""
    s = dataclasses.replace(SMALL, cooling=0.2)
    sphere = (Solid(shape="sphere", center=(0.0, 1.2, 0.0), radius=0.4),)
    g = grid(build, s, sphere)
    src = plume_source(s)
    for _ in range(240):
        g.step(DT, [src])
    f = fields(g)
    solid = g.solid_cells().transpose(2, 1, 0)
    assert solid.sum() > 100
    for a, face in enumerate((f.u, f.v, f.w)):
        pad = [(0, 0)] * 3
        pad[a] = (0, 1)
        before = np.pad(solid, pad)                      # the cell below/left of each face
        pad[a] = (1, 0)
        after = np.pad(solid, pad)
        touching = before | after
        assert touching.any()
        assert (face[touching] == 0.0).all(), a
    assert (f.t[solid] == SMALL.ambient).all()
    # warm air beside the sphere's equator: the plume flowed around it
    c = twin_fluid.cell_centres(SMALL)
    ring = (~solid & (np.abs(c[..., 1] - 1.2) < 0.1)
            & (np.hypot(c[..., 0], c[..., 2]) < 0.6))
    assert f.t[ring].max() > s.ambient + 0.04


# -- determinism, replay, extremes -------------------------------------------------------------


@pytest.mark.parametrize("settings", [SMALL, dataclasses.replace(SMALL, solver="jacobi",
                                                                 vorticity=2.0)],
                         ids=["rbgs", "jacobi vorticity"])
def test_snapshot_restore_replays_bit_identically(build, settings) -> None:
    g = grid(build, settings, SPHERE, ORIGIN + np.array([0.3, -4.0, 0.0]))
    src = plume_source(settings)
    for _ in range(10):
        g.step(DT, [src])
    snap = g.snapshot()
    for _ in range(5):
        g.step(DT, [src])
    first = g.snapshot()
    g.restore(snap)
    for _ in range(5):
        g.step(DT, [src])
    assert g.snapshot() == first
    other = grid(build, settings, SPHERE, ORIGIN + np.array([0.3, -4.0, 0.0]))
    for _ in range(15):
        other.step(DT, [src])
    assert other.snapshot() == first                     # a fresh grid: the same bits
    g.reset()
    assert np.array_equal(g.state_array()[..., :3], np.zeros_like(g.state_array()[..., :3]))


def test_zero_dt_changes_nothing(build) -> None:
    g = grid(build)
    for _ in range(5):
        g.step(DT, [plume_source(SMALL)])
    before = g.snapshot()
    g.step(0.0, [plume_source(SMALL, temperature=100.0)])
    assert g.snapshot() == before


@pytest.mark.parametrize("temperature", [1e38, -1e38, float("inf")])
def test_one_second_steps_and_huge_temperatures_stay_finite(build, temperature: float) -> None:
    """dt = 1 s with a source at an extreme temperature and strong buoyancy and vorticity:
    the back-traces leave the grid (clamped), the temperature is clamped to +-1e30, every
    velocity component to max_speed before the projection."""
    s = dataclasses.replace(SMALL, buoyancy=1e4, vorticity=50.0, source_rate=1e4)
    g = grid(build, s, SPHERE, ORIGIN)
    src = dataclasses.replace(plume_source(s), temperature=temperature,
                              velocity=(1e9, -1e9, 0.0))
    for _ in range(20):
        g.step(1.0, [src])
    st = g.state_array()
    assert np.isfinite(st).all()
    assert np.abs(st[..., 3]).max() <= fl.MAX_TEMPERATURE
    assert np.abs(st[..., :3]).max() < 100.0 * s.max_speed


def test_bad_steps_and_snapshots_are_errors(build) -> None:
    g = grid(build, TINY)
    for dt in (-0.1, float("nan"), float("inf"), 2e6):
        with pytest.raises(ValueError, match="dt"):
            g.step(dt)
    with pytest.raises(ValueError, match="at most 32"):
        g.step(DT, [plume_source(TINY)] * 33)
    with pytest.raises(ValueError, match="not finite"):
        g.step(DT, [dataclasses.replace(plume_source(TINY), temperature=float("nan"))])
    with pytest.raises(ValueError, match="snapshot"):
        g.restore(b"\0" * 16)


# -- what the particles see --------------------------------------------------------------------


def probe(ctx, g: fl.FluidGrid, points: np.ndarray) -> np.ndarray:
    """(fluid_velocity, fluid_temperature) at simulation points, by transform feedback."""
    src = preprocess("test_particles_fluid/probe.vert", LIBRARY_DEFINES,
                     root=(GLSL, paths.GLSL_ROOT))
    prog = ctx.program(vertex_shader=src.source, varyings=("out_value",))
    fbo_tex = ctx.texture((1, 1), 4)
    fbo = ctx.framebuffer([fbo_tex])
    vbo = ctx.buffer(points.astype(np.float32).tobytes())
    out = ctx.buffer(reserve=len(points) * 16)
    vao = ctx.vertex_array(prog, [(vbo, "3f", "in_point")])
    try:
        g.bind(prog)
        fbo.use()
        vao.transform(out, moderngl.POINTS, vertices=len(points))
        return np.frombuffer(out.read(), dtype=np.float32).reshape(-1, 4).astype(np.float64)
    finally:
        for obj in (vao, out, vbo, fbo, fbo_tex, prog):
            obj.release()


def test_fluid_sample_matches_the_twin_sampler(ctx, build) -> None:
    """fluid_velocity / fluid_temperature at random points in and around the box (zero and
    ambient outside it) against the twin's trilinear samples of the read-back state."""
    s = dataclasses.replace(SMALL, ambient=2.0)
    g = grid(build, s, SPHERE, ORIGIN)
    src = plume_source(s, temperature=3.0)
    for _ in range(40):
        g.step(DT, [dataclasses.replace(src, velocity=(0.4, 0.0, -0.3))])
    rng = np.random.default_rng(3)
    lo, hi = np.asarray(s.lo), np.asarray(s.hi)
    pts = lo - 0.2 + rng.random((4000, 3)) * (hi - lo + 0.4)
    pts = np.concatenate([pts, [lo, hi, (lo + hi) / 2]])
    got = probe(ctx, g, pts)
    f = fields(g)
    gcoord = (pts.astype(np.float32).astype(np.float64) - lo) / np.asarray(s.cell_size)
    inside = np.all((gcoord >= 0) & (gcoord <= np.asarray(s.cells)), axis=-1)
    assert 1000 < inside.sum() < len(pts)
    want = np.zeros((len(pts), 4))
    want[:, 3] = s.ambient
    want[inside, :3] = twin_fluid.velocity(f, gcoord[inside])
    want[inside, 3] = twin_fluid.sample_temperature(f, gcoord[inside])
    speed = np.abs(want[:, :3]).max()
    assert speed > 0.2
    llvmpipe = "llvmpipe" in ctx.info["GL_RENDERER"]
    tol = 2e-6 if llvmpipe else 5e-3
    assert np.abs(got[:, :3] - want[:, :3]).max() <= tol * speed
    assert np.abs(got[:, 3] - want[:, 3]).max() <= tol * np.abs(want[:, 3]).max()
    assert (got[~inside] == want[~inside]).all()


# -- what gets built ---------------------------------------------------------------------------


def test_builds_only_what_the_settings_need(build) -> None:
    grid(build, TINY)
    names = [b.name for b in build.res.built()]
    assert "particles/fluid/pressure2" not in names and "particles/fluid/curl" not in names
    assert "particles/fluid/curl.comp" not in names and "particles/fluid/rbgs.comp" in names
    grid(build, dataclasses.replace(TINY, solver="jacobi", vorticity=1.0))
    names = [b.name for b in build.res.built()]
    for name in ("particles/fluid/pressure2", "particles/fluid/curl",
                 "particles/fluid/jacobi.comp", "particles/fluid/confine.comp"):
        assert name in names
    nx, ny, nz = TINY.cells
    state = next(b for b in build.res.built() if b.name == "particles/fluid/state0")
    assert state.bytes == (nx + 1) * (ny + 1) * (nz + 1) * 16


def test_fluid_step_ms_measures(build) -> None:
    ms = fluid_step_ms(build, TINY, steps=3, warmup=1)
    assert ms > 0.0


def reference_row(title: str, key: str) -> str:
    """The generated scene reference's row for ``key`` under the heading ``title``."""
    text = reference_markdown().split(f"### `{title}`", 1)[1].split("\n### ", 1)[0]
    return next(line for line in text.splitlines() if line.startswith(f"| `{key}` |"))


def test_cells_below_the_ground_are_solid_as_the_twin_says(build) -> None:
    """With a ground (a landscape's height field, here hills of about +-1 m and 4 m wavelength
    through a grid spanning world y -0.5 .. 1.5), the cells whose centre is below it are solid, the
    same cells as the twin's float64 heights give (compared in float32 as on the GPU), and
    the pressure diagonal follows them."""
    from noisefx.noise.params import NoiseParams
    from noisefx.passes.ground import Ground

    weights = (1.0, 0.5) + (0.0,) * (len(NoiseParams().weights) - 2)
    ground = Ground("fbm2", NoiseParams(seed=3, hash=3, weights=weights, octaves=2.0),
                    scale=4.0, height_scale=1.2)
    origin = np.array([1000.0, -0.5, -2000.0])     # the grid spans y -0.5 .. 1.5 in the world
    g = fl.FluidGrid(build, TINY, (), origin, ground)
    solid = g.solid_cells().transpose(2, 1, 0)
    twin = twin_fluid.solid_cells(TINY, (), origin, ground)
    assert (solid == twin).all()
    assert 0 < solid.sum() < solid.size                   # the hills cut through the grid
    # below a solid cell of a column every cell is solid too (a height field)
    assert (np.diff(solid.astype(int), axis=1) <= 0).all()
    geo = twin_fluid.geometry(TINY, solid)
    info = g.info_array().transpose(2, 1, 0, 3)
    nx, ny, nz = TINY.cells
    np.testing.assert_allclose(info[:nx, :ny, :nz, 1], geo.inv_diag, rtol=1e-6)
