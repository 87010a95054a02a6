"""The particles' vortex field (glsl/particles/vortex.glsl, app/effects/particles/vortex.py).

The GLSL is evaluated by transform feedback in a probe vertex shader that includes it after
lib/occluders.glsl as the particles' step does (tests/glsl/test_particles_vortex/probe.vert).
Defaults: scale 0.5 m, amplitude 0.4 m/s, 2 octaves, ramp distance 0.25 m; "A / s" below is
amplitude / scale = 0.8 1/s, the natural size of the velocity's derivatives (the RMS of
|grad v| is ~7.7 A / s).

Tolerances and why:
* GPU vs twin, no solids: <= 1e-5 m/s (2.5e-5 of the amplitude). The velocity is a_k times
  differences of flow3_grad gradients, whose float32 error is <= 3.7e-6 per lattice unit
  (test_noise_flow_grad.py) with a_0 = 0.28 m/s: ~2e-6 per component; the twin gets the
  float32 clock the GPU gets (measured 1.3e-6 m/s at |p| <= 3 m).
* GPU vs twin near solids: <= 2.5e-5 (A + |v|) per point: the ramp's psi / d0 terms and the
  SDF Hessians (1 / the distance to an edge of a box) make the speed there several times the
  amplitude (up to 5 m/s here), and the float32 error grows with it (measured <= 5.3e-6
  (A + |v|), 2.2e-5 m/s at 3.8 m/s next to a box edge).
* divergence, twin: central differences with h = 1e-4 m (2e-4 lattice units); the field is
  C1 (flow3 is C2), so the truncation is h^2 / 6 |v'''| (measured 7e-6 A / s free, 6e-5 near
  spheres); rounding 1e-16 / h. Bound 1e-3 A / s - a missing ramp-gradient term shows as O(1).
  Next to box edges and capsule ends the SDF's curvature radius is the distance itself, so the
  truncation grows like h^2 / d^3: there h = 1e-5 m and d >= 1 cm (measured 1.2e-5 A / s).
* divergence, GPU: on float32-exact grids, h = 2^-11 m (~1e-3 lattice units): the float32
  rounding of v (~2e-7 m/s) over 2 h is ~4e-4 A / s, the truncation ~1e-4: <= 1e-3 A / s
  (measured <= 5.2e-4; 7.4e-4 at h = 2^-10, where truncation grows, and 1.4e-3 at 2^-12,
  where rounding does).

* normal velocity on a surface: twin <= 1e-9 A (exact up to rounding); GPU <= 1e-5 m/s (the
  float32 surface point is up to 1e-7 m off, plus the error above; measured 3.8e-7).
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import moderngl
import numpy as np
import pytest

from noisefx.effects.particles import vortex as vx
from noisefx.effects.particles import vortex_program
from noisefx.effects.particles.twin import vortex as twin_vortex
from noisefx.gl.resources import Resources
from noisefx.noise import ref_flow
from noisefx.noise.bindings import NoiseBindings
from noisefx.noise.params import MAX_COORD, MAX_OCTAVES
from noisefx.passes import solids as geo
from noisefx.passes.api import LIBRARY_DEFINES, set_uniforms
from noisefx.passes.solids import Solid
from noisefx.scene.docs import reference_markdown
from noisefx.schema.fields import SectionDecl, setting, spec_fields, validate_section
from noisefx.schema.kinds import Context, SceneError, Table
from noisefx.schema.reference import markdown_reference
from tests.numbers import f32

GLSL = Path(__file__).resolve().parent / "glsl"
PROBE = "test_particles_vortex/probe.vert"
SEED = 1234
S = vx.VortexSettings()
A_S = S.amplitude / S.scale
TOL_FAR = 1e-5
TOL_NEAR = 2.5e-5         # times (amplitude + |v|)
DIV_TOL = 1e-3

SPHERE = [Solid(shape="sphere", center=(0.0, 0.0, 0.0), radius=0.6)]
BOX = [Solid(shape="box", center=(0.1, -0.2, 0.05), size=(0.8, 0.6, 1.0), rotation=(10, 25, -15))]
CAPSULE = [Solid(shape="capsule", center=(0.0, 0.1, 0.0), radius=0.3, length=1.0,
                 rotation=(10.0, 30.0, 0.0))]
# two spheres 0.1 m apart: both within the ramp distance in the gap
PAIR = [Solid(shape="sphere", center=(0.0, 0.0, 0.0), radius=0.6),
        Solid(shape="sphere", center=(1.3, 0.0, 0.0), radius=0.6)]
MIXED = [Solid(shape="sphere", center=(0.3, 0.2, -0.1), radius=0.6),
         Solid(shape="box", center=(1.5, 0.0, 0.5), size=(0.8, 0.5, 1.0), rotation=(10, 20, 30)),
         Solid(shape="capsule", center=(-1.2, 0.5, 0.3), radius=0.2, length=1.0,
               rotation=(0.0, 40.0, 10.0))]



class Probe:
    """vortex_velocity(p, dt_offset) on the GPU by transform feedback."""

    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        self.res = Resources(ctx)
        self.noise = NoiseBindings(ctx, on_build=self.res.record)
        # a standalone EGL context has no default framebuffer: draws need one bound
        self.fbo = self.res.framebuffer("probe", [self.res.texture("probe", (1, 1), 4)])

    def __call__(self, points: np.ndarray, dt_offset: float | np.ndarray = 0.0, *,
                 settings: vx.VortexSettings = S, t: float = 3.0, seed: int = SEED,
                 solids: list[Solid] | tuple = (), origin=(0.0, 0.0, 0.0)) -> np.ndarray:
        defines = {**LIBRARY_DEFINES, **vortex_program.vortex_defines(settings)}
        prog = self.res.program(vertex=PROBE, defines=defines, varyings=("out_velocity",),
                                search=(GLSL,))
        data = np.zeros((len(points), 4), dtype=np.float32)
        data[:, :3] = points
        data[:, 3] = dt_offset
        vbo = self.ctx.buffer(data.tobytes())
        out = self.ctx.buffer(reserve=len(points) * 12)
        vao = self.ctx.vertex_array(prog, [(vbo, "4f", "in_point")], skip_errors=True)
        try:
            vortex_program.bind_vortex(self.noise, prog, settings, t, seed, origin)
            occ = geo.occluder_uniforms(solids, origin)
            set_uniforms(prog, {k: np.asarray(v, dtype=np.float32)
                                if k in ("u_occluder_center", "u_occluder_axes",
                                         "u_occluder_params") else v for k, v in occ.items()})
            self.fbo.use()
            vao.transform(out, moderngl.POINTS, vertices=len(points))
            return np.frombuffer(out.read(), dtype=np.float32).reshape(-1, 3).astype(np.float64)
        finally:
            for obj in (vao, out, vbo):
                obj.release()

    def release(self) -> None:
        self.noise.release()
        self.res.release()


@pytest.fixture(scope="module")
def probe(gl):
    p = Probe(gl.ctx)
    yield p
    p.release()


def sent_time(t: float, settings: vx.VortexSettings = S) -> float:
    """The step time whose flow clock is exactly the float32 u_vortex_time the GPU gets."""
    clock = vortex_program.noise_params(settings, t, 0).time     # float32, as u_noise_time
    return clock / settings.speed


def twin(points: np.ndarray, t: float | np.ndarray = 3.0, *, settings: vx.VortexSettings = S,
         seed: int = SEED, solids=(), origin=(0.0, 0.0, 0.0)) -> np.ndarray:
    return twin_vortex.vortex_velocity(points, t, settings, seed, solids, origin)


def near_points(solids, n: int, lo: float, hi: float, box=(-1.6, 2.0), seed: int = 1
                ) -> np.ndarray:
    """n float32-exact points with lo < occluders_sdf < hi."""
    rng = np.random.default_rng(seed)
    found: list[np.ndarray] = []
    while sum(map(len, found)) < n:
        q = f32(rng.uniform(box[0], box[1], (50_000, 3)))
        d = geo.occluders_sdf(solids, q)
        found.append(q[(d > lo) & (d < hi)])
    return np.concatenate(found)[:n]


def surface_points(solid: Solid, n: int, seed: int = 2) -> np.ndarray:
    """n points exactly on a solid's surface (float64) and the outward normals there."""
    rng = np.random.default_rng(seed)
    a = geo.solid_arrays([solid])
    dirs = rng.normal(size=(n, 3))
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    k = a.params[0]
    if solid.shape == "sphere":
        local = k[0] * dirs
    elif solid.shape == "capsule":   # half on the cylinder, half on the end caps
        side = np.arange(n) % 2 == 0
        seg = np.zeros((n, 3))
        seg[side, 0] = rng.uniform(-k[0], k[0], side.sum())
        dirs[side, 0] = 0.0
        seg[~side, 0] = np.where(dirs[~side, 0] < 0.0, -k[0], k[0])
        dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
        local = seg + k[1] * dirs

    else:                 # box: a point on a face, away from edges by 1 mm
        axis = rng.integers(0, 3, n)
        local = rng.uniform(-1.0, 1.0, (n, 3)) * (k[:3] - 1e-3)
        sign = np.where(rng.uniform(size=n) < 0.5, -1.0, 1.0)
        local[np.arange(n), axis] = sign * k[axis]
    world = a.center[0] + local @ a.axes[0].T
    return world, geo.occluders_normal([solid], world)


