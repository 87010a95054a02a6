"""Float64 twins of ``glsl/lib/noise/perlin3d.glsl`` and ``perlin_periodic.glsl``.

Same names, constants and order of operations as the GLSL (vectorised over points (N, dim)):

* :func:`perlin3_improved` - Ken Perlin's improved noise (SIGGRAPH 2002): quintic fade
  6t^5 - 15t^4 + 10t^3, gradient ``grad(h & 15)`` (12 cube edges + 4 repeats), blended
  ``a + t (b - a)`` in x, then y, then z. With hash back-end 1 and seed 0 the hash is his
  ``p[p[p[X] + Y] + Z]`` and the value is his reference ``noise(x, y, z)`` (checked against an
  independent transcription in ``tests/perlin2002_java.py``). It keeps his scale - normalising
  would break "value for value" - so its bound is :data:`IMPROVED3_BOUND` = 1.0363538, not 1.
* :func:`perlin3_classic` - the 1985 fade 3t^2 - 2t^3 on the same lattice, hashes and gradients
  (the 1985 original drew 256 random unit gradients; we keep the 2002 set so the two differ only
  in the fade and share one bound derivation), bound :data:`CLASSIC3_BOUND`.
* :func:`perlin2_periodic`, :func:`perlin3_periodic` - improved Perlin whose lattice indices are
  wrapped mod an integer period per axis before hashing, so ``f(x + period) == f(x)`` exactly;
  default 16 per axis (as :mod:`noisefx.noise.params`); a component <= 0 (or ``None``) leaves that
  axis unwrapped, like an unset ``u_noise_period`` uniform in GLSL.

Bounds are sup over the cell of sum_i w_i(x) max_g (g . d_i) (the best-aligned gradient at every
corner; the hash may or may not realise it) and the x-Lipschitz constants are
sup sum_i max_g |g . c_i(x)| with c_i = (dw_i/dx) d_i + w_i e_x, so that
``|n(x + h) - n(x)| <= L * ||h||_1`` (mean value theorem per axis; all axes alike by symmetry).
For the improved fade L = 2 * max fade' = 2 * 30/16 = 3.75, for the classic one 2 * 1.5 = 3.0
(reached at the cell centre); ``tests/test_noise_perlin.py`` recomputes every constant here.

Lattice cells: ``floor`` then :func:`lattice_cell`, which wraps the signed index mod 2^32 exactly
like the GLSL ``perlin_cell`` (identity for |x| < 2^31), so huge inputs stay defined.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from noisefx.noise import ref_hash
from noisefx.noise.ref_hash import DEFAULT_HASH
from noisefx.noise.registry import NoiseFunction

IMPROVED3_BOUND = 1.0363538112119   # sup |perlin3_improved|, at (0.35526, 0.48149, 0.5) + sym.
CLASSIC3_BOUND = 1.0449051896099    # sup |perlin3_classic|, at (0.32443, 0.5, 0.47643) + sym.
PERLIN2_BOUND = 0.70710677          # sup |perlin2_*| = float32 sqrt(1/2), at the cell centre
IMPROVED3_LIPSCHITZ = 3.75          # per axis: 2 * max quintic fade' (30/16)
CLASSIC3_LIPSCHITZ = 3.0            # per axis: 2 * max cubic fade' (1.5)
PERLIN2_LIPSCHITZ = 2.0671221       # per axis, NOISE_GRAD2 (16 unit directions), at the centre
DEFAULT_PERIOD = (16, 16, 16)       # = noisefx.noise.params.DEFAULT_PERIOD

_TWO32 = 4294967296.0
_TWO31 = 2147483648.0


def fade5(t: np.ndarray) -> np.ndarray:
    """Perlin 2002 quintic fade 6t^5 - 15t^4 + 10t^3 (C2)."""
    return t * t * t * (t * (t * 6.0 - 15.0) + 10.0)


def fade3(t: np.ndarray) -> np.ndarray:
    """Perlin 1985 cubic fade 3t^2 - 2t^3 (C1)."""
    return t * t * (3.0 - 2.0 * t)


def lerp(t: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Perlin's ``a + t (b - a)``."""
    return a + t * (b - a)


def lattice_cell(pf: np.ndarray) -> np.ndarray:
    """Signed int64 lattice index of floored coordinates: ``pf`` wrapped mod 2^32 into
    [-2^31, 2^31) (identity for |pf| < 2^31; every step exact in float64), as ``perlin_cell``."""
    r = np.fmod(pf, _TWO32)
    r = np.where(r < 0.0, r + _TWO32, r)
    r = np.where(r >= _TWO31, r - _TWO32, r)
    return r.astype(np.int64)


def wrap32(i: np.ndarray) -> np.ndarray:
    """int64 -> the int32 two's-complement value GLSL int arithmetic leaves (for ``i0 + 1``)."""
    return ((i + 2**31) & 0xFFFFFFFF) - 2**31


