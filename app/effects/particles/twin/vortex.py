"""The float64 twin of ``glsl/particles/vortex.glsl``: the particles' vortex velocity, the
curl of the flow-noise potential (:mod:`noisefx.effects.particles.vortex`: its settings,
octaves, gain and lattice shifts), ramped near the solids, with the analytic Jacobian of
every term.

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
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from noisefx.effects.particles.vortex import (
    LACUNARITY,
    OCTAVE_WEIGHTS,
    SHIFTS,
    VORTEX_GAIN,
    VortexSettings,
    frequency,
    noise_split,
)
from noisefx.noise.ref_flow import flow3_grad, wrap_times
from noisefx.passes import solids as geo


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