def divergence_fd(points: np.ndarray, h: float, **kw) -> np.ndarray:
    """Central-difference divergence of the twin at points (h in metres)."""
    div = np.zeros(len(points))
    for j, e in enumerate(np.eye(3)):
        div += (twin(points + h * e, **kw)[:, j] - twin(points - h * e, **kw)[:, j]) / (2 * h)
    return div


# -- settings, defines, uniforms -----------------------------------------------------------------

def test_settings_keys_defaults_and_documentation() -> None:
    names = [f.name for f in spec_fields(vx.VortexSettings)]
    assert names == ["enabled", "scale", "amplitude", "speed", "octaves", "hash",
                     "ramp_distance", "grid", "bake_every"]
    for f in spec_fields(vx.VortexSettings):    # each doc reaches the reference, whole
        doc = f.metadata["spec"].doc
        assert doc and doc in reference_row("[particles.vortex]", f.name), f.name
    ctx = Context("scene.toml", Path("."), (Path("."),))
    got = validate_section(vx.VortexSettings, {"scale": 2, "octaves": 3}, ctx,
                           "particles.vortex")
    assert (got.scale, got.octaves, got.amplitude) == (2.0, 3, S.amplitude)
    for bad in ({"octaves": 5}, {"octaves": 0}, {"scale": 0.0}, {"ramp_distance": 0.0},
                {"amplitude": -1.0}, {"enabled": 1}, {"swirl": 1.0}, {"hash": 1},
                {"hash": 4}, {"bake_every": 0}, {"bake_every": 65}):
        with pytest.raises(SceneError):
            validate_section(vx.VortexSettings, bad, ctx, "particles.vortex")


