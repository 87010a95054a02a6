"""The float64 twin of one particle step (``glsl/particles/step.vert``), vectorised in numpy.

:func:`step` takes the structured pool :meth:`ParticleSimulation.state` returns (``pos_age``,
``vel_life``, ``gen``) and does what the vertex shader does to every particle:

1. the PCG chain of ``glsl/particles/random.glsl`` (:func:`pcg`, :func:`random_bits`) in
   numpy uint32 arithmetic (wrap-around), bit-exact;
2. ageing by the clamped step, the unborn / born-this-step / dead / NaN-Inf rules and the
   spawn positions per emitter shape (:func:`spawn_positions`);
3. the substep count ``n = clamp(ceil(|u(x, t0)| T / cfl_length), 1, max_substeps)``, explicit
   Euler, midpoint RK2 or classic RK4 through ``field(points, dt_offset)``, the push-out of the
   solids after every substep (the float64 SDF and normal of
   :mod:`noisefx.passes.solids`), and the velocity output ``(x - start) / T``;
4. the counters (NaN/Inf respawns, the largest substep count, the substeps beyond the first
   summed over the particles: the shader counts only particles that substep).

Positions, velocities and the field are float64; the decisions the shader takes in float32
(``age = age + dt``, ``age >= life``, ``mod(age, life)``, the disk's basis branch, the substep
count from the float32 speed) are taken on the same float32 values, so the branches agree with
the GPU's except where a float32 rounding of the field itself decides them (the substep count
at an exact integer boundary).

The field is a callable ``field(points (N, 3), dt_offset (N,) or float) -> (N, 3)`` in
simulation coordinates (metres from the pass's origin), ``dt_offset`` seconds after the step's
start; :func:`scene_field` builds the exact one (drift + the vortex twin
:func:`noisefx.effects.particles.vortex.vortex_velocity` + the grid fluid sampled from its velocity
texture when one is given), :func:`simulation_field` the one a
:class:`~noisefx.effects.particles.particles.ParticleSimulation` steps with, also when it bakes
vortex + fluid on a grid (``[particles.vortex] grid``: the baked texture read back, sampled
as GL LINEAR with clamp-to-edge, frozen over the step).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from noisefx.effects.particles.limits import INTEGRATORS, SHAPES, SKIN, STATE_DTYPE
from noisefx.effects.particles.limits import MAX_SUBSTEPS as MAX_LOOP
from noisefx.passes import solids as geometry

Field = Callable[[np.ndarray, Any], np.ndarray]

__all__ = ["INTEGRATORS", "MAX_LOOP", "SHAPES", "SKIN", "STATE_DTYPE"]
TWO_PI = float(np.float32(6.28318530718))            # the shader's float32 constant
_U32 = np.uint32


# -- random numbers (random.glsl) ---------------------------------------------------------------

def pcg(v: Any) -> np.ndarray:
    """``particles_pcg``: one PCG step with the RXS-M-XS output, uint32 in, uint32 out."""
    with np.errstate(over="ignore"):
        state = np.asarray(v, dtype=_U32) * _U32(747796405) + _U32(2891336453)
        word = ((state >> ((state >> _U32(28)) + _U32(4))) ^ state) * _U32(277803737)
    return (word >> _U32(22)) ^ word


def random_bits(seed: Any, index: Any, generation: Any, stream: Any) -> np.ndarray:
    """The 32-bit hash ``particles_random`` draws from: pcg(seed ^ pcg(index ^ pcg(gen ^
    pcg(stream)))) (uint32, broadcast over the arguments)."""
    u = lambda x: np.asarray(x, dtype=np.uint64).astype(_U32)  # noqa: E731 (mod 2^32)
    return pcg(u(seed) ^ pcg(u(index) ^ pcg(u(generation) ^ pcg(u(stream)))))


def particles_random(seed: Any, index: Any, generation: Any, stream: Any) -> np.ndarray:
    """``particles_random``: the hash's top 24 bits / 2^24, in [0, 1) (exact in float32)."""
    return (random_bits(seed, index, generation, stream) >> _U32(8)).astype(np.float64) \
        / 16777216.0


