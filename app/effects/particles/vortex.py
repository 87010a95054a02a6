"""The particles' vortex field (``[particles.vortex]``): settings, defines, uniforms and the
float64 twin of ``glsl/particles/vortex.glsl``.

Paper section 5: "curl noise from the noise library (three noise potentials, analytic
gradients), modulated over time by flow noise". The velocity is the curl of a vector potential
psi whose three components are flow noise (``flow3_grad_at``, three lattice shifts per octave),
so it is divergence-free and its eddies turn with the flow-noise clock instead of sliding.
Octave k has scale ``scale / 2^k`` and amplitude ``amplitude / 2^k``::

    psi_c(p) = sum_k (a_k / f_k) flow3(f_k (origin + p); shift_kc, clock)
    f_k = 2^k / scale,  a_k = amplitude * VORTEX_GAIN / 2^k,  v = curl psi

so octave k's velocity is ``a_k curl N(x)`` with the dimensionless curl of unit-lattice noise;
:data:`VORTEX_GAIN` = 1 / its RMS length makes ``amplitude`` the RMS speed of octave 0 far
from solids. The flow-noise clock is ``speed * t``, wrapped mod 256 s in float64
(:func:`noisefx.noise.ref_flow.wrap_time`, exact: every rotation rate is a whole number of turns
per 256 s), so t = 1e6 s animates as smoothly as t = 0.

Near solids (Bridson, Hourihan & Nordenstam 2007), with d_i solid i's signed distance,
``alpha_i = ramp(d_i / ramp_distance)``, ``ramp(r) = 15/8 r - 10/8 r^3 + 3/8 r^5`` for |r| < 1
(sign(r) beyond) and n_i its unit SDF gradient::

    psi' = A psi + sum_i beta_i n_i (n_i . psi),  A = prod_i alpha_i,
    beta_i = (1 - alpha_i) prod_{k != i} alpha_k

This is Bridson's ``alpha psi + (1 - alpha) n (n . psi)`` wherever at most one solid is within
the ramp distance; where several are, it stays smooth (with the nearest solid's normal, psi'
would jump on their medial surface - a sheet of unbounded velocity between two logs), and on
each surface psi' is parallel to that surface's normal, so the velocity has no normal
component there. It is built solid by solid (``Q <- alpha_i Q + (1 - alpha_i) A n_i (n_i .
psi)``, ``A <- alpha_i A``) with the analytic Jacobian of every term: the noise gradients, the
ramps' gradients ``ramp'(d/d0) / d0 n`` and the normals' derivatives (the SDF Hessian
``(diag(active) - n n^T) / |v|`` from the offset v to the solid's centre, segment or box). The
curl near solids is therefore analytic too: 3 noise evaluations per octave everywhere, plus
one signed distance per solid (and a normal and Hessian for the solids within reach).
Box and capsule distances are only C1 (the Hessian jumps on the planes through a box's edges
and through a capsule's segment ends), so next to them the velocity's component normal to
those planes is continuous (divergence-free in the weak sense) but its tangential part can
jump across them; near spheres the field is smooth.

Coordinates: the GLSL gets simulation coordinates p (metres from ``origin``) and, per octave,
the noise library's far-origin split of ``origin * f_k`` (:func:`noise_split`:
:func:`noisefx.noise.origin.origin_split`) into a lattice cell (added inside the hash,
``noise_cell_offset``) and a fraction, bound by :class:`noisefx.noise.bindings.NoiseBindings`
as ``u_noise_octave_cell`` / ``u_noise_octave_frac`` (``glsl/lib/noise/octaves.glsl``) with
the octave count, lacunarity and weights (its NoiseOctaves block), the flow clock
(``u_noise_time``) and the seed (``u_noise_seed``; hash back-end ``hash``, pcg by default):
the field is fixed
in the world and no float32 value is large (:func:`bind_vortex`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from noisefx.noise.bindings import NoiseBindings
from noisefx.noise.bindings import noise_params as noise_params_of
from noisefx.noise.origin import OriginSplit, origin_split
from noisefx.noise.params import NoiseParams
from noisefx.noise.ref_flow import flow3_grad, wrap_times
from noisefx.noise.registry import NoiseFunction
from noisefx.passes import solids as geo
from noisefx.passes.api import set_uniforms
from noisefx.schema.fields import setting
from noisefx.schema.kinds import Bool, Float, Int, Vec

MAX_OCTAVES = 4                  # VORTEX_MAX_OCTAVES of glsl/particles/vortex.glsl
VORTEX_HASH = 3                  # pcg: the effects' hash back-end (the default)
VORTEX_HASHES = (2, 3)           # 2: the mod-289 polynomial, periodic (far-origin proofs)
LACUNARITY = 2.0                 # octave k: frequency 2^k / scale ...
OCTAVE_WEIGHTS = tuple(0.5 ** k for k in range(MAX_OCTAVES))   # ... amplitude 2^-k
# 1 / RMS |curl N| of the unit-lattice flow-noise potential (three shifted flow3 fields):
# 6 E[(dN/dx)^2] = 1.4083^2, measured over 8e5 twin samples at four clock times (stationary in
# time within 0.2 %); tests/test_particles_vortex.py recomputes it.
VORTEX_GAIN = 0.7101
# lattice shifts (octave k, component c) = SHIFTS[3 k + c]; octave 0's are curl3's
SHIFTS = ((0, 0, 0), (137, 59, -211), (-83, 191, 47),
          (-1013, 419, 733), (577, -887, 1291), (311, 1163, -659),
          (-1427, -271, 983), (853, 1549, -1117), (1699, -523, -1861),
          (-1979, 1237, 389), (2113, -1619, 677), (-601, -2237, 1523))


@dataclass(frozen=True)
class VortexSettings:
    """The particles' curl-noise vortex field (`[particles.vortex]`): the curl of three flow
    noise potentials (divergence-free, eddies turning with the flow-noise clock), ramped near
    the occluders (Bridson et al. 2007) so the flow goes around the solids."""

    enabled: bool = setting(True, Bool(), "add the vortex field to the particles' velocity "
                            "(false: not compiled)")
    scale: float = setting(0.5, Float(0.0, 1e5, lo_open=True),
                           "metres per noise lattice unit of the first octave (the size of "
                           "the largest eddies)")
    amplitude: float = setting(0.4, Float(0.0, 1e4),
                               "RMS speed of the first octave far from solids, m/s (0: no "
                               "vortex)")
    speed: float = setting(1.0, Float(0.0, 1e4),
                           "flow-noise clock seconds per second: how fast the eddies turn "
                           "(0 freezes them)")
    octaves: int = setting(2, Int(1, MAX_OCTAVES),
                           "octaves of the potential, each halving scale and amplitude")
    hash: int = setting(VORTEX_HASH, Int(min(VORTEX_HASHES), max(VORTEX_HASHES)),
                        "hash back-end of the potentials: 3 pcg, or 2 (the mod-289 "
                        "permutation polynomial: periodic every 289 lattice cells, so a "
                        "scene shifted by a common period renders the same)")
    ramp_distance: float = setting(0.25, Float(0.0, 1e5, lo_open=True),
                                   "Bridson's d0, metres: closer to a solid the potential is "
                                   "ramped so the flow goes around it (speeds there grow like "
                                   "scale / d0: keep it >= scale / 2)")

    grid: tuple[int, int, int] = setting((0, 0, 0), Vec(3, Int(0, 256)),
                                         "bake the field once per step on this many cells "
                                         "over the fluid box and sample it trilinearly "
                                         "(0, 0, 0: evaluate it exactly at every particle "
                                         "and RK stage); frozen over the step, not exactly "
                                         "divergence-free: the interactive scenes' trade")
    bake_every: int = setting(1, Int(1, 64),
                              "with `grid`: bake the vortex every this many steps and mix the "
                              "two bakes around a step linearly in time (the fluid is added "
                              "every step; 1: every step, as before). Over the interactive "
                              "scenes' field 8 steps cost a relative RMS error of 5e-3, a "
                              "third of what freezing it over one step does. With `speed` 0 "
                              "the vortex is baked once")

    @property
    def active(self) -> bool:
        """Whether the field moves anything (compiled in)."""
        return self.enabled and self.amplitude > 0.0

    @property
    def baked(self) -> bool:
        """Whether the particles sample a baked grid instead of the exact field."""
        return self.active and min(self.grid) > 0


def finest_frequency(settings: VortexSettings) -> float:
    """Lattice units per metre of the finest octave (2^(octaves-1) / scale); 0 when off."""
    if not settings.active:
        return 0.0
    return 2.0 ** (settings.octaves - 1) / settings.scale


def _no_lattice_twin(points: Any, **params: Any) -> np.ndarray:
    raise TypeError("the vortex's float64 twin is vortex_velocity(points, t, settings, seed, "
                    "solids, origin); NOISE only describes its lattice and octaves")


# The vortex as the noise library sees it: an octave sum over flow3_grad's cube lattice with
# hash back-end 3 or 2, three components, weights 2^-k and lacunarity 2 (its NoiseOctaves block),
# the flow clock as its time. It is what origin_split() and NoiseBindings.bind() are given;
# it is not in the registry (no sampler evaluates it).
NOISE = NoiseFunction("particles_vortex", 3, 3, "particles/vortex.glsl",
                      "r = vortex_velocity(p, 0.0);", _no_lattice_twin,
                      frozenset({"octaves", "lacunarity", "weights", "time"}),
                      hashes=VORTEX_HASHES, lattice="cube",
                      doc="the particles' curl-noise vortex (particles/vortex.glsl)")


def vortex_defines(settings: VortexSettings) -> dict[str, int]:
    """Defines for a program including ``particles/vortex.glsl``: ``VORTEX`` 1 (on) or 0 (off:
    ``vortex_velocity`` returns 0 and no noise is compiled), ``VORTEX_MAX_OCTAVES``
    (:data:`MAX_OCTAVES`, the octave loop's bound) and the noise library's
    (:meth:`NoiseBindings.defines`: ``NOISE_HASH`` 3, pcg, and when on ``NOISE_ORIGIN``, the
    far-origin path the octaves are evaluated through)."""
    return {"VORTEX": int(settings.active), "VORTEX_MAX_OCTAVES": MAX_OCTAVES,
            **NoiseBindings.defines(noise_params(settings, 0.0, 0), origin=settings.active)}


def frequency(settings: VortexSettings) -> float:
    """Octave 0's frequency as the GPU gets it (float32 1 / scale), in float64."""
    return float(np.float32(1.0 / settings.scale))


def noise_params(settings: VortexSettings, t: float, seed: int) -> NoiseParams:
    """The noise parameters of the step starting at ``t`` seconds: seed (mod 2^32), the hash,
    the flow clock ``speed t`` wrapped mod 256 s in float64 (then float32: ``u_noise_time``),
    the octave count, lacunarity 2 and the weights 2^-k (the NoiseOctaves block)."""
    return noise_params_of(NOISE, {"seed": int(seed) & 0xFFFFFFFF, "hash": settings.hash,
                                   "time": settings.speed * float(t),
                                   "octaves": settings.octaves, "lacunarity": LACUNARITY,
                                   "weights": OCTAVE_WEIGHTS}, far=True)


def noise_split(settings: VortexSettings, origin: Any = (0.0, 0.0, 0.0)) -> OriginSplit:
    """The noise library's far-origin split (:func:`noisefx.noise.origin.origin_split`) of
    the simulation origin in lattice units, ``origin * frequency``: per octave k the lattice
    cell of ``origin * f_k`` (int32, the hash offset) and the small remainder, float64
    (:data:`MAX_OCTAVES` rows)."""
    o = np.asarray(origin, dtype=np.float64).reshape(3) * frequency(settings)
    return origin_split(NOISE, o, settings.hash, LACUNARITY, MAX_OCTAVES)


def vortex_uniforms(settings: VortexSettings) -> dict[str, Any]:
    """The vortex's own uniforms (``particles/vortex.glsl``): the clock's speed, octave 0's
    frequency and gain, the ramp distance. The rest - the clock, the octaves, the far-origin
    split, the seed - is the noise library's (:func:`bind_vortex`)."""
    s = settings
    return {
        "u_vortex_speed": float(s.speed),
        "u_vortex_frequency": frequency(s),
        "u_vortex_gain": float(s.amplitude * VORTEX_GAIN),
        "u_vortex_ramp": float(s.ramp_distance),
    }


def bind_vortex(noise: NoiseBindings, program: Any, settings: VortexSettings, t: float,
                seed: int, origin: Any = (0.0, 0.0, 0.0)) -> None:
    """Set what ``program`` (compiled with :func:`vortex_defines`) needs for the step starting
    at ``t`` seconds: :func:`vortex_uniforms`, and through the noise bindings the clock, the
    seed, the octaves and the far-origin split of the simulation's ``origin`` (world metres,
    so the field is fixed in the world)."""
    set_uniforms(program, vortex_uniforms(settings))
    noise.bind(program, NOISE, noise_params(settings, t, seed), noise_split(settings, origin))


# ---------------------------------------------------------------------------------------------
# the float64 twin


def potential(points: np.ndarray, t: float | np.ndarray, settings: VortexSettings, seed: int,
              origin: Any = (0.0, 0.0, 0.0)) -> tuple[np.ndarray, np.ndarray]:
    """The unramped potential psi (N, 3) in m^2/s and its Jacobian J (N, 3, 3),
    ``J[:, c, j] = d psi_c / d p_j`` (1/s), at simulation points (N, 3) and times ``t``."""
    s = settings
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    clock = wrap_times(s.speed * np.asarray(t, dtype=np.float64))
    clock = np.broadcast_to(clock, (len(p),))
    split = noise_split(s, origin)
    psi = np.zeros((len(p), 3))
    jac = np.zeros((len(p), 3, 3))
    f, gain = frequency(s), s.amplitude * VORTEX_GAIN
    for k in range(s.octaves):
        a = gain * OCTAVE_WEIGHTS[k]
        x = p * f + split.fracs[k]
        for c in range(3):
            n = flow3_grad(x, seed=seed, hash=s.hash, time=clock,
                           shift=np.asarray(SHIFTS[3 * k + c]) + split.cells[k])
            psi[:, c] += (a / f) * n[:, 0]
            jac[:, c, :] += a * n[:, 1:]
        f = LACUNARITY * f
    return psi, jac


def ramp(r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Bridson's ramp and its derivative: 15/8 r - 10/8 r^3 + 3/8 r^5 for |r| < 1, sign(r)
    beyond; ramp' = 15/8 (1 - r^2)^2 (0 beyond)."""
    r = np.asarray(r, dtype=np.float64)
    inside = np.abs(r) < 1.0
    r2 = r * r
    value = np.where(inside, r * (1.875 - r2 * (1.25 - 0.375 * r2)), np.sign(r))
    slope = np.where(inside, 1.875 * (1.0 - r2) ** 2, 0.0)
    return value, slope


def solid_normal(a: geo.SolidArrays, i: int, world: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(d (N,), n (N, 3), H (N, 3, 3)) of solid ``i`` at world points: signed distance, unit
    normal (world) and its derivative dn/dp (the SDF's Hessian; ``vortex_solid_normal``)."""
    shape, k = int(a.shape[i]), a.params[i]
    q = geo.to_local(a, i, world)
    d = geo.local_sdf(shape, k, q)
    nl = geo.local_grad(shape, k, q)
    active = np.ones_like(q)
    v = q
    if shape == geo.BOX:
        e = np.abs(q) - k[:3]
        active = (e > 0.0).astype(np.float64)
        v = np.maximum(e, 0.0) * np.where(q < 0.0, -1.0, 1.0)
    elif shape == geo.CAPSULE:
        v = q.copy()
        v[:, 0] -= np.clip(q[:, 0], -k[0], k[0])
        active[:, 0] = (np.abs(q[:, 0]) > k[0]).astype(np.float64)
    length = np.linalg.norm(v, axis=1)
    hl = (active[:, :, None] * np.eye(3) - nl[:, :, None] * nl[:, None, :])
    hl = np.where((length > 0.0)[:, None, None],
                  hl / np.where(length > 0.0, length, 1.0)[:, None, None], 0.0)
    r = a.axes[i]
    return d, nl @ r.T, np.einsum("ab,nbc,dc->nad", r, hl, r)


def ramped(psi: np.ndarray, jac: np.ndarray, world: np.ndarray,
           solids: Sequence[Any] | geo.SolidArrays, ramp_distance: float
           ) -> tuple[np.ndarray, np.ndarray]:
    """The ramped potential psi' and its Jacobian (see the module docstring), solid by solid."""
    a = solids if isinstance(solids, geo.SolidArrays) else geo.solid_arrays(list(solids))
    q, jq = psi.copy(), jac.copy()
    alpha = np.ones(len(psi))
    g_alpha = np.zeros_like(psi)
    d0 = float(ramp_distance)
    for i in range(len(a)):
        d, n, h = solid_normal(a, i, world)
        near = d < d0
        if not near.any():
            continue
        value, slope = ramp(np.where(near, d / d0, 1.0))
        g_ramp = (slope / d0)[:, None] * n
        s = np.einsum("nc,nc->n", n, psi)
        g_s = np.einsum("nab,nb->na", h, psi) + np.einsum("nca,nc->na", jac, n)
        pv = s[:, None] * n
        jp = n[:, :, None] * g_s[:, None, :] + s[:, None, None] * h
        w = (1.0 - value) * alpha
        g_w = (1.0 - value)[:, None] * g_alpha - alpha[:, None] * g_ramp
        jq = (value[:, None, None] * jq + q[:, :, None] * g_ramp[:, None, :]
              + pv[:, :, None] * g_w[:, None, :] + w[:, None, None] * jp)
        q = value[:, None] * q + w[:, None] * pv
        g_alpha = value[:, None] * g_alpha + alpha[:, None] * g_ramp
        alpha = alpha * value
    return q, jq


def curl(jac: np.ndarray) -> np.ndarray:
    """curl from a Jacobian ``J[:, c, j] = d Q_c / d p_j`` -> (N, 3)."""
    return np.column_stack([jac[:, 2, 1] - jac[:, 1, 2], jac[:, 0, 2] - jac[:, 2, 0],
                            jac[:, 1, 0] - jac[:, 0, 1]])


def vortex_velocity(points: np.ndarray, t: float | np.ndarray, settings: VortexSettings,
                    seed: int, solids: Sequence[Any] | geo.SolidArrays = (),
                    origin: Any = (0.0, 0.0, 0.0)) -> np.ndarray:
    """The vortex velocity (N, 3) in m/s at simulation points (N, 3) (metres from ``origin``,
    world metres) and times ``t`` (seconds: a float or one per point), with the world's
    ``solids`` (``[[occluders]]`` tables or :class:`~noisefx.passes.solids.SolidArrays`);
    zeros when the field is off. Twin of ``vortex_velocity(p, dt_offset)`` in GLSL with
    ``t = step start + dt_offset``."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    if not settings.active:
        return np.zeros_like(p)
    psi, jac = potential(p, t, settings, seed, origin)
    if len(solids):
        world = p + np.asarray(origin, dtype=np.float64)
        _, jac = ramped(psi, jac, world, solids, settings.ramp_distance)
    return curl(jac)