def test_reference_documents_the_table() -> None:
    @dataclasses.dataclass(frozen=True)
    class Host:
        """A host section."""

        vortex: vx.VortexSettings = setting(  # noqa: RUF009 (a dataclasses.Field)
            None, Table(vx.VortexSettings, vx.VortexSettings()), "the field")

    text = markdown_reference([SectionDecl("particles", Host, optional=True)])
    assert "### `[particles.vortex]`" in text
    for name in ("enabled", "scale", "amplitude", "speed", "octaves", "ramp_distance"):
        assert f"| `{name}` |" in text


def test_defines_uniforms_and_finest_frequency() -> None:
    # the noise library's defines (its limits included: NOISE_MAX_OCTAVES, NOISE_MAX_COORD,
    # Python's)
    limits = {"NOISE_MAX_OCTAVES": MAX_OCTAVES, "NOISE_MAX_COORD": MAX_COORD}
    assert vortex_program.vortex_defines(S) == {"VORTEX": 1, "NOISE_HASH": 3, "NOISE_ORIGIN": 1,
                                                **limits, "VORTEX_MAX_OCTAVES": 4}
    off = dataclasses.replace(S, enabled=False)
    assert vortex_program.vortex_defines(off) == {"VORTEX": 0, "NOISE_HASH": 3, **limits,
                                                  "VORTEX_MAX_OCTAVES": 4}
    assert vortex_program.vortex_defines(dataclasses.replace(S, amplitude=0.0))["VORTEX"] == 0
    assert vx.finest_frequency(S) == 2.0 / S.scale
    assert vx.finest_frequency(off) == 0.0
    p = vortex_program.noise_params(S, 1e6, 2**32 + 5)
    assert p.seed == 5 and p.hash == 3
    assert p.time == float(np.float32(ref_flow.wrap_time(S.speed * 1e6)))
    assert 0.0 <= p.time < 256.0
    assert (p.octaves, p.lacunarity, p.weights[:5]) == (2.0, 2.0, (1.0, 0.5, 0.25, 0.125, 0.0))
    split = vx.noise_split(S, origin=(1e5, -3.3, 7.0))
    assert split.cells.dtype == np.int32 and split.cells.shape == (4, 3)
    assert np.all((split.fracs >= 0.0) & (split.fracs < 1.0))
    for k in range(4):                      # octave k: origin * f * 2^k, floor and remainder
        x = np.array([1e5, -3.3, 7.0]) * (vx.frequency(S) * 2.0 ** k)
        assert np.array_equal(split.cells[k], np.floor(x).astype(np.int64))
        assert np.array_equal(split.fracs[k], x - np.floor(x))
    u = vortex_program.vortex_uniforms(S)
    assert u == {"u_vortex_speed": S.speed, "u_vortex_frequency": vx.frequency(S),
                 "u_vortex_gain": S.amplitude * vx.VORTEX_GAIN, "u_vortex_ramp": S.ramp_distance}