# -- the step's parameters (the uniforms ParticleSimulation sets) --------------------------------

@dataclass(frozen=True)
class StepParams:
    """Everything one step reads besides the state and the field: the step's uniforms."""

    dt: float                       # u_dt: the host's step clamped to max_dt (float32)
    seed: int                       # u_seed
    integrator: str                 # euler, rk2, rk4
    max_substeps: int
    cfl_length: float               # metres; 0: no substeps
    first: np.ndarray               # (k,) first particle of each emitter
    shape: np.ndarray               # (k,) 0 point, 1 disk, 2 sphere
    center: np.ndarray              # (k, 3) simulation coordinates (float32 values)
    normal: np.ndarray              # (k, 3) (float32 values)
    radius: np.ndarray              # (k,) (float32 values)
    solids: geometry.SolidArrays | None = None    # in simulation coordinates

    @classmethod
    def of(cls, settings: Any, dt: float, seed: int, solids: Sequence[Any] = (),
           cfl_length: float | None = None) -> StepParams:
        """The parameters of a pass with ``settings`` (:class:`ParticlesSettings`) stepping by
        ``dt`` (clamped here to ``max_dt``) with seed ``seed``, as
        :meth:`ParticleSimulation._static_uniforms` / ``step`` set them. ``cfl_length``:
        :meth:`ParticleSimulation.cfl_length` (default: ``cfl`` / the vortex's finest
        frequency, without a fluid)."""
        from noisefx.effects.particles.particles import EmitterLayout

        origin = np.asarray(settings.origin, dtype=np.float64)
        lay = EmitterLayout.of(settings)
        if cfl_length is None:
            from noisefx.effects.particles.vortex import finest_frequency

            f = finest_frequency(settings.vortex)
            cfl_length = settings.cfl / f if f > 0 else 0.0
        f32 = lambda x: np.asarray(x, dtype=np.float32).astype(np.float64)  # noqa: E731
        em = settings.emitters
        return cls(
            dt=float(np.float32(min(float(dt), settings.max_dt))),
            seed=int(seed) & 0xFFFFFFFF,
            integrator=settings.integrator,
            max_substeps=int(settings.max_substeps),
            cfl_length=float(np.float32(cfl_length)),
            first=np.array(lay.first, dtype=np.int64),
            shape=np.array([SHAPES[e.shape] for e in em], dtype=np.int64),
            center=f32([np.asarray(e.center, dtype=np.float64) - origin for e in em]),
            normal=f32([np.asarray(e.normal, float) / np.linalg.norm(e.normal) for e in em]),
            radius=f32([e.radius for e in em]),
            solids=relative_solids(solids, origin))

    @classmethod
    def of_simulation(cls, sim: Any, dt: float) -> StepParams:
        """The parameters a :class:`ParticleSimulation` steps with (its seed after reset)."""
        return cls.of(sim.settings, dt, sim.seed, sim.solids, sim.cfl_length())

    def with_dt(self, dt: float) -> StepParams:
        return dataclasses.replace(self, dt=float(np.float32(dt)))


def relative_solids(solids: Sequence[Any] | geometry.SolidArrays, origin: Any
                    ) -> geometry.SolidArrays | None:
    """The solids with their centres relative to ``origin`` (simulation coordinates, as
    ``occluder_uniforms(solids, origin)`` gives the shader), None without any."""
    a = solids if isinstance(solids, geometry.SolidArrays) else geometry.solid_arrays(solids)
    if not len(a):
        return None
    return dataclasses.replace(a, center=a.center - np.asarray(origin, dtype=np.float64))


def emitter_of(index: np.ndarray, first: np.ndarray) -> np.ndarray:
    """``particle_emitter``: the last emitter whose first index is <= the particle's."""
    k = np.zeros(index.shape, dtype=np.int64)
    for e in range(1, len(first)):
        k = np.where(index >= first[e], e, k)
    return k


