"""float64 twins of ``glsl/lib/noise/fractal.glsl`` and ``fractal2d.glsl``: turbulence (abs-sum)
and fBm (signed sum), the 2D ones also with their analytic gradient.

``sum_i w_i * fade_i * N(p * f_i)`` for octaves i = 0..15 with N = simplex2 / simplex3 /
simplex4, ``fade_i = clamp(octaves - i, 0, 1)`` (octave floor(octaves) fades in continuously with
fract(octaves); octaves past the count are skipped), ``f_0 = 1, f_{i+1} = f_i * lacunarity``.
turbulence uses |N|, fbm uses N. Range: [0, sum_i |w_i| fade_i] resp. +-that sum.
The 2D GLSL sums also take a caller's (level-of-detail) count and use ``min(count, octaves)``
(:func:`noise_octaves2`; fbm2 / turbulence2 pass 16, i.e. the block's count). Their gradient
variants return (N, 3): the sum and ``d/dp = sum_i w_i fade_i f_i grad N(p f_i)``, with
``sign(N) grad N`` for turbulence (0 where N == 0).

Each octave's coordinate ``p * f_i`` is rounded to float32 exactly like the GPU's (which forms it
with ``precise`` float32 math): with a non-power-of-two lacunarity the high octaves live at
coordinates where float32 keeps few fraction bits, so the function itself is defined on those
float32 coordinates. For lacunarity 2 (the default) the product is exact. The frequency
sequence is accumulated in float32 too. Octave i is shifted by a fixed vector ``s_i``
(:func:`noisefx.noise.params.octave_shifts`; none for octave 0): ``N(p f_i + s_i)``, with
``p f_i + s_i`` rounded to float32 as the GPU's ``precise`` sum (it rounds wherever the sum
needs more than float32's 24 bits, e.g. |p f_i| >= 2^16 with the shift's 1/256 steps).

:func:`damped_sum` (``fbm2_damped``, ``fbm2_damped_grad``, :func:`noise_octaves2_damped`): the
derivative-damped fBm of 2D simplex octaves, with its exact gradient.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence

import numpy as np

from noisefx.noise.params import (
    DEFAULT_HASH,
    DEFAULT_WEIGHTS,
    MAX_COORD,
    MAX_OCTAVES,
    octave_shifts,
)
from noisefx.noise.ref_hash import grad2, hash2
from noisefx.noise.ref_simplex import (
    RADIUS2,
    SCALE,
    SKEW,
    UNSKEW,
    simplex2,
    simplex2_grad,
    simplex3,
    simplex4,
    simplex_corners,
)
from noisefx.noise.registry import NoiseFunction

FRACTAL_PARAMS = frozenset({"weights", "lacunarity", "octaves"})
# k in the damped fBm's 1 / (1 + k |d|^2) (GLSL NOISE_DAMPING): one octave alone is damped by its
# own slope to ~0.4 on average (E |grad simplex2|^2 = 13.3; with k = 1 to ~0.07, a flat plain)
DAMPING = 0.125


def _octaves(p: np.ndarray, weights: Sequence[float], lacunarity: float,
             octaves: float | None, count: float | None,
             octave_point: Callable[[np.ndarray, float], np.ndarray] | None
             ) -> Iterator[tuple[float, float, np.ndarray]]:
    """(weight with the fade, f_i, coordinate) of every octave the GPU's loop evaluates: the
    float32 count, frequencies and weights, and ``p * f_i + shift_i`` rounded to float32 as
    the ``precise`` product and sum (or ``octave_point(p, f_i) + shift_i`` in float64)."""
    w = np.zeros(MAX_OCTAVES, dtype=np.float32)
    w[: len(weights)] = np.asarray(weights, dtype=np.float32)
    total_count = np.float32(len(weights) if octaves is None else octaves)
    if count is not None:
        total_count = np.minimum(np.float32(count), total_count)
    shifts = octave_shifts(p.shape[1])
    lac = np.float32(lacunarity)
    freq = np.float32(1.0)
    for i in range(MAX_OCTAVES):
        if np.float32(i) >= total_count:
            break
        weight = float(w[i]) * float(np.clip(total_count - np.float32(i), 0.0, 1.0))
        if octave_point is not None:
            q = octave_point(p, float(freq)) + shifts[i]
        else:
            q = ((p * float(freq)).astype(np.float32)
                 + shifts[i].astype(np.float32)).astype(np.float64)
        yield weight, float(freq), q
        freq = np.float32(freq * lac)


def octave_sum(points: np.ndarray, noise: Callable[..., np.ndarray], *, seed: int = 0,
               hash: int = DEFAULT_HASH, weights: Sequence[float] = DEFAULT_WEIGHTS,
               lacunarity: float = 2.0, octaves: float | None = None,
               absolute: bool = False,
               octave_point: Callable[[np.ndarray, float], np.ndarray] | None = None,
               count: float | None = None, gradient: bool = False) -> np.ndarray:
    """``sum_i w_i fade_i N(p f_i + s_i)`` (``|N|`` when ``absolute``) of (N, dim) points,
    ``s_i`` the octave's fixed shift (:func:`~noisefx.noise.params.octave_shifts`).

    ``octave_point(p, f_i)`` forms each octave's coordinate (the shift is added to it in
    float64); by default ``p * f_i + s_i`` rounded to float32 as the GPU does
    (:mod:`noisefx.analysis.precision` passes a float64 version instead).
    ``count``: the GLSL 2D sums' level-of-detail argument; the sum runs over
    ``c = min(count, octaves)`` (float32) octaves, fading with ``clamp(c - i, 0, 1)``.
    ``gradient``: ``noise`` returns (N, 1 + dim) value and gradient (e.g. simplex2_grad) and
    the result is (N, 1 + dim): the sum and its gradient with respect to p (each octave's
    gradient times f_i; ``sign(N)`` times it when ``absolute``).
    """
    p = np.asarray(points, dtype=np.float64)
    total = np.zeros((len(p), 1 + p.shape[1]) if gradient else len(p))
    for weight, freq, q in _octaves(p, weights, lacunarity, octaves, count, octave_point):
        n = noise(q, seed=seed, hash=hash)
        if gradient:
            if absolute:     # |N| and sign(N) grad N: zero value and gradient where N == 0
                n = n * np.sign(n[:, :1])
            total += weight * np.column_stack([n[:, 0], freq * n[:, 1:]])
        else:
            total += weight * (np.abs(n) if absolute else n)
    return total


def simplex2_hessian(points: np.ndarray, seed: int = 0, hash: int = DEFAULT_HASH
                     ) -> np.ndarray:
    """(N, 6): 2D simplex noise, its gradient and its Hessian (xx, xy, yy) (the GLSL's
    ``noise_simplex2_hessian``). Per corner, with ``t = 0.5 - |x|^2 > 0``:
    ``d^2/dx_k dx_l [t^4 (g.x)] = -8 t^3 (x_k g_l + g_k x_l) + 48 t^2 (g.x) x_k x_l
    - 8 t^3 (g.x) delta_kl``."""
    p = np.clip(np.asarray(points, dtype=np.float64), -MAX_COORD, MAX_COORD)
    f, g = SKEW[2], UNSKEW[2]
    skewed = p + f * p.sum(axis=1, keepdims=True)
    cell = np.floor(skewed)
    u = skewed - cell
    x0 = u - g * u.sum(axis=1, keepdims=True)
    out = np.zeros((len(p), 6))
    for k, o in enumerate(simplex_corners(u)):
        xk = x0 - o + k * g
        gk = grad2(hash2(cell.astype(np.int64) + o, seed, hash))
        t = np.maximum(RADIUS2 - np.einsum("ij,ij->i", xk, xk), 0.0)
        gx = np.einsum("ij,ij->i", gk, xk)
        t2, t3 = t * t, t * t * t
        out[:, 0] += t3 * t * gx
        out[:, 1:3] += (t3 * t)[:, None] * gk - (8.0 * t3 * gx)[:, None] * xk
        for col, (a, b) in zip((3, 4, 5), ((0, 0), (0, 1), (1, 1)), strict=True):
            out[:, col] += (-8.0 * t3 * (xk[:, a] * gk[:, b] + gk[:, a] * xk[:, b])
                            + 48.0 * t2 * gx * xk[:, a] * xk[:, b]
                            - (8.0 * t3 * gx if a == b else 0.0))
    return SCALE[2] * out


def damped_sum(points: np.ndarray, *, seed: int = 0, hash: int = DEFAULT_HASH,
               weights: Sequence[float] = DEFAULT_WEIGHTS, lacunarity: float = 2.0,
               octaves: float | None = None,
               octave_point: Callable[[np.ndarray, float], np.ndarray] | None = None,
               count: float | None = None, gradient: bool = False) -> np.ndarray:
    """Derivative-damped fBm of 2D simplex octaves (Quilez): ``sum_i w_i n_i / (1 + k |d_i|^2)``
    with ``d_i = sum_{j <= i} w_j f_j grad n_j``, the gradient of the plain fBm summed so far
    (octave i included; ``w`` with the fade), ``k`` = :data:`DAMPING`, so steep slopes damp the
    later octaves.

    ``gradient``: (N, 3), the sum and its exact gradient ``sum_i w_i (f_i s_i grad n_i - 2 k n_i
    s_i^2 J_i d_i)``, ``s_i = 1 / (1 + k |d_i|^2)``, ``J_i = sum_{j <= i} w_j f_j^2 H n_j`` (the
    plain sum's Hessian). Arguments as :func:`octave_sum`'s. |sum| <= sum_i |w_i| fade_i.
    """
    p = np.asarray(points, dtype=np.float64)
    total = np.zeros((len(p), 3))
    d = np.zeros((len(p), 2))
    jac = np.zeros((len(p), 3))          # xx, xy, yy
    for weight, freq, q in _octaves(p, weights, lacunarity, octaves, count, octave_point):
        n = simplex2_hessian(q, seed=seed, hash=hash)
        d += (weight * freq) * n[:, 1:3]
        jac += (weight * freq * freq) * n[:, 3:]
        s = 1.0 / (1.0 + DAMPING * np.einsum("ij,ij->i", d, d))
        jd = np.column_stack([jac[:, 0] * d[:, 0] + jac[:, 1] * d[:, 1],
                              jac[:, 1] * d[:, 0] + jac[:, 2] * d[:, 1]])
        total[:, 0] += weight * n[:, 0] * s
        total[:, 1:] += weight * ((freq * s)[:, None] * n[:, 1:3]
                                  - (2.0 * DAMPING * n[:, 0] * s * s)[:, None] * jd)
    return total if gradient else total[:, 0]


def exact_octave_point(p: np.ndarray, frequency: float) -> np.ndarray:
    """``p * f_i`` in float64: an octave coordinate as a far-origin path gives it (the GPU adds
    a small float32 remainder to an exact lattice cell, so no large float32 is ever formed),
    for :func:`octave_sum`'s ``octave_point``."""
    return p * frequency


def noise_octaves2(points: np.ndarray, count: float, absolute: bool = False,
                   gradient: bool = False, *, seed: int = 0, hash: int = DEFAULT_HASH,
                   weights: Sequence[float] = DEFAULT_WEIGHTS, lacunarity: float = 2.0,
                   octaves: float | None = None) -> np.ndarray:
    """Twin of GLSL ``noise_octaves2(p, count, absolute)`` (``gradient``: of
    ``noise_octaves2_grad``, (N, 3)): the 2D sum over ``min(count, octaves)`` octaves."""
    return octave_sum(points, simplex2_grad if gradient else simplex2, seed=seed, hash=hash,
                      weights=weights, lacunarity=lacunarity, octaves=octaves,
                      absolute=absolute, count=count, gradient=gradient)


def _family(noise: Callable[..., np.ndarray], absolute: bool, name: str, doc: str,
            gradient: bool = False) -> Callable[..., np.ndarray]:
    def twin(points: np.ndarray, seed: int = 0, hash: int = DEFAULT_HASH,
             weights: Sequence[float] = DEFAULT_WEIGHTS, lacunarity: float = 2.0,
             octaves: float | None = None,
             octave_point: Callable[[np.ndarray, float], np.ndarray] | None = None
             ) -> np.ndarray:
        return octave_sum(points, noise, seed=seed, hash=hash, weights=weights,
                          lacunarity=lacunarity, octaves=octaves, absolute=absolute,
                          gradient=gradient, octave_point=octave_point)
    twin.__name__ = twin.__qualname__ = name
    twin.__doc__ = doc
    return twin


turbulence3 = _family(simplex3, True, "turbulence3",
                      "Abs-sum turbulence of 3D simplex noise, (N, 3) -> (N,) in [0, sum w].")
turbulence4 = _family(simplex4, True, "turbulence4",
                      "Abs-sum turbulence of 4D simplex noise, (N, 4) -> (N,) in [0, sum w].")
fbm3 = _family(simplex3, False, "fbm3",
               "Signed fBm of 3D simplex noise, (N, 3) -> (N,) in [-sum w, sum w].")
fbm4 = _family(simplex4, False, "fbm4",
               "Signed fBm of 4D simplex noise, (N, 4) -> (N,) in [-sum w, sum w].")
turbulence2 = _family(simplex2, True, "turbulence2",
                      "Abs-sum turbulence of 2D simplex noise, (N, 2) -> (N,) in [0, sum w].")
fbm2 = _family(simplex2, False, "fbm2",
               "Signed fBm of 2D simplex noise, (N, 2) -> (N,) in [-sum w, sum w].")
turbulence2_grad = _family(simplex2_grad, True, "turbulence2_grad",
                           "turbulence2 and its gradient, (N, 2) -> (N, 3): (sum, d/dx, d/dy).",
                           gradient=True)
fbm2_grad = _family(simplex2_grad, False, "fbm2_grad",
                    "fbm2 and its gradient, (N, 2) -> (N, 3): (sum, d/dx, d/dy).",
                    gradient=True)

def _damped(name: str, doc: str, gradient: bool) -> Callable[..., np.ndarray]:
    def twin(points: np.ndarray, seed: int = 0, hash: int = DEFAULT_HASH,
             weights: Sequence[float] = DEFAULT_WEIGHTS, lacunarity: float = 2.0,
             octaves: float | None = None,
             octave_point: Callable[[np.ndarray, float], np.ndarray] | None = None
             ) -> np.ndarray:
        return damped_sum(points, seed=seed, hash=hash, weights=weights,
                          lacunarity=lacunarity, octaves=octaves, octave_point=octave_point,
                          gradient=gradient)
    twin.__name__ = twin.__qualname__ = name
    twin.__doc__ = doc
    return twin


fbm2_damped = _damped("fbm2_damped", "Derivative-damped fBm of 2D simplex noise (damped_sum), "
                      "(N, 2) -> (N,) in [-sum w, sum w].", gradient=False)
fbm2_damped_grad = _damped("fbm2_damped_grad", "fbm2_damped and its exact gradient, (N, 2) -> "
                           "(N, 3): (sum, d/dx, d/dy).", gradient=True)


def noise_octaves2_damped(points: np.ndarray, count: float, gradient: bool = False, *,
                          seed: int = 0, hash: int = DEFAULT_HASH,
                          weights: Sequence[float] = DEFAULT_WEIGHTS, lacunarity: float = 2.0,
                          octaves: float | None = None) -> np.ndarray:
    """Twin of GLSL ``noise_octaves2_damped(p, count)`` (``gradient``: of
    ``noise_octaves2_damped_grad``, (N, 3)): over ``min(count, octaves)`` octaves."""
    return damped_sum(points, seed=seed, hash=hash, weights=weights, lacunarity=lacunarity,
                      octaves=octaves, count=count, gradient=gradient)


_INC = "lib/noise/fractal.glsl"
_INC2 = "lib/noise/fractal2d.glsl"
ENTRIES: list[NoiseFunction] = [
    NoiseFunction("turbulence3", 3, 1, _INC, "turbulence3(p)", turbulence3, FRACTAL_PARAMS,
                  unsigned=True, doc="sum of weighted |simplex3| octaves (NoiseOctaves block)"),
    NoiseFunction("turbulence4", 4, 1, _INC, "turbulence4(p)", turbulence4, FRACTAL_PARAMS,
                  unsigned=True, doc="sum of weighted |simplex4| octaves (fire: time as w)"),
    NoiseFunction("fbm3", 3, 1, _INC, "fbm3(p)", fbm3, FRACTAL_PARAMS,
                  doc="signed fBm: sum of weighted simplex3 octaves"),
    NoiseFunction("fbm4", 4, 1, _INC, "fbm4(p)", fbm4, FRACTAL_PARAMS,
                  doc="signed fBm: sum of weighted simplex4 octaves"),
    NoiseFunction("turbulence2", 2, 1, _INC2, "turbulence2(p)", turbulence2, FRACTAL_PARAMS,
                  unsigned=True, doc="sum of weighted |simplex2| octaves (heightfields)"),
    NoiseFunction("fbm2", 2, 1, _INC2, "fbm2(p)", fbm2, FRACTAL_PARAMS,
                  doc="signed fBm: sum of weighted simplex2 octaves (heightfields)"),
    NoiseFunction("turbulence2_grad", 2, 3, _INC2, "turbulence2_grad(p)", turbulence2_grad,
                  FRACTAL_PARAMS, doc="turbulence2 and its analytic gradient (sum, dx, dy)"),
    NoiseFunction("fbm2_grad", 2, 3, _INC2, "fbm2_grad(p)", fbm2_grad, FRACTAL_PARAMS,
                  doc="fbm2 and its analytic gradient (sum, dx, dy)"),
    NoiseFunction("fbm2_damped", 2, 1, _INC2, "fbm2_damped(p)", fbm2_damped, FRACTAL_PARAMS,
                  doc="derivative-damped fBm: the slope summed so far damps later octaves "
                      "(sharp ridges, smooth valleys; heightfields)"),
    NoiseFunction("fbm2_damped_grad", 2, 3, _INC2, "fbm2_damped_grad(p)", fbm2_damped_grad,
                  FRACTAL_PARAMS, doc="fbm2_damped and its exact gradient (sum, dx, dy)"),
]
