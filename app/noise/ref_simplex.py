"""float64 twins of ``glsl/lib/noise/simplex{2,3,4}d.glsl``: simplex noise and its gradient.

Same algorithm and constants as the GLSL, written directly in float64 (which is exact enough here:
at |x| = 1e3 the skewed coordinate carries ~1e-13 of rounding). The GLSL instead splits every
coordinate into an exact integer and fraction first so that float32 keeps ~1e-7 of accuracy in the
cell-local offsets at any |x| below ~2^24 (see simplex3d.glsl).

Algorithm (Perlin 2001 / Gustavson 2005), n = dimension:

1. skew ``P' = p + F (sum p)``, ``F = (sqrt(n+1) - 1)/n``; cell = floor(P'), ``u = P' - cell``;
2. pick the simplex by magnitude sorting of ``u``: corner k (k = 0..n) is ``cell + o_k`` where
   ``o_k`` has a 1 on the k largest components of ``u``. Ties are broken by axis order (x beats y
   when ``u.x >= u.y``), a strict total order, so every point gets exactly n+1 distinct corners;
3. unskew the offsets: ``x_k = u - G (sum u) - o_k + k G``, ``G = (1 - 1/sqrt(n+1))/n``;
4. sum ``t_k^4 (g_k . x_k)`` with ``t_k = max(0.5 - |x_k|^2, 0)``: radius^2 exactly 0.5, the
   distance from a vertex to the nearest simplex boundary, so every kernel vanishes before the
   simplex changes and the noise is continuous (C^2) across simplex boundaries;
5. scale by ``SCALE[n] = 1 / B_n`` (see :mod:`noisefx.noise.bounds`), so |noise| <= 1.

Inputs are clamped to +-2^28 (float32 has no fraction bits beyond 2^24; keeps the GPU's int
sums from overflowing), so huge or infinite coordinates give finite values.

Gradient: ``d/dp [t^4 (g.x)] = t^4 g - 8 t^3 (g.x) x``, summed over the corners, times the scale.
"""

from __future__ import annotations

import math

import numpy as np

from noisefx.noise.params import MAX_COORD  # the GLSL's NOISE_MAX_COORD: one source
from noisefx.noise.ref_hash import DEFAULT_HASH, grad2, grad3, grad4, hash2, hash3, hash4
from noisefx.noise.registry import NoiseFunction

RADIUS2 = 0.5
SKEW = {n: (math.sqrt(n + 1.0) - 1.0) / n for n in (2, 3, 4)}            # F2, F3 = 1/3, F4
UNSKEW = {n: (1.0 - 1.0 / math.sqrt(n + 1.0)) / n for n in (2, 3, 4)}   # G2, G3 = 1/6, G4
# 1 / max over points and gradient choices of sum_k t_k^4 max_g (g . x_k), computed numerically by
# noisefx.noise.bounds.simplex_bound (random search + local refinement), rounded *down* so the bound
# stays <= 1: B2 = 0.0100802045 (16 unit gradients), B3 = 0.0130071572 (12 cube edges),
# B4 = 0.0159292215 (32 4-cube edges).  SCALE * B = 0.9999996, 0.9999993, 0.9999999.
SCALE = {2: 99.2043, 3: 76.8807, 4: 62.7777}

_HASH = {2: hash2, 3: hash3, 4: hash4}
_GRAD = {2: grad2, 3: grad3, 4: grad4}