def spawn_positions(p: StepParams, k: np.ndarray, index: np.ndarray, gen: np.ndarray
                    ) -> np.ndarray:
    """``spawn_position``: where particle ``index`` of emitter ``k`` is born in generation
    ``gen`` (float64 (N, 3)): a point, uniform over a disk's area, or over a ball's volume."""
    a, b, c = (particles_random(p.seed, index, gen, s) for s in range(3))
    centre, r, shape = p.center[k], p.radius[k][:, None], p.shape[k]
    out = centre.copy()
    disk = shape == 1
    if disk.any():
        n = p.normal[k[disk]]
        first = np.abs(n[:, 1].astype(np.float32)) < np.float32(0.9)
        t = np.where(first[:, None], np.cross(n, [0.0, 1.0, 0.0]), np.cross(n, [1.0, 0.0, 0.0]))
        t /= np.linalg.norm(t, axis=1, keepdims=True)
        s = np.cross(n, t)
        phi = TWO_PI * a[disk]
        rho = r[disk] * np.sqrt(b[disk])[:, None]
        out[disk] = centre[disk] + rho * (np.cos(phi)[:, None] * t + np.sin(phi)[:, None] * s)
    ball = shape == 2
    if ball.any():
        z = 2.0 * a[ball] - 1.0
        phi = TWO_PI * b[ball]
        ring = np.sqrt(np.maximum(1.0 - z * z, 0.0))
        d = np.stack([ring * np.cos(phi), ring * np.sin(phi), z], axis=1)
        out[ball] = centre[ball] + r[ball] * np.cbrt(c[ball])[:, None] * d
    return out


# -- the integrators and the solids -------------------------------------------------------------

