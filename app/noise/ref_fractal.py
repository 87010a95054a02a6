"""float64 twins of ``glsl/lib/noise/fractal.glsl``: turbulence (abs-sum) and fBm (signed sum).

``sum_i w_i * fade_i * N(p * f_i)`` for octaves i = 0..15 with N = simplex3 / simplex4,
``fade_i = clamp(octaves - i, 0, 1)`` (octave floor(octaves) fades in continuously with
fract(octaves); octaves past the count are skipped), ``f_0 = 1, f_{i+1} = f_i * lacunarity``.
turbulence uses |N|, fbm uses N. Range: [0, sum_i |w_i| fade_i] resp. +-that sum.

Each octave's coordinate ``p * f_i`` is rounded to float32 exactly like the GPU's (which forms it
with ``precise`` float32 math): with a non-power-of-two lacunarity the high octaves live at
coordinates where float32 keeps few fraction bits, so the function itself is defined on those
float32 coordinates. For lacunarity 2 (the default) the product is exact and nothing is rounded.
The frequency sequence is accumulated in float32 too. No per-octave offset is added.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from app.noise.params import DEFAULT_HASH, DEFAULT_WEIGHTS, MAX_OCTAVES
from app.noise.ref_simplex import simplex3, simplex4
from app.noise.registry import NoiseFunction

FRACTAL_PARAMS = frozenset({"weights", "lacunarity", "octaves"})


def octave_sum(points: np.ndarray, noise: Callable[..., np.ndarray], *, seed: int = 0,
               hash: int = DEFAULT_HASH, weights: Sequence[float] = DEFAULT_WEIGHTS,
               lacunarity: float = 2.0, octaves: float | None = None,
               absolute: bool = False,
               octave_point: Callable[[np.ndarray, float], np.ndarray] | None = None
               ) -> np.ndarray:
    """``sum_i w_i fade_i N(p f_i)`` (``|N|`` when ``absolute``) of (N, dim) points.

    ``octave_point(p, f_i)`` forms each octave's coordinate; by default ``p * f_i`` rounded to
    float32 as the GPU does (:mod:`app.analysis.precision` passes a float64 version instead).
    """
    p = np.asarray(points, dtype=np.float64)
    w = np.zeros(MAX_OCTAVES, dtype=np.float32)
    w[: len(weights)] = np.asarray(weights, dtype=np.float32)
    count = np.float32(len(weights) if octaves is None else octaves)
    lac = np.float32(lacunarity)
    freq = np.float32(1.0)
    total = np.zeros(len(p))
    for i in range(MAX_OCTAVES):
        if np.float32(i) >= count:
            break
        # weight with the fractional fade-in, float32 octave coordinate
        weight = float(w[i]) * float(np.clip(count - np.float32(i), 0.0, 1.0))
        q = (octave_point(p, float(freq)) if octave_point is not None
             else (p * float(freq)).astype(np.float32).astype(np.float64))
        n = noise(q, seed=seed, hash=hash)
        total += weight * (np.abs(n) if absolute else n)
        freq = np.float32(freq * lac)
    return total


def _family(noise: Callable[..., np.ndarray], absolute: bool, name: str, doc: str
            ) -> Callable[..., np.ndarray]:
    def twin(points: np.ndarray, seed: int = 0, hash: int = DEFAULT_HASH,
             weights: Sequence[float] = DEFAULT_WEIGHTS, lacunarity: float = 2.0,
             octaves: float | None = None) -> np.ndarray:
        return octave_sum(points, noise, seed=seed, hash=hash, weights=weights,
                          lacunarity=lacunarity, octaves=octaves, absolute=absolute)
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

_INC = "lib/noise/fractal.glsl"
ENTRIES: list[NoiseFunction] = [
    NoiseFunction("turbulence3", 3, 1, _INC, "turbulence3(p)", turbulence3, FRACTAL_PARAMS,
                  unsigned=True, doc="sum of weighted |simplex3| octaves (NoiseOctaves block)"),
    NoiseFunction("turbulence4", 4, 1, _INC, "turbulence4(p)", turbulence4, FRACTAL_PARAMS,
                  unsigned=True, doc="sum of weighted |simplex4| octaves (fire: time as w)"),
    NoiseFunction("fbm3", 3, 1, _INC, "fbm3(p)", fbm3, FRACTAL_PARAMS,
                  doc="signed fBm: sum of weighted simplex3 octaves"),
    NoiseFunction("fbm4", 4, 1, _INC, "fbm4(p)", fbm4, FRACTAL_PARAMS,
                  doc="signed fBm: sum of weighted simplex4 octaves"),
]