def _points(points: np.ndarray, dim: int) -> np.ndarray:
    p = np.asarray(points, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != dim:
        raise ValueError(f"points must have shape (N, {dim}), got {p.shape}")
    return p


def simplex_corners(u: np.ndarray) -> list[np.ndarray]:
    """Corner offsets ``o_0 .. o_n`` (int64, (N, n) each) of the simplex holding cell-local ``u``.

    3D follows the paper's construction ``T = P.xyz >= P.yxz``; as printed it compares z with
    itself, the intended comparisons are ``T = (x >= y, z > x, y >= z)`` (``P.xzy >= P.yxz`` with
    the z-vs-x test strict for the tie rule), then ``o_1 = T.xzy > T.yxz`` (the largest axis) and
    ``o_2 = T.yxz <= T.xzy`` (all but the smallest). 2D and 4D use the same tie rule via ranks.
    """
    n = u.shape[1]
    zero = np.zeros(u.shape, dtype=np.int64)
    if n == 3:
        x, y, z = u[:, 0], u[:, 1], u[:, 2]
        t = np.stack([x >= y, z > x, y >= z], axis=1)
        txzy, tyxz = t[:, [0, 2, 1]], t[:, [1, 0, 2]]
        o1 = (txzy & ~tyxz).astype(np.int64)
        o2 = (~tyxz | txzy).astype(np.int64)
        return [zero, o1, o2, zero + 1]
    rank = np.zeros(u.shape, dtype=np.int64)       # how many axes each axis beats
    for i in range(n):
        for j in range(i + 1, n):
            i_wins = u[:, i] >= u[:, j]
            rank[:, i] += i_wins
            rank[:, j] += ~i_wins
    return [(rank >= n - k).astype(np.int64) for k in range(n)] + [zero + 1]


def simplex_value_grad(points: np.ndarray, seed: int = 0, hash: int = DEFAULT_HASH,
                       dim: int | None = None,
                       shift: tuple[int, ...] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Simplex noise of (N, n) points and its gradient: ``(value (N,), grad (N, n))``.

    ``shift`` (n ints) is added to every lattice corner before hashing: the field of
    ``p + unskew(shift)`` computed without rounding the shifted point (used by curl3).
    """
    p = np.asarray(points, dtype=np.float64)
    n = int(dim or p.shape[1])
    p = _points(p, n)
    p = np.clip(p, -MAX_COORD, MAX_COORD)
    f, g = SKEW[n], UNSKEW[n]
    # skew to the simplex lattice, split into cell and cell-local coordinates
    skewed = p + f * p.sum(axis=1, keepdims=True)
    cell = np.floor(skewed)
    u = skewed - cell
    cell = cell.astype(np.int64)
    hashed_cell = cell if shift is None else cell + np.asarray(shift, dtype=np.int64)
    x0 = u - g * u.sum(axis=1, keepdims=True)
    value = np.zeros(len(p))
    grad = np.zeros_like(p)
    for k, o in enumerate(simplex_corners(u)):
        # corner offset, gradient, radial falloff
        xk = x0 - o + k * g
        gk = _GRAD[n](_HASH[n](hashed_cell + o, seed, hash))
        t = np.maximum(RADIUS2 - np.einsum("ij,ij->i", xk, xk), 0.0)
        gx = np.einsum("ij,ij->i", gk, xk)
        t3 = t * t * t
        value += t3 * t * gx
        grad += (t3 * t)[:, None] * gk - (8.0 * t3 * gx)[:, None] * xk
    return SCALE[n] * value, SCALE[n] * grad


def simplex2(points: np.ndarray, seed: int = 0, hash: int = DEFAULT_HASH) -> np.ndarray:
    """2D simplex noise in [-1, 1] of (N, 2) points."""
    return simplex_value_grad(points, seed, hash, 2)[0]


def simplex3(points: np.ndarray, seed: int = 0, hash: int = DEFAULT_HASH) -> np.ndarray:
    """3D simplex noise in [-1, 1] of (N, 3) points."""
    return simplex_value_grad(points, seed, hash, 3)[0]


def simplex4(points: np.ndarray, seed: int = 0, hash: int = DEFAULT_HASH) -> np.ndarray:
    """4D simplex noise in [-1, 1] of (N, 4) points."""
    return simplex_value_grad(points, seed, hash, 4)[0]


def simplex2_grad(points: np.ndarray, seed: int = 0, hash: int = DEFAULT_HASH) -> np.ndarray:
    """(N, 3): value, d/dx, d/dy of 2D simplex noise (GLSL ``vec3 simplex2_grad(vec2)``)."""
    value, grad = simplex_value_grad(points, seed, hash, 2)
    return np.column_stack([value, grad])


def simplex3_grad(points: np.ndarray, seed: int = 0, hash: int = DEFAULT_HASH) -> np.ndarray:
    """(N, 4): value, d/dx, d/dy, d/dz of 3D simplex noise (GLSL ``vec4 simplex3_grad(vec3)``)."""
    value, grad = simplex_value_grad(points, seed, hash, 3)
    return np.column_stack([value, grad])


def simplex4_grad(points: np.ndarray, seed: int = 0, hash: int = DEFAULT_HASH) -> np.ndarray:
    """(N, 4): the 4 derivatives of 4D simplex noise (GLSL ``simplex4_grad(p, out grad)``)."""
    return simplex_value_grad(points, seed, hash, 4)[1]


ENTRIES: list[NoiseFunction] = [
    NoiseFunction("simplex2", 2, 1, "lib/noise/simplex2d.glsl", "simplex2(p)", simplex2,
                  doc="2D simplex noise in [-1, 1], 16 unit gradients"),
    NoiseFunction("simplex3", 3, 1, "lib/noise/simplex3d.glsl", "simplex3(p)", simplex3,
                  doc="3D simplex noise in [-1, 1], 12 cube-edge gradients (the paper's)"),
    NoiseFunction("simplex4", 4, 1, "lib/noise/simplex4d.glsl", "simplex4(p)", simplex4,
                  doc="4D simplex noise in [-1, 1], 32 4-cube-edge gradients"),
    NoiseFunction("simplex2_grad", 2, 3, "lib/noise/simplex2d.glsl", "simplex2_grad(p)",
                  simplex2_grad, doc="2D simplex value and analytic gradient (value, dx, dy)"),
    NoiseFunction("simplex3_grad", 3, 4, "lib/noise/simplex3d.glsl", "simplex3_grad(p)",
                  simplex3_grad, doc="3D simplex value and analytic gradient (value, dx, dy, dz)"),
    NoiseFunction("simplex4_grad", 4, 4, "lib/noise/simplex4d.glsl", "simplex4_grad(p, r);",
                  simplex4_grad, doc="analytic gradient (dx, dy, dz, dw) of 4D simplex noise"),
]