def substep(field: Field, x: np.ndarray, t: np.ndarray, h: np.ndarray, k1: np.ndarray,
            integrator: str) -> np.ndarray:
    """``advance``: one substep of length ``h`` from ``x`` at offset ``t``, ``k1`` = the field
    there (already evaluated)."""
    hh = h[:, None]
    if integrator == "euler":
        return x + hh * k1
    k2 = field(x + 0.5 * hh * k1, t + 0.5 * h)
    if integrator == "rk2":
        return x + hh * k2
    k3 = field(x + 0.5 * hh * k2, t + 0.5 * h)
    k4 = field(x + hh * k3, t + h)
    return x + (hh / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def collide(solids: geometry.SolidArrays | None, x: np.ndarray) -> np.ndarray:
    """``collide``: points inside a solid (SDF < 0) pushed out along the gradient to the
    surface + SKIN. (The shader also removes the inward part of the old velocity, which the
    step then overwrites with the displacement / time: no effect on the output.)"""
    if solids is None:
        return x
    d = geometry.occluders_sdf(solids, x)
    inside = d < 0.0
    if not inside.any():
        return x
    out = x.copy()
    n = geometry.occluders_normal(solids, x[inside])
    out[inside] = x[inside] - (d[inside] - SKIN)[:, None] * n
    return out


def substep_counts(speed: np.ndarray, lived: np.ndarray, p: StepParams) -> np.ndarray:
    """n = clamp(ceil(speed * lived / cfl_length), 1, max_substeps) in float32 (1 without a
    CFL length); a NaN speed gives max_substeps (what llvmpipe's clamp of NaN does is
    undefined in GLSL; the loop's bound keeps it finite either way)."""
    if p.cfl_length <= 0.0:
        return np.ones(speed.shape, dtype=np.int64)
    with np.errstate(over="ignore", invalid="ignore"):
        want = np.ceil(speed.astype(np.float32) * lived.astype(np.float32)
                       / np.float32(p.cfl_length))
    want = np.where(np.isnan(want), p.max_substeps, want)
    return np.clip(want, 1.0, float(p.max_substeps)).astype(np.int64)


def advect(field: Field, x: np.ndarray, t: np.ndarray, lived: np.ndarray, p: StepParams
           ) -> tuple[np.ndarray, np.ndarray]:
    """Step 2-3 for particles that live ``lived`` > 0 seconds of this step from offset ``t``:
    (the end points, the substep counts)."""
    k1 = field(x, t)
    n = substep_counts(np.linalg.norm(k1, axis=1), lived, p)
    h = lived / n
    x = x.copy()
    for s in range(min(int(n.max(initial=0)), MAX_LOOP)):
        act = s < n
        if not act.any():
            break
        ts = t[act] + s * h[act]
        k = k1[act] if s == 0 else field(x[act], ts)
        x[act] = collide(p.solids, substep(field, x[act], ts, h[act], k, p.integrator))
    return x, n


def _finite(v: np.ndarray) -> np.ndarray:
    """finite3 of the float32 values the shader would hold (float64 beyond float32 -> inf)."""
    with np.errstate(over="ignore"):
        return np.isfinite(v.astype(np.float32)).all(axis=1)


# -- one step ----------------------------------------------------------------------------------

@dataclass
class StepResult:
    """What :func:`step` returns: the new pool (float32, as the GPU stores it), the float64
    positions and velocities before that rounding, and the counters of this step."""

    state: np.ndarray
    x: np.ndarray
    v: np.ndarray
    nan_respawns: int
    max_substeps: int              # as the pass reports it: at least 1
    substeps: int                  # all substeps taken
    extra_substeps: int            # beyond the first, summed (the shader's counter)
    substep_counts: np.ndarray     # per particle (0: not advanced)


def step(state: np.ndarray, p: StepParams, field: Field,
         x64: np.ndarray | None = None) -> StepResult:
    """One step of every particle of ``state`` (a :data:`STATE_DTYPE` array). ``x64``: float64
    positions to continue from instead of the stored float32 ones (float64 runs of many
    steps: the reference of the convergence study)."""
    n_all = len(state)
    index = np.arange(n_all, dtype=np.int64)
    k = emitter_of(index, p.first)
    pa, vl = state["pos_age"], state["vel_life"]
    x = pa[:, :3].astype(np.float64) if x64 is None else np.array(x64, dtype=np.float64)
    v = vl[:, :3].astype(np.float64)
    life = vl[:, 3].astype(np.float32)
    w = pa[:, 3].astype(np.float32)
    dt32 = np.float32(p.dt)
    with np.errstate(invalid="ignore", over="ignore"):
        age = w + dt32
    gen = state["gen"].astype(_U32)
    born_now = (w < 0) & (age >= 0)
    bad = ~(np.isfinite(pa[:, :3]).all(axis=1) & np.isfinite(vl[:, :3]).all(axis=1)) \
        | ~np.isfinite(age)
    with np.errstate(invalid="ignore"):
        dead = ~bad & (age >= life)
    born = ~bad & ~dead & born_now
    renew = bad | dead | born
    gen_in = gen
    with np.errstate(over="ignore"):
        gen = np.where(renew, gen + _U32(1), gen).astype(_U32)
        gen_next = (gen_in + _U32(1)).astype(_U32)   # the step's one spawn generation
    age = np.where(bad, np.float32(0.0), age)
    if dead.any():
        a, lf = age[dead], life[dead]
        with np.errstate(invalid="ignore", divide="ignore"):
            m = (a - lf * np.floor(a / lf)).astype(np.float32)     # GLSL mod
        age[dead] = np.where(lf > 0, m, np.float32(0.0))
    fresh = renew
    if fresh.any():
        x[fresh] = spawn_positions(p, k[fresh], index[fresh], gen_next[fresh])
        v[fresh] = 0.0
    counts = np.zeros(n_all, dtype=np.int64)
    nan = int(bad.sum())
    with np.errstate(invalid="ignore"):
        lived = np.minimum(dt32, age)
        move = (age >= 0) & (lived > 0)
    if move.any():
        lv = lived[move].astype(np.float64)
        t = (dt32 - lived[move]).astype(np.float64)
        start = x[move]
        end, counts[move] = advect(field, start, t, lv, p)
        with np.errstate(invalid="ignore", over="ignore"):
            vel = (end - start) / lv[:, None]
        x[move], v[move] = end, vel
        broke = np.zeros(n_all, dtype=bool)
        broke[move] = ~(_finite(end) & _finite(vel))
        if broke.any():
            nan += int(broke.sum())
            gen = np.where(broke, gen_next, gen).astype(_U32)     # gen + 1 once per step
            age = np.where(broke, np.float32(0.0), age)
            x[broke] = spawn_positions(p, k[broke], index[broke], gen_next[broke])
            v[broke] = 0.0
    out = np.zeros(n_all, dtype=STATE_DTYPE)
    with np.errstate(over="ignore", invalid="ignore"):
        out["pos_age"][:, :3] = x
        out["pos_age"][:, 3] = age
        out["vel_life"][:, :3] = v
    out["vel_life"][:, 3] = vl[:, 3]
    out["gen"] = gen
    return StepResult(out, x, v, nan, int(counts.max(initial=1)), int(counts.sum()),
                      int(np.maximum(counts - 1, 0).sum()), counts)


# -- the scene's field ---------------------------------------------------------------------------

def scene_field(settings: Any, time: float, seed: int, solids: Sequence[Any] = (),
                fluid: Callable[[np.ndarray], np.ndarray] | None = None,
                vortex: bool = True) -> Field:
    """The field the pass advects by in the step starting at scene time ``time``: ``drift``
    + the vortex twin at ``time + dt_offset`` + ``fluid(points)`` (a sampler of the grid's
    velocity, frozen over the step; :func:`fluid_sampler`) when given. ``vortex`` False leaves
    the vortex out (tests of the step's own logic)."""
    from noisefx.effects.particles.vortex import vortex_velocity

    drift = np.asarray(settings.drift, dtype=np.float64)
    origin = np.asarray(settings.origin, dtype=np.float64)

    def field(points: np.ndarray, dt_offset: Any) -> np.ndarray:
        pts = np.asarray(points, dtype=np.float64)
        u = np.broadcast_to(drift, pts.shape).copy()
        if vortex and len(pts):
            off = np.broadcast_to(np.asarray(dt_offset, dtype=np.float64), pts.shape[:1])
            u += vortex_velocity(pts, time + off, settings.vortex, seed, solids, origin)
        if fluid is not None and len(pts):
            u += fluid(pts)
        return u

    return field


def simulation_field(sim: Any, time: float) -> Field:
    """The field ``sim`` (a :class:`ParticleSimulation`) advects by in the step starting at
    scene time ``time``, read after that step: with a baked grid, drift + the grid (read back);
    otherwise the exact field with the grid fluid's texture (read back) if it has one."""
    if getattr(sim, "bake", None) is not None:
        drift = np.asarray(sim.settings.drift, dtype=np.float64)
        grid = BakedSampler.of(sim.bake)

        def baked(points: np.ndarray, dt_offset: Any) -> np.ndarray:
            return drift + grid(points)
        return baked
    fluid = FluidSampler.of(sim.fluid) if sim.fluid is not None else None
    return scene_field(sim.settings, time, sim.seed, sim.solids, fluid=fluid)


@dataclass(frozen=True)
class BakedSampler:
    """``particles_field`` with VORTEX_BAKED (``glsl/particles/field.glsl``) minus the drift:
    the baked grid (z, y, x, 3) at uvw = (p - lo) / (hi - lo), GL LINEAR between texel centres
    = cell centres, clamped to the edge texels beyond the box."""

    values: np.ndarray         # (nz, ny, nx, 3)
    lo: np.ndarray
    hi: np.ndarray

    @classmethod
    def of(cls, bake: Any) -> BakedSampler:
        """From a :class:`~noisefx.effects.particles.vortex_bake.VortexBake` (reads it back)."""
        f32 = lambda x: np.asarray(x, dtype=np.float32).astype(np.float64)  # noqa: E731
        return cls(bake.values().astype(np.float64), f32(bake.lo), f32(bake.hi))

    def __call__(self, points: np.ndarray) -> np.ndarray:
        uvw = (np.asarray(points, dtype=np.float64) - self.lo) / (self.hi - self.lo)
        size = np.array(self.values.shape[2::-1], dtype=np.float64)       # (nx, ny, nz)
        return trilinear(self.values, uvw * size)


def bake_centres(cells: Sequence[int], lo: Any, hi: Any) -> np.ndarray:
    """Simulation coordinates of the baked grid's cell centres, (nz * ny * nx, 3) in the
    texture's order (x fastest): ``lo + (c + 1/2) / cells (hi - lo)``."""
    nx, ny, nz = (int(c) for c in cells)
    k, j, i = np.meshgrid(np.arange(nz), np.arange(ny), np.arange(nx), indexing="ij")
    c = np.stack([i, j, k], axis=-1).reshape(-1, 3) + 0.5
    lo, hi = np.asarray(lo, dtype=np.float64), np.asarray(hi, dtype=np.float64)
    return lo + c / np.asarray([nx, ny, nz], dtype=np.float64) * (hi - lo)


def bake(settings: Any, time: float, seed: int, solids: Sequence[Any] = (),
         fluid: Callable[[np.ndarray], np.ndarray] | None = None) -> BakedSampler:
    """The twin of ``glsl/particles/vortex_bake.comp``: the exact vortex (+ ``fluid``) at the
    cell centres of ``settings.vortex.grid`` over the fluid box at the step's start."""
    s = settings
    centres = bake_centres(s.vortex.grid, s.fluid.lo, s.fluid.hi)
    exact = scene_field(dataclasses.replace(s, drift=(0.0, 0.0, 0.0)), time, seed, solids,
                        fluid=fluid)
    nx, ny, nz = s.vortex.grid
    return BakedSampler(exact(centres, 0.0).reshape(nz, ny, nx, 3),
                        np.asarray(s.fluid.lo, dtype=np.float64),
                        np.asarray(s.fluid.hi, dtype=np.float64))


def trilinear(texture: np.ndarray, coords: np.ndarray) -> np.ndarray:
    """GL ``LINEAR`` filtering of a 3D texture with CLAMP_TO_EDGE: ``texture`` (D, H, W, C)
    (z, y, x as GL stores it), ``coords`` (N, 3) texel-space positions (x, y, z), texel (i, j,
    k)'s centre at (i + 0.5, j + 0.5, k + 0.5); float64 weights."""
    tex = np.asarray(texture, dtype=np.float64)
    top = np.array(tex.shape[2::-1], dtype=np.int64) - 1                    # (W, H, D) - 1
    g = np.asarray(coords, dtype=np.float64) - 0.5
    i0 = np.floor(g).astype(np.int64)
    f = g - i0
    out = np.zeros((len(g), tex.shape[3]))
    for corner in range(8):
        d = np.array([corner & 1, (corner >> 1) & 1, (corner >> 2) & 1])
        i = np.clip(i0 + d, 0, top)
        w = np.prod(np.where(d == 1, f, 1.0 - f), axis=1)
        out += w[:, None] * tex[i[:, 2], i[:, 1], i[:, 0]]
    return out


@dataclass(frozen=True)
class FluidSampler:
    """``fluid_velocity`` of ``glsl/particles/fluid_sample.glsl`` on a copy of the grid's
    state texture: each component trilinear between its own staggered faces, clamped at its
    array's ends (GL LINEAR filtering with the shader's clamp;
    :func:`noisefx.effects.particles.fluid_reference.velocity`), 0 outside the box."""

    fields: Any                # fluid_reference.Fields of the state texture (float64)
    lo: np.ndarray             # (3,) the uniforms' float32 values
    inv_h: np.ndarray
    cells: np.ndarray          # (3,) float

    @classmethod
    def of(cls, grid: Any) -> FluidSampler:
        """From a :class:`~noisefx.effects.particles.fluid.FluidGrid` (reads its texture back)."""
        from noisefx.effects.particles import fluid_reference

        u = grid.uniforms()
        f32 = lambda x: np.asarray(x, dtype=np.float32).astype(np.float64)  # noqa: E731
        return cls(fluid_reference.from_state(grid.state_array()), f32(u["u_fluid_lo"]),
                   f32(u["u_fluid_inv_h"]), f32(u["u_fluid_cells"]))

    def __call__(self, points: np.ndarray) -> np.ndarray:
        from noisefx.effects.particles import fluid_reference

        g = (np.asarray(points, dtype=np.float64) - self.lo) * self.inv_h
        inside = np.all((g >= 0.0) & (g <= self.cells), axis=1)
        out = np.zeros_like(g)
        if inside.any():
            out[inside] = fluid_reference.velocity(self.fields, g[inside])
        return out