def test_gain_makes_amplitude_the_rms_speed_of_one_octave() -> None:
    """Far from solids, octave 0 alone has RMS speed = amplitude within 1 % (2e5 twin samples
    at four clock times); octaves add a_k = amplitude / 2^k in quadrature."""
    one = dataclasses.replace(S, octaves=1, amplitude=1.0)
    rng = np.random.default_rng(SEED)
    speeds = []
    for t in (0.0, 10.3, 77.7, 200.0):
        pts = rng.uniform(-100.0, 100.0, (50_000, 3))
        speeds.append(np.sum(twin(pts, t, settings=one) ** 2, axis=1))
    rms = math.sqrt(np.mean(speeds))
    print(f"RMS speed of one octave: {rms:.4f} x amplitude")
    assert rms == pytest.approx(1.0, rel=0.01)
    two = dataclasses.replace(one, octaves=2)
    pts = rng.uniform(-100.0, 100.0, (100_000, 3))
    rms2 = math.sqrt(np.mean(np.sum(twin(pts, 5.0, settings=two) ** 2, axis=1)))
    assert rms2 == pytest.approx(math.sqrt(1.25), rel=0.02)


# -- GPU vs twin ---------------------------------------------------------------------------------

def test_gpu_matches_twin_without_solids(ctx, probe) -> None:
    rng = np.random.default_rng(SEED)
    pts = f32(rng.uniform(-3.0, 3.0, (20_000, 3)))
    for t, octaves in ((3.0, 2), (1234.5, 4), (0.0, 1)):
        s = dataclasses.replace(S, octaves=octaves)
        gpu = probe(pts, settings=s, t=t)
        ref = twin(pts, sent_time(t, s), settings=s)
        err = np.abs(gpu - ref).max()
        print(f"t {t}, {octaves} octaves: max |GPU - twin| {err:.2g} m/s, "
              f"max |v| {np.abs(ref).max():.2f}")
        assert err <= TOL_FAR
        assert np.abs(ref).max() > S.amplitude          # not comparing zeros