def as_points(points: np.ndarray, dim: int) -> np.ndarray:
    """``points`` as float64 (N, dim); raises ValueError for another shape."""
    p = np.asarray(points, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != dim:
        raise ValueError(f"points must have shape (N, {dim}), got {p.shape}")
    return p


def as_period(period: int | Sequence[int] | None, dim: int) -> np.ndarray:
    """``u_noise_period`` as int64 (dim,): a scalar applies to every axis, None means 0 (off)."""
    if period is None:
        return np.zeros(dim, dtype=np.int64)
    arr = np.atleast_1d(np.asarray(period, dtype=np.int64))
    if arr.size == 1:
        arr = np.repeat(arr, dim)
    if arr.size < dim:
        raise ValueError(f"period needs {dim} components, got {arr.size}")
    return arr[:dim].copy()


def corners(c: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Near and far corner index of one axis, wrapped into [0, n) when n >= 1 (GLSL
    ``perlin_corners``)."""
    if n < 1:
        return c, wrap32(c + 1)
    i0 = np.mod(c, n)
    return i0, np.where(i0 + 1 == n, 0, i0 + 1)


def lattice_blend(i0: np.ndarray, i1: np.ndarray, f: np.ndarray, u: np.ndarray,
                  gradient: Callable[[np.ndarray], np.ndarray]) -> np.ndarray:
    """Gradient noise on a hypercube cell of any dimension (GLSL ``perlin3_cube`` et al.).

    Corner ``bits`` takes i1/f-1 on the axes whose bit is set, i0/f elsewhere; ``gradient``
    maps the corners' int64 lattice indices (N, dim) to gradients (N, dim). The corner values
    are blended with the fade weights ``u`` along x first, then y, then z - the GLSL order.
    """
    dim = f.shape[1]
    g = f - 1.0
    values = []
    for bits in range(1 << dim):
        sel = [(bits >> k) & 1 for k in range(dim)]
        c = np.stack([(i1 if s else i0)[:, k] for k, s in enumerate(sel)], axis=1)
        d = np.stack([(g if s else f)[:, k] for k, s in enumerate(sel)], axis=1)
        values.append(np.sum(gradient(c) * d, axis=1))
    for axis in range(dim):
        values = [lerp(u[:, axis], values[k], values[k + 1]) for k in range(0, len(values), 2)]
    return values[0]


def cube3(i0: np.ndarray, i1: np.ndarray, f: np.ndarray, u: np.ndarray, seed: int,
          backend: int) -> np.ndarray:
    """``perlin3_cube``: 8 corners (i0/i1 per axis, int64 (N, 3)), offsets f, fade weights u."""
    return lattice_blend(i0, i1, f, u, lambda c: ref_hash.grad3(ref_hash.hash3(c, seed, backend)))


def square2(i0: np.ndarray, i1: np.ndarray, f: np.ndarray, u: np.ndarray, seed: int,
            backend: int) -> np.ndarray:
    """``perlin2_square``: 4 corners with ``noise_grad2(noise_hash2(corner))``."""
    return lattice_blend(i0, i1, f, u, lambda c: ref_hash.grad2(ref_hash.hash2(c, seed, backend)))


def _cell(p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    pf = np.floor(p)
    return lattice_cell(pf), p - pf


def perlin3_improved(points: np.ndarray, seed: int = 0, hash: int = DEFAULT_HASH) -> np.ndarray:
    """Improved Perlin noise (2002) at points (N, 3) -> (N,); |n| <= 1.0363538."""
    i0, f = _cell(as_points(points, 3))
    return cube3(i0, wrap32(i0 + 1), f, fade5(f), seed, hash)


def perlin3_classic(points: np.ndarray, seed: int = 0, hash: int = DEFAULT_HASH) -> np.ndarray:
    """Classic Perlin noise (1985 cubic fade) at points (N, 3) -> (N,); |n| <= 1.0449052."""
    i0, f = _cell(as_points(points, 3))
    return cube3(i0, wrap32(i0 + 1), f, fade3(f), seed, hash)


def perlin3_periodic(points: np.ndarray, seed: int = 0, hash: int = DEFAULT_HASH,
                     period: int | Sequence[int] | None = DEFAULT_PERIOD) -> np.ndarray:
    """Tileable improved Perlin 3D: lattice indices mod ``period`` (per axis, <= 0: off)."""
    c, f = _cell(as_points(points, 3))
    per = as_period(period, 3)
    ends = [corners(c[:, k], int(per[k])) for k in range(3)]
    i0 = np.stack([e[0] for e in ends], axis=1)
    i1 = np.stack([e[1] for e in ends], axis=1)
    return cube3(i0, i1, f, fade5(f), seed, hash)


def perlin2_periodic(points: np.ndarray, seed: int = 0, hash: int = DEFAULT_HASH,
                     period: int | Sequence[int] | None = DEFAULT_PERIOD) -> np.ndarray:
    """Tileable improved Perlin 2D (period .xy of ``period``); |n| <= 0.70710677."""
    c, f = _cell(as_points(points, 2))
    per = as_period(period, 2)
    ends = [corners(c[:, k], int(per[k])) for k in range(2)]
    i0 = np.stack([e[0] for e in ends], axis=1)
    i1 = np.stack([e[1] for e in ends], axis=1)
    return square2(i0, i1, f, fade5(f), seed, hash)


ENTRIES: list[NoiseFunction] = [
    NoiseFunction("perlin3_improved", 3, 1, "lib/noise/perlin3d.glsl", "perlin3_improved(p)",
                  perlin3_improved,
                  doc="Perlin 2002 improved noise (his reference values with hash back-end 1, "
                      "seed 0), |n| <= 1.0364",
                  lattice="cube"),
    NoiseFunction("perlin3_classic", 3, 1, "lib/noise/perlin3d.glsl", "perlin3_classic(p)",
                  perlin3_classic, doc="Perlin 1985 cubic-fade gradient noise, |n| <= 1.0449",
                  lattice="cube"),
    NoiseFunction("perlin2_periodic", 2, 1, "lib/noise/perlin_periodic.glsl",
                  "perlin2_periodic(p)", perlin2_periodic, frozenset({"period"}),
                  doc="tileable improved Perlin 2D, integer period per axis, |n| <= 0.7071",
                  lattice="cube"),
    NoiseFunction("perlin3_periodic", 3, 1, "lib/noise/perlin_periodic.glsl",
                  "perlin3_periodic(p)", perlin3_periodic, frozenset({"period"}),
                  doc="tileable improved Perlin 3D, integer period per axis, |n| <= 1.0364",
                  lattice="cube"),
]
