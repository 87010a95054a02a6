"""The float64 twin of one particle step (``glsl/particles/step.glsl``, which ``step.vert`` and
``step.comp`` run), vectorised in numpy.

:func:`step` takes the structured pool :meth:`ParticleSimulation.state` returns (``pos_age``,
``vel_life``, ``gen``: :data:`~noisefx.effects.particles.limits.STATE_DTYPE`) and the step's
:class:`~noisefx.effects.particles.params.StepParams`, and does what the vertex shader does to
every particle:

1. ageing by the clamped step, the unborn / born-this-step / dead / NaN-Inf rules (a NaN/Inf
   position, velocity, age or lifetime; a NaN/Inf lifetime becomes the emitter's again) and
   the spawn positions per emitter shape (:func:`spawn_positions`, from the PCG twin
   :mod:`noisefx.effects.particles.twin.random`);
2. the substep count ``n = clamp(ceil(|u(x, t0)| T / cfl_length), 1, max_substeps)`` (a
   NaN or infinite speed: ``max_substeps``), explicit
   Euler, midpoint RK2 or classic RK4 through ``field(points, dt_offset)``
   (:mod:`noisefx.effects.particles.twin.field`), the push-out of the solids after every substep
   (the float64 SDF and normal of :mod:`noisefx.passes.solids`), and the velocity output
   ``(x - start) / T``;
3. the counters (NaN/Inf respawns, the largest substep count, the substeps beyond the first
   summed over the particles: the shader counts only particles that substep).

Positions, velocities and the field are float64; the decisions the shader takes in float32
(``age = age + dt``, ``age >= life``, ``mod(age, life)``, the disk's basis branch, the substep
count from the float32 speed) are taken on the same float32 values, so the branches agree with
the GPU's except where a float32 rounding of the field itself decides them (the substep count
at an exact integer boundary).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from noisefx.effects.particles.emitters import emitter_of
from noisefx.effects.particles.limits import MAX_SUBSTEPS, SHAPES, SKIN, STATE_DTYPE
from noisefx.effects.particles.params import StepParams
from noisefx.effects.particles.twin.field import Field
from noisefx.effects.particles.twin.random import particles_random
from noisefx.passes import solids as geometry
from noisefx.passes.ground import GroundMap

TWO_PI = float(np.float32(6.28318530718))            # the shader's float32 constant
DISK, SPHERE = SHAPES["disk"], SHAPES["sphere"]
_U32 = np.uint32


def spawn_positions(p: StepParams, k: np.ndarray, index: np.ndarray, gen: np.ndarray
                    ) -> np.ndarray:
    """``spawn_position``: where particle ``index`` of emitter ``k`` is born in generation
    ``gen`` (float64 (N, 3)): a point, uniform over a disk's area, or over a ball's volume."""
    a, b, c = (particles_random(p.seed, index, gen, s) for s in range(3))
    centre, r, shape = p.center[k], p.radius[k][:, None], p.shape[k]
    out = centre.copy()
    disk = shape == DISK
    if disk.any():
        n = p.normal[k[disk]]
        first = np.abs(n[:, 1].astype(np.float32)) < np.float32(0.9)
        t = np.where(first[:, None], np.cross(n, [0.0, 1.0, 0.0]), np.cross(n, [1.0, 0.0, 0.0]))
        t /= np.linalg.norm(t, axis=1, keepdims=True)
        s = np.cross(n, t)
        phi = TWO_PI * a[disk]
        rho = r[disk] * np.sqrt(b[disk])[:, None]
        out[disk] = centre[disk] + rho * (np.cos(phi)[:, None] * t + np.sin(phi)[:, None] * s)
    ball = shape == SPHERE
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


def collide(solids: geometry.SolidArrays | None, x: np.ndarray,
            ground: GroundMap | None = None) -> np.ndarray:
    """``collide``: points inside a solid (SDF < 0) pushed out along the gradient to the
    surface + SKIN; then points below the ground (its bilinear bake) pushed out along its
    normal by the distance to its tangent plane + SKIN, and lifted onto it if still below at
    the new (x, z). (The shader also removes the inward
    part of the old velocity, which the step then overwrites with the displacement / time: no
    effect on the output.)"""
    out = x
    if solids is not None:
        d = geometry.occluders_sdf(solids, x)
        inside = d < 0.0
        if inside.any():
            out = x.copy()
            n = geometry.occluders_normal(solids, x[inside])
            out[inside] = x[inside] - (d[inside] - SKIN)[:, None] * n
    if ground is not None and len(out):
        there, h, n = ground.sample(out[:, [0, 2]])
        below = there & (out[:, 1] < h)
        if below.any():
            out = out.copy()
            d = (out[below, 1] - h[below]) * n[below, 1]
            moved = out[below] - (d - SKIN)[:, None] * n[below]
            there2, h2, _ = ground.sample(moved[:, [0, 2]])
            lift = there2 & (moved[:, 1] < h2 + SKIN)
            moved[lift, 1] = h2[lift] + SKIN
            out[below] = moved
    return out


def substep_counts(speed: np.ndarray, lived: np.ndarray, p: StepParams) -> np.ndarray:
    """n = clamp(ceil(speed * lived / cfl_length), 1, max_substeps) in float32 (1 without a
    CFL length); a NaN or infinite speed gives max_substeps, as the shader does (it maps a
    NaN count to the cap before its clamp: GLSL leaves clamp() of NaN undefined)."""
    if p.cfl_length <= 0.0:
        return np.ones(speed.shape, dtype=np.int64)
    with np.errstate(over="ignore", invalid="ignore"):
        want = np.ceil(speed.astype(np.float32) * lived.astype(np.float32)
                       / np.float32(p.cfl_length))
    want = np.where(np.isnan(want), p.max_substeps, want)
    return np.clip(want, 1.0, float(p.max_substeps)).astype(np.int64)


def advect(field: Field, x: np.ndarray, t: np.ndarray, lived: np.ndarray, p: StepParams
           ) -> tuple[np.ndarray, np.ndarray]:
    """Step 2 for particles that live ``lived`` > 0 seconds of this step from offset ``t``:
    (the end points, the substep counts)."""
    k1 = field(x, t)
    n = substep_counts(np.linalg.norm(k1, axis=1), lived, p)
    h = lived / n
    x = x.copy()
    for s in range(min(int(n.max(initial=0)), MAX_SUBSTEPS)):
        act = s < n
        if not act.any():
            break
        ts = t[act] + s * h[act]
        k = k1[act] if s == 0 else field(x[act], ts)
        x[act] = collide(p.solids, substep(field, x[act], ts, h[act], k, p.integrator),
                         p.ground)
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
    bad_life = ~np.isfinite(life)            # would never die: respawned, its emitter's again
    bad = ~(np.isfinite(pa[:, :3]).all(axis=1) & np.isfinite(vl[:, :3]).all(axis=1)) \
        | ~np.isfinite(age) | bad_life
    life = np.where(bad_life, p.life[k].astype(np.float32), life)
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
    counts, broke, gen, age = _advance(field, p, x, v, age, dt32, gen, gen_next, k, index)
    nan = int(bad.sum()) + broke
    return StepResult(_packed(x, v, age, life, gen), x, v, nan, int(counts.max(initial=1)),
                      int(counts.sum()), int(np.maximum(counts - 1, 0).sum()), counts)


def _advance(field: Field, p: StepParams, x: np.ndarray, v: np.ndarray, age: np.ndarray,
             dt32: np.float32, gen: np.ndarray, gen_next: np.ndarray, k: np.ndarray,
             index: np.ndarray) -> tuple[np.ndarray, int, np.ndarray, np.ndarray]:
    """Advect the living particles for the part of the step they lived (``x`` and ``v`` in
    place); a particle the field breaks (non-finite) respawns. Returns the substep counts,
    how many broke, and the generations and ages after."""
    n_all = len(x)
    counts = np.zeros(n_all, dtype=np.int64)
    with np.errstate(invalid="ignore"):
        lived = np.minimum(dt32, age)
        move = (age >= 0) & (lived > 0)
    if not move.any():
        return counts, 0, gen, age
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
        gen = np.where(broke, gen_next, gen).astype(_U32)     # gen + 1 once per step
        age = np.where(broke, np.float32(0.0), age)
        x[broke] = spawn_positions(p, k[broke], index[broke], gen_next[broke])
        v[broke] = 0.0
    return counts, int(broke.sum()), gen, age


def _packed(x: np.ndarray, v: np.ndarray, age: np.ndarray, life: np.ndarray,
            gen: np.ndarray) -> np.ndarray:
    """The state records (:data:`STATE_DTYPE`, float32 as the GPU stores them)."""
    out = np.zeros(len(x), dtype=STATE_DTYPE)
    with np.errstate(over="ignore", invalid="ignore"):
        out["pos_age"][:, :3] = x
        out["pos_age"][:, 3] = age
        out["vel_life"][:, :3] = v
    out["vel_life"][:, 3] = life
    out["gen"] = gen
    return out