@pytest.mark.parametrize("solids", [SPHERE, BOX, MIXED], ids=["sphere", "box", "mixed"])
def test_gpu_matches_twin_near_solids(ctx, probe, solids) -> None:
    """Points within 0.3 m of the solids (most inside the ramp), and some inside them."""
    pts = np.concatenate([near_points(solids, 8000, 1e-3, 0.3), near_points(solids, 1000, -0.2,
                                                                             0.0, seed=3)])
    gpu = probe(pts, solids=solids)
    ref = twin(pts, sent_time(3.0), solids=solids)
    outside = geo.occluders_sdf(solids, pts) > 0
    err = np.abs(gpu - ref).max(axis=1) / (S.amplitude + np.linalg.norm(ref, axis=1))
    print(f"max |GPU - twin| / (A + |v|) {err[outside].max():.2g} outside, {err.max():.2g} "
          f"overall; max |v| {np.abs(ref).max():.2f} m/s")
    assert err[outside].max() <= TOL_NEAR
    # inside a solid only ties between box faces may differ; nearly all agree
    assert np.mean(err <= TOL_NEAR) > 0.999
    assert np.abs(ref).max() > 2.0 * S.amplitude        # the ramp's fast flow is compared


def test_disabled_field_is_zero_and_compiles_no_noise(ctx, probe) -> None:
    pts = f32(np.random.default_rng(SEED).uniform(-2.0, 2.0, (500, 3)))
    off = dataclasses.replace(S, enabled=False)
    assert np.all(probe(pts, settings=off, solids=SPHERE) == 0.0)
    assert np.all(twin(pts, settings=off, solids=SPHERE) == 0.0)
    defines = {**LIBRARY_DEFINES, **vortex_program.vortex_defines(off)}
    prog = probe.res.program(vertex=PROBE, defines=defines, varyings=("out_velocity",),
                             search=(GLSL,))
    assert not any(name.startswith(("u_vortex", "u_noise")) for name in prog)


# -- divergence ------------------------------------------------------------------------------

@pytest.mark.parametrize("solids", [(), SPHERE, PAIR], ids=["free", "sphere", "two-spheres"])
def test_twin_divergence_vanishes(solids) -> None:
    """max |div v| <= 1e-3 A / s by central differences, h = 1e-4 m (module docstring): away
    from solids, and within the ramp distance of a sphere and of two spheres 0.1 m apart
    (both ramps active in the gap)."""
    if solids:
        pts = near_points(solids, 4000, 5e-3, S.ramp_distance)
    else:
        pts = np.random.default_rng(SEED).uniform(-5.0, 5.0, (4000, 3))
    div = divergence_fd(pts, 1e-4, solids=solids)
    print(f"max |div| {np.abs(div).max() / A_S:.2g} A/s")
    assert np.abs(div).max() <= DIV_TOL * A_S


