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
the float64 split of ``origin * f_k`` into a lattice cell (folded into the hash shift, wrapped
mod 2^32 like GLSL ints) and a fraction, so the field is fixed in the world and no float32
value is large. The hash is the noise library's back-end 3 (pcg) with ``u_noise_seed``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from noisefx.noise.ref_flow import flow3_grad, wrap_time, wrap_times
from noisefx.passes import solids as geo
from noisefx.schema.fields import setting
from noisefx.schema.kinds import Bool, Float, Int, Vec

MAX_OCTAVES = 4                  # VORTEX_MAX_OCTAVES of glsl/particles/vortex.glsl
VORTEX_HASH = 3                  # pcg: the effects' hash back-end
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


def vortex_defines(settings: VortexSettings) -> dict[str, int]:
    """Defines for a program including ``particles/vortex.glsl``: ``VORTEX`` 1 (on) or 0 (off:
    ``vortex_velocity`` returns 0 and no noise is compiled), ``NOISE_HASH`` 3 (pcg) and
    ``VORTEX_MAX_OCTAVES`` (:data:`MAX_OCTAVES`: the per-octave arrays' length)."""
    return {"VORTEX": int(settings.active), "NOISE_HASH": VORTEX_HASH,
            "VORTEX_MAX_OCTAVES": MAX_OCTAVES}


def frequency(settings: VortexSettings) -> float:
    """Octave 0's frequency as the GPU gets it (float32 1 / scale), in float64."""
    return float(np.float32(1.0 / settings.scale))


def origin_split(settings: VortexSettings, origin: Any = (0.0, 0.0, 0.0)
                 ) -> tuple[np.ndarray, np.ndarray]:
    """(cells (4, 3) int64 wrapped into int32's range, fracs (4, 3) float64 in [0, 1)): the
    float64 split of ``origin * f_k`` per octave (unused octaves 0)."""
    o = np.asarray(origin, dtype=np.float64).reshape(3)
    cells = np.zeros((MAX_OCTAVES, 3), dtype=np.int64)
    fracs = np.zeros((MAX_OCTAVES, 3))
    f = frequency(settings)
    for k in range(settings.octaves):
        x = o * (f * 2.0**k)
        c = np.floor(x)
        fracs[k] = x - c
        cells[k] = ((c.astype(np.int64) + 2**31) & 0xFFFFFFFF) - 2**31
    return cells, fracs


def vortex_uniforms(settings: VortexSettings, t: float, seed: int,
                    origin: Any = (0.0, 0.0, 0.0)) -> dict[str, Any]:
    """Uniform values for ``particles/vortex.glsl`` at the step's start time ``t`` (seconds):
    the flow clock ``wrap_time(speed t)`` (float64, then float32), speed, frequency, gain,
    octaves, ramp distance, the per-octave origin split (``origin``: the simulation's origin in
    world metres, so the field is fixed in the world) and ``u_noise_seed``. Arrays are numpy
    (written as bytes by :func:`noisefx.passes.api.set_uniforms`)."""
    s = settings
    cells, fracs = origin_split(s, origin)
    return {
        "u_vortex_time": wrap_time(s.speed * float(t)),
        "u_vortex_speed": float(s.speed),
        "u_vortex_frequency": frequency(s),
        "u_vortex_gain": float(s.amplitude * VORTEX_GAIN),
        "u_vortex_octaves": int(s.octaves),
        "u_vortex_ramp": float(s.ramp_distance),
        "u_vortex_cell": cells.astype(np.int32),
        "u_vortex_frac": fracs.astype(np.float32),
        "u_noise_seed": int(seed) & 0xFFFFFFFF,
    }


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
    cells, fracs = origin_split(s, origin)
    psi = np.zeros((len(p), 3))
    jac = np.zeros((len(p), 3, 3))
    f, a = frequency(s), s.amplitude * VORTEX_GAIN
    for k in range(s.octaves):
        x = p * f + fracs[k]
        for c in range(3):
            n = flow3_grad(x, seed=seed, hash=VORTEX_HASH, time=clock,
                           shift=np.asarray(SHIFTS[3 * k + c]) + cells[k])
            psi[:, c] += (a / f) * n[:, 0]
            jac[:, c, :] += a * n[:, 1:]
        f, a = 2.0 * f, 0.5 * a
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
