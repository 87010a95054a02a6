"""Float64 twins of ``glsl/lib/noise/flow.glsl`` (flow noise, Perlin & Neyret 2001) and
``glsl/lib/noise/flow_turbulence.glsl`` (its turbulence, :func:`flow_turbulence3`).

Improved Perlin noise (quintic fade, same lattice and hashes as :mod:`noisefx.noise.ref_perlin`)
whose gradient at every lattice point rotates with time at its own rate:

* rate: with hash h, ``r = (h >> 4) & 15``; ``m = 16 + 5 (r & 7)`` whole turns per
  :data:`FLOW_PERIOD` = 256 s, negative when ``r & 8`` (0.39 .. 1.25 rad/s, either sense). For
  back-end 1 the low 4 bits (gradient) and bits 4-7 (rate) of the 8-bit hash are independent, so
  each (gradient, rate) pair occurs once per 256 values; back-end 2 (h < 289) over-weights r = 0,
  1, 2 by 1/16 each; back-end 3 has 32 bits to spare.
* angle: ``a = 2 pi * frac(t m / 256)``, computed as ``frac(((floor(t) m) mod 256) / 256 +
  (t - floor(t)) m / 256)`` - the whole seconds exactly in integers, then the small fraction - so
  the per-point angle stays wrapped to [0, 2 pi) in GLSL too.
* 2D (:func:`flow2`): ``noise_grad2(h)`` (16 unit directions) rotated in the plane by a.
* 3D (:func:`flow3`): the edge gradient ``g0 = noise_grad3(h)`` (|g0| = sqrt 2) rotates within a
  per-point plane through g0: ``g = cos(a) g0 + sin(a) v`` with
  ``v = cos(phi) cross(n, g0) + sin(phi) sqrt(2) n``, n the unit axis where g0 is 0,
  ``phi = k pi / 4``, ``k = ((h * 0x9E3779B1) mod 2^32) >> 30`` (4 planes; the opposite plane
  orientations are the opposite rate signs). v is perpendicular to g0 with |v| = sqrt 2, so
  |g| = sqrt 2 for all t and flow3 at t = 0 is sqrt(2/3) * perlin3_improved.

Normalisation: a rotating gradient can point anywhere, so the bound is the sup over the cell of
sum_i w_i |g| |d_i|, at the cell centre: sqrt(1/2) for unit 2D gradients, sqrt(2) sqrt(3/4) for
3D. :data:`FLOW2_SCALE` = sqrt 2 and :data:`FLOW3_SCALE` = sqrt(2/3) make |flow| <= 1.
Lipschitz per axis (``|n(x + h) - n(x)| <= L ||h||_1``): :data:`FLOW2_LIPSCHITZ`,
:data:`FLOW3_LIPSCHITZ`; in time ``|dn/dt| <= max rate`` = :data:`FLOW_MAX_RATE` rad/s.

Time: the twin wraps ``time`` itself (mod 256 in double, exact: every rate is a whole number of
turns per 256 s, so ``n(t) == n(t mod 256)``). The GPU gets float32 ``u_noise_time``; the CPU
must send :func:`wrap_time` ``(t)`` - float32 keeps 1.5e-5 s steps below 256, whereas raw float32
time at t = 1 week (604800 s) has 0.0625 s steps and consecutive 60 fps frames would collapse.

Turbulence (:func:`flow_turbulence3`): ``sum_i w_i fade_i |flow3(p f_i)|`` over the NoiseOctaves
parameters, every octave at the same time (the octaves' gradients turn at their lattice points'
rates, not f_i times faster), through :func:`noisefx.noise.ref_fractal.octave_sum`: each octave
coordinate ``p f_i`` rounded to float32 as the GPU's ``precise`` product, ``f_i`` accumulated in
float32. Range [0, sum_i |w_i| fade_i]. The fire's "flow_turbulence3" variant is this function.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from noisefx.noise import ref_hash
from noisefx.noise.params import DEFAULT_WEIGHTS
from noisefx.noise.ref_fractal import FRACTAL_PARAMS, octave_sum
from noisefx.noise.ref_hash import DEFAULT_HASH
from noisefx.noise.ref_perlin import as_points, fade5, lattice_blend, lattice_cell, lerp, wrap32
from noisefx.noise.registry import NoiseFunction

FLOW_PERIOD = 256.0                      # seconds; every rate is m whole turns per period
FLOW_RATE_STEPS = tuple(16 + 5 * k for k in range(8))   # |m|
FLOW_MAX_RATE = 2.0 * math.pi * max(FLOW_RATE_STEPS) / FLOW_PERIOD   # 1.2517 rad/s
FLOW2_SCALE = math.sqrt(2.0)             # 1 / sqrt(1/2)
FLOW3_SCALE = math.sqrt(2.0 / 3.0)       # 1 / (sqrt 2 * sqrt(3/4))
FLOW2_LIPSCHITZ = 2.9262                 # per axis, sqrt 2 * 2.0691182 (any unit gradient)
FLOW3_LIPSCHITZ = 3.2243                 # per axis, sqrt(2/3) * 3.9488922 (|g| = sqrt 2)
PLANE_MULTIPLIER = 0x9E3779B1
_SQRT2 = math.sqrt(2.0)
_SQRT_HALF = math.sqrt(0.5)
_PLANES = np.array([(1.0, 0.0), (_SQRT_HALF, _SQRT_HALF), (0.0, 1.0), (-_SQRT_HALF, _SQRT_HALF)])


def wrap_time(t: float) -> float:
    """Seconds -> [0, 256) in double, the value to send as ``u_noise_time`` (exact: see module)."""
    w = math.fmod(float(t), FLOW_PERIOD)
    if w < 0.0:
        w += FLOW_PERIOD
    return 0.0 if w >= FLOW_PERIOD else w


def flow_rate(h: np.ndarray) -> np.ndarray:
    """Signed rotation rate of hashes h in whole turns per 256 s (``flow_rate``), int64."""
    r = (np.asarray(h, dtype=np.int64) >> 4) & 15
    m = 16 + 5 * (r & 7)
    return np.where(r & 8, -m, m)


def flow_turns(h: np.ndarray, time: float) -> np.ndarray:
    """Rotation angle in turns, wrapped to [0, 1) (``flow_turns``; time wrapped first)."""
    t = wrap_time(time)
    m = flow_rate(h)
    ti = math.floor(t)
    whole = ((ti * m) & 255) / 256.0
    return np.mod(whole + (t - ti) * m / 256.0, 1.0)


def flow_grad2(h: np.ndarray, time: float) -> np.ndarray:
    """``noise_grad2(h)`` rotated by 2 pi turns -> (N, 2)."""
    a = 2.0 * math.pi * flow_turns(h, time)
    c, s = np.cos(a), np.sin(a)
    g = ref_hash.grad2(h)
    return np.stack([c * g[:, 0] - s * g[:, 1], s * g[:, 0] + c * g[:, 1]], axis=1)


def wrap_times(t: float | np.ndarray) -> np.ndarray:
    """:func:`wrap_time` of every element (float64 array; the same values, element-wise)."""
    w = np.fmod(np.asarray(t, dtype=np.float64), FLOW_PERIOD)
    w = np.where(w < 0.0, w + FLOW_PERIOD, w)
    return np.where(w >= FLOW_PERIOD, 0.0, w)


def flow_turns_at(h: np.ndarray, times: float | np.ndarray) -> np.ndarray:
    """:func:`flow_turns` with one time per hash (or one for all), the GLSL ``flow_turns_at``
    (equal to :func:`flow_turns` wherever the times are equal)."""
    t = wrap_times(times)
    m = flow_rate(h)
    ti = np.floor(t)
    whole = ((ti.astype(np.int64) * m) & 255) / 256.0
    return np.mod(whole + (t - ti) * m / 256.0, 1.0)


def _rotate3(h: np.ndarray, turns: np.ndarray) -> np.ndarray:
    g0 = ref_hash.grad3(h)
    n = (g0 == 0.0).astype(np.float64)
    k = ((np.asarray(h, dtype=np.uint64) * np.uint64(PLANE_MULTIPLIER)) & np.uint64(0xFFFFFFFF))
    cs = _PLANES[(k >> np.uint64(30)).astype(np.int64)]
    v = cs[:, :1] * np.cross(n, g0) + (cs[:, 1:] * _SQRT2) * n
    a = 2.0 * math.pi * turns
    return np.cos(a)[:, None] * g0 + np.sin(a)[:, None] * v


def flow_grad3(h: np.ndarray, time: float) -> np.ndarray:
    """``noise_grad3(h)`` rotated within its per-point plane by 2 pi turns -> (N, 3)."""
    return _rotate3(h, flow_turns(h, time))


def flow_grad3_at(h: np.ndarray, times: float | np.ndarray) -> np.ndarray:
    """:func:`flow_grad3` with one time per hash (GLSL ``flow_grad3_at``)."""
    return _rotate3(h, flow_turns_at(h, times))


def _flow(points: np.ndarray, dim: int,
          gradient: Callable[[np.ndarray], np.ndarray]) -> np.ndarray:
    """Flow noise before scaling: improved-Perlin blend of the rotating gradients."""
    p = as_points(points, dim)
    pf = np.floor(p)
    i0 = lattice_cell(pf)
    return lattice_blend(i0, wrap32(i0 + 1), p - pf, fade5(p - pf), gradient)


def flow2(points: np.ndarray, seed: int = 0, hash: int = DEFAULT_HASH,
          time: float = 0.0) -> np.ndarray:
    """2D flow noise at points (N, 2) and ``time`` seconds -> (N,), |n| <= 1."""
    return FLOW2_SCALE * _flow(points, 2, lambda c: flow_grad2(ref_hash.hash2(c, seed, hash), time))


def flow3(points: np.ndarray, seed: int = 0, hash: int = DEFAULT_HASH,
          time: float = 0.0) -> np.ndarray:
    """3D flow noise at points (N, 3) and ``time`` seconds -> (N,), |n| <= 1."""
    return FLOW3_SCALE * _flow(points, 3, lambda c: flow_grad3(ref_hash.hash3(c, seed, hash), time))


def flow3_grad(points: np.ndarray, seed: int = 0, hash: int = DEFAULT_HASH,
               time: float | np.ndarray = 0.0,
               shift: tuple[int, int, int] | np.ndarray | None = None) -> np.ndarray:
    """flow3 and its analytic gradient at points (N, 3) -> (N, 4): value, d/dx, d/dy, d/dz
    (GLSL ``flow3_grad``; ``flow3_grad_at(p, time, shift)`` with ``time`` one per point and
    ``shift`` (3,) or (N, 3) ints added to the lattice cell before hashing, wrapped like GLSL
    int arithmetic: the field of p + shift without rounding the shifted point).

    The value is :func:`flow3`'s, bit for bit (the same blend in the same order). The gradient
    of ``sum_c W_c(u) (g_c . d_c)`` is the same blend of the corner gradients ``g_c`` plus
    ``fade'(f) = 30 f^2 (f - 1)^2`` times the blend of the corner values' differences along
    each axis (lattice_blend's x, then y, then z order).
    """
    p = as_points(points, 3)
    pf = np.floor(p)
    i0 = lattice_cell(pf)
    if shift is not None:
        i0 = wrap32(i0 + np.asarray(shift, dtype=np.int64))
    i1 = wrap32(i0 + 1)
    f = p - pf
    g = f - 1.0
    u = fade5(f)
    du = 30.0 * f * f * g * g
    times = np.broadcast_to(np.asarray(time, dtype=np.float64), (len(p),))
    grads, values = [], []
    for bits in range(8):      # corner bits: x = bit 0, y = bit 1, z = bit 2 (lattice_blend)
        sel = [(bits >> k) & 1 for k in range(3)]
        c = np.stack([(i1 if s else i0)[:, k] for k, s in enumerate(sel)], axis=1)
        d = np.stack([(g if s else f)[:, k] for k, s in enumerate(sel)], axis=1)
        gc = (flow_grad3(ref_hash.hash3(c, seed, hash), float(time)) if np.ndim(time) == 0
              else flow_grad3_at(ref_hash.hash3(c, seed, hash), times))
        grads.append(gc)
        values.append(np.sum(gc * d, axis=1))
    n000, n100, n010, n110, n001, n101, n011, n111 = values
    x00, x10 = lerp(u[:, 0], n000, n100), lerp(u[:, 0], n010, n110)
    x01, x11 = lerp(u[:, 0], n001, n101), lerp(u[:, 0], n011, n111)
    y0, y1 = lerp(u[:, 1], x00, x10), lerp(u[:, 1], x01, x11)
    value = lerp(u[:, 2], y0, y1)
    blend = grads
    for axis in range(3):
        w = u[:, axis:axis + 1]
        blend = [lerp(w, blend[k], blend[k + 1]) for k in range(0, len(blend), 2)]
    grad = blend[0].copy()
    grad[:, 0] += du[:, 0] * lerp(u[:, 2], lerp(u[:, 1], n100 - n000, n110 - n010),
                                  lerp(u[:, 1], n101 - n001, n111 - n011))
    grad[:, 1] += du[:, 1] * lerp(u[:, 2], x10 - x00, x11 - x01)
    grad[:, 2] += du[:, 2] * (y1 - y0)
    return FLOW3_SCALE * np.column_stack([value, grad])


def flow3_at(points: np.ndarray, seed: int = 0, hash: int = DEFAULT_HASH,
             time: float | np.ndarray = 0.0) -> np.ndarray:
    """:func:`flow3` with ``time`` one per point (or one for all: then :func:`flow3` itself;
    per point the same values wherever the times are equal, see :func:`flow_turns_at`)."""
    if np.ndim(time) == 0:
        return flow3(points, seed, hash, float(time))
    times = np.asarray(time, dtype=np.float64)
    return FLOW3_SCALE * _flow(points, 3,
                               lambda c: flow_grad3_at(ref_hash.hash3(c, seed, hash), times))


def flow_turbulence3(points: np.ndarray, seed: int = 0, hash: int = DEFAULT_HASH,
                     time: float | np.ndarray = 0.0,
                     weights: Sequence[float] = DEFAULT_WEIGHTS, lacunarity: float = 2.0,
                     octaves: float | None = None,
                     octave_point: Callable[[np.ndarray, float], np.ndarray] | None = None
                     ) -> np.ndarray:
    """Abs-sum turbulence of 3D flow noise at points (N, 3) and ``time`` seconds (one for all,
    or one per point) -> (N,) in [0, sum w]: ``sum_i w_i fade_i |flow3(p f_i, time)|`` (the
    GLSL ``flow_turbulence3``; octaves, and ``octave_point``, as
    :func:`noisefx.noise.ref_fractal.octave_sum`)."""
    def octave(q: np.ndarray, seed: int, hash: int) -> np.ndarray:
        return flow3_at(q, seed, hash, time)

    return octave_sum(points, octave, seed=seed, hash=hash, weights=weights,
                      lacunarity=lacunarity, octaves=octaves, absolute=True,
                      octave_point=octave_point)


ENTRIES: list[NoiseFunction] = [
    NoiseFunction("flow2", 2, 1, "lib/noise/flow.glsl", "flow2(p)", flow2, frozenset({"time"}),
                  doc="2D flow noise: Perlin gradients rotating with time (wrap_time!), |n| <= 1",
                  lattice="cube"),
    NoiseFunction("flow3", 3, 1, "lib/noise/flow.glsl", "flow3(p)", flow3, frozenset({"time"}),
                  doc="3D flow noise: gradients rotating in per-point planes, |n| <= 1",
                  lattice="cube"),
    NoiseFunction("flow3_grad", 3, 4, "lib/noise/flow.glsl", "flow3_grad(p)", flow3_grad,
                  frozenset({"time"}),
                  doc="flow3 and its analytic gradient (value, dx, dy, dz); "
                      "flow3_grad_at(p, time, shift) in GLSL",
                  lattice="cube"),
    NoiseFunction("flow_turbulence3", 3, 1, "lib/noise/flow_turbulence.glsl",
                  "flow_turbulence3(p)", flow_turbulence3, FRACTAL_PARAMS | {"time"},
                  doc="sum of weighted |flow3| octaves at one time (the fire's flow variant)",
                  lattice="cube", unsigned=True),
]