@pytest.mark.parametrize("solids", [BOX, CAPSULE], ids=["box", "capsule"])
def test_twin_divergence_vanishes_off_the_planes_where_the_sdf_is_only_c1(solids) -> None:
    """Box and capsule distances have Hessians that jump on planes (through the box's edges,
    at the capsule's segment ends): there the velocity's tangential part jumps (its normal
    part is continuous, so the field is divergence-free weakly), and a stencil straddling such
    a plane sees it. Off them (2h), the same bound as the sphere, with h = 1e-5 m at d >= 1 cm
    (next to an edge the curvature radius is d: module docstring)."""
    pts = near_points(solids, 6000, 1e-2, S.ramp_distance)
    a = geo.solid_arrays(solids)
    q = geo.to_local(a, 0, pts)
    k = a.params[0]
    h = 1e-5
    if solids[0].shape == "box":
        keep = np.all(np.abs(np.abs(q) - k[:3]) > 2 * h, axis=1)
    else:
        keep = np.abs(np.abs(q[:, 0]) - k[0]) > 2 * h
    pts = pts[keep][:4000]
    div = divergence_fd(pts, h, solids=solids)
    print(f"max |div| {np.abs(div).max() / A_S:.2g} A/s over {len(pts)} points")
    assert np.abs(div).max() <= DIV_TOL * A_S


