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
float32 coordinates. For lacunarity 2 (the default) the product is exact and nothing is rounded.
The frequency sequence is accumulated in float32 too. No per-octave offset is added.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from noisefx.noise.params import DEFAULT_HASH, DEFAULT_WEIGHTS, MAX_OCTAVES
from noisefx.noise.ref_simplex import simplex2, simplex2_grad, simplex3, simplex4
from noisefx.noise.registry import NoiseFunction

FRACTAL_PARAMS = frozenset({"weights", "lacunarity", "octaves"})


def octave_sum(points: np.ndarray, noise: Callable[..., np.ndarray], *, seed: int = 0,
               hash: int = DEFAULT_HASH, weights: Sequence[float] = DEFAULT_WEIGHTS,
               lacunarity: float = 2.0, octaves: float | None = None,
               absolute: bool = False,
               octave_point: Callable[[np.ndarray, float], np.ndarray] | None = None,
               count: float | None = None, gradient: bool = False) -> np.ndarray:
    """``sum_i w_i fade_i N(p f_i)`` (``|N|`` when ``absolute``) of (N, dim) points.

    ``octave_point(p, f_i)`` forms each octave's coordinate; by default ``p * f_i`` rounded to
    float32 as the GPU does (:mod:`noisefx.analysis.precision` passes a float64 version instead).
    ``count``: the GLSL 2D sums' level-of-detail argument; the sum runs over
    ``c = min(count, octaves)`` (float32) octaves, fading with ``clamp(c - i, 0, 1)``.
    ``gradient``: ``noise`` returns (N, 1 + dim) value and gradient (e.g. simplex2_grad) and
    the result is (N, 1 + dim): the sum and its gradient with respect to p (each octave's
    gradient times f_i; ``sign(N)`` times it when ``absolute``).
    """
    p = np.asarray(points, dtype=np.float64)
    w = np.zeros(MAX_OCTAVES, dtype=np.float32)
    w[: len(weights)] = np.asarray(weights, dtype=np.float32)
    total_count = np.float32(len(weights) if octaves is None else octaves)
    if count is not None:
        total_count = np.minimum(np.float32(count), total_count)
    lac = np.float32(lacunarity)
    freq = np.float32(1.0)
    total = np.zeros((len(p), 1 + p.shape[1]) if gradient else len(p))
    for i in range(MAX_OCTAVES):
        if np.float32(i) >= total_count:
            break
        # weight with the fractional fade-in, float32 octave coordinate
        weight = float(w[i]) * float(np.clip(total_count - np.float32(i), 0.0, 1.0))
        q = (octave_point(p, float(freq)) if octave_point is not None
             else (p * float(freq)).astype(np.float32).astype(np.float64))
        n = noise(q, seed=seed, hash=hash)
        if gradient:
            if absolute:     # |N| and sign(N) grad N: zero value and gradient where N == 0
                n = n * np.sign(n[:, :1])
            total += weight * np.column_stack([n[:, 0], float(freq) * n[:, 1:]])
        else:
            total += weight * (np.abs(n) if absolute else n)
        freq = np.float32(freq * lac)
    return total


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
]