def grid(centre, n: int, h: float) -> np.ndarray:
    ax = (np.arange(n) - n // 2) * h
    mesh = np.meshgrid(ax + centre[0], ax + centre[1], ax + centre[2], indexing="ij")
    return np.stack(mesh, axis=-1).reshape(-1, 3)


def grid_divergence(v: np.ndarray, n: int, h: float) -> np.ndarray:
    v = v.reshape(n, n, n, 3)
    return ((v[2:, 1:-1, 1:-1, 0] - v[:-2, 1:-1, 1:-1, 0])
            + (v[1:-1, 2:, 1:-1, 1] - v[1:-1, :-2, 1:-1, 1])
            + (v[1:-1, 1:-1, 2:, 2] - v[1:-1, 1:-1, :-2, 2])) / (2 * h)


def test_gpu_divergence_on_a_grid(ctx, probe) -> None:
    """The GPU field sampled on float32-exact 21^3 grids (h = 2^-11 m): away from solids and
    in the ramp of a sphere (d = 0.14-0.16 m) and of two spheres' gap, max |div| <= 1e-3 A/s."""
    h, n = 2.0**-11, 21

    worst = 0.0
    for centre, solids in (((2.0, 1.0, -1.0), ()), ((0.75, 0.0, 0.0), SPHERE),
                           ((0.0, 0.75, 0.0), SPHERE), ((0.625, 0.0, 0.0), PAIR)):
        pts = grid(centre, n, h)
        assert np.array_equal(f32(pts), pts)
        div = grid_divergence(probe(pts, solids=solids), n, h)
        worst = max(worst, np.abs(div).max() / A_S)
        print(f"grid at {centre}: max |div| {np.abs(div).max() / A_S:.2g} A/s")
    print(f"GPU max |div| {worst:.2g} A/s")
    assert worst <= DIV_TOL


# -- boundary condition ----------------------------------------------------------------------

@pytest.mark.parametrize("solid", [SPHERE[0], BOX[0], CAPSULE[0]], ids=["sphere", "box",
                                                                        "capsule"])
def test_no_flow_through_a_surface(ctx, probe, solid) -> None:
    """v . n on the surface: twin <= 1e-9 A, GPU <= 5e-5 m/s, while the tangential speed
    there is of the order of the amplitude (the flow goes around)."""
    pts, normals = surface_points(solid, 4000)
    v = twin(pts, solids=[solid])
    vn = np.abs(np.sum(v * normals, axis=1))
    tangential = np.linalg.norm(v - np.sum(v * normals, axis=1)[:, None] * normals, axis=1)
    print(f"{solid.shape}: twin max |v.n| {vn.max():.2g}, mean tangential "
          f"{tangential.mean():.3f} m/s")
    assert vn.max() <= 1e-9 * S.amplitude
    assert tangential.mean() > 0.3 * S.amplitude
    gpu = probe(f32(pts), solids=[solid])
    gn = np.abs(np.sum(gpu * normals, axis=1))
    print(f"{solid.shape}: GPU max |v.n| {gn.max():.2g} m/s")
    assert gn.max() <= TOL_FAR


def test_no_flow_through_either_of_two_close_spheres(ctx, probe) -> None:
    """Both surfaces of the pair (the gap included, where both ramps act) and a bounded
    velocity in the gap (the nearest-solid normal would jump on the midplane)."""
    a, b = surface_points(PAIR[0], 3000), surface_points(PAIR[1], 3000, seed=4)
    for pts, normals in (a, b):
        v = twin(pts, solids=PAIR)
        assert np.abs(np.sum(v * normals, axis=1)).max() <= 1e-9 * S.amplitude
        g = probe(f32(pts), solids=PAIR)
        assert np.abs(np.sum(g * normals, axis=1)).max() <= TOL_FAR
    gap = grid((0.65, 0.0, 0.0), 9, 0.01)
    speed = np.linalg.norm(twin(gap, solids=PAIR), axis=1)
    free = np.linalg.norm(twin(gap, solids=()), axis=1)
    print(f"gap: max speed {speed.max():.3f} m/s (free field {free.max():.3f})")
    assert speed.max() <= 10.0 * S.amplitude


# -- time ----------------------------------------------------------------------------------------

def test_time_continuity_and_the_clock_rate_bound(ctx, probe) -> None:
    """|v(p, t + dt) - v(p, t)| <= dt * speed * FLOW_MAX_RATE * 2 FLOW3_LIPSCHITZ * sum a_k
    per component (rotating gradients: d/dclock of grad flow3 is bounded like grad flow3,
    times the fastest rate), linear in small dt, and the GPU's dt_offset matches the twin."""
    pts = f32(np.random.default_rng(SEED).uniform(-3.0, 3.0, (20_000, 3)))
    a_sum = S.amplitude * vx.VORTEX_GAIN * sum(0.5**k for k in range(S.octaves))
    bound = S.speed * ref_flow.FLOW_MAX_RATE * 2.0 * ref_flow.FLOW3_LIPSCHITZ * a_sum
    t0 = sent_time(3.0)
    base = twin(pts, t0)
    steps = {}
    for dt in (1e-3, 2e-3, 1.0 / 30.0):
        moved = np.abs(twin(pts, t0 + dt) - base)
        assert moved.max() <= bound * dt + 1e-12, dt
        steps[dt] = moved.mean()
    assert steps[2e-3] / steps[1e-3] == pytest.approx(2.0, rel=0.05)
    assert steps[1.0 / 30.0] > 1e-3 * S.amplitude
    for dt in (1e-3, 0.05):
        gpu = probe(pts, dt)
        assert np.abs(gpu - twin(pts, t0 + dt)).max() <= TOL_FAR
    small = np.abs(probe(pts, 1e-4) - probe(pts, 0.0))
    assert small.max() <= bound * 1e-4 + 2 * TOL_FAR


def test_a_million_seconds_still_animates(ctx, probe) -> None:
    """Consecutive 1/30 s steps differ as much at t = 1e6 s as at t = 0 (the clock is wrapped
    in float64 before float32), and the GPU there matches the twin at the true time."""
    pts = f32(np.random.default_rng(SEED).uniform(-3.0, 3.0, (20_000, 3)))
    dt = 1.0 / 30.0
    moved = {}
    for t in (0.0, 1e6):
        a, b = probe(pts, t=t), probe(pts, t=t + dt)
        moved[t] = np.abs(b - a).mean()
        assert np.abs(a - twin(pts, t)).max() <= 2 * TOL_FAR
    print(f"mean |dv| per step: {moved[0.0]:.3g} at t = 0, {moved[1e6]:.3g} at t = 1e6 s")
    assert 0.7 <= moved[1e6] / moved[0.0] <= 1.4
    # raw float32 seconds would step by 0.0625 s there, not by the frame's 1/30 s
    assert float(np.float32(1e6 + dt)) - 1e6 == 0.0625


def test_clock_wraps_exactly_and_speed_scales_it() -> None:
    pts = np.random.default_rng(SEED).uniform(-3.0, 3.0, (5000, 3))
    for t in (1.75, 100.5):
        assert np.array_equal(twin(pts, t + 256.0), twin(pts, t))
    fast = dataclasses.replace(S, speed=2.0)
    assert np.array_equal(twin(pts, 1.5, settings=fast), twin(pts, 3.0))
    frozen = dataclasses.replace(S, speed=0.0)
    assert np.array_equal(twin(pts, 0.0, settings=frozen), twin(pts, 1e5, settings=frozen))


# -- world anchoring, seed -------------------------------------------------------------------

def test_field_is_fixed_in_the_world(ctx, probe) -> None:
    """Origin O: the twin at p equals the twin with origin 0 at O + p (solids in world
    coordinates), and the GPU with a far origin (1e5 m; uniforms split in float64) matches."""
    rng = np.random.default_rng(SEED)
    origin = np.array([1.0e5 + 0.3, -2.5e3, 777.25])
    local = f32(rng.uniform(-2.0, 2.0, (5000, 3)))
    solids = [Solid(shape="sphere", center=tuple(origin + np.array([0.2, 0.0, 0.0])), radius=0.5)]
    here = twin(local, origin=origin, solids=solids)
    world = twin(local + origin, solids=solids)
    assert np.abs(here - world).max() <= 1e-6
    gpu = probe(local, origin=origin, solids=solids)
    outside = geo.occluders_sdf(solids, local + origin) > 0
    ref = twin(local, sent_time(3.0), origin=origin, solids=solids)
    err = np.abs(gpu - ref).max(axis=1) / (S.amplitude + np.linalg.norm(ref, axis=1))
    assert err[outside].max() <= TOL_NEAR


def test_seed_changes_the_field() -> None:
    pts = np.random.default_rng(SEED).uniform(-5.0, 5.0, (20_000, 3))
    a, b = twin(pts, seed=1), twin(pts, seed=2)
    assert abs(np.corrcoef(a[:, 0], b[:, 0])[0, 1]) < 0.05
    assert np.array_equal(a, twin(pts, seed=1))


def reference_row(title: str, key: str) -> str:
    """The generated scene reference's row for ``key`` under the heading ``title``."""
    text = reference_markdown().split(f"### `{title}`", 1)[1].split("\n### ", 1)[0]
    return next(line for line in text.splitlines() if line.startswith(f"| `{key}` |"))


def test_hash_2_matches_its_twin_and_repeats_every_289_cells(ctx, probe) -> None:
    """``hash = 2`` (mod 289): the GPU matches the twin, the field differs from pcg's, and an
    origin moved by 289 lattice cells of octave 0 (on each axis, x 2^k for octave k: whole
    periods) gives the same field on the GPU; float64 twin within 1e-9 m/s."""
    rng = np.random.default_rng(SEED)
    pts = f32(rng.uniform(-3.0, 3.0, (5000, 3)))
    s2 = dataclasses.replace(S, hash=2, octaves=2)
    gpu = probe(pts, settings=s2, t=3.0)
    ref = twin(pts, sent_time(3.0, s2), settings=s2)
    assert np.abs(gpu - ref).max() <= TOL_FAR
    pcg = twin(pts, sent_time(3.0, s2), settings=dataclasses.replace(s2, hash=3))
    assert np.abs(pcg - ref).max() > S.amplitude
    period = 289.0 * s2.scale * np.array([3.0, -5.0, 7.0])      # 2.2e2..5.1e2 m: whole cells
    far = twin(pts, sent_time(3.0, s2), settings=s2, origin=period)
    assert np.abs(far - ref).max() <= 1e-9
    gpu_far = probe(pts, settings=s2, t=3.0, origin=period)
    assert np.abs(gpu_far - gpu).max() <= TOL_FAR
