"""The float64 twin of ``glsl/landscape/common.glsl``'s level-of-detail rules: the same
formulas (tests compare them; the pass computes its uniforms with them, and the evaluation
stage's twin, :mod:`.tese`, its octave counts).

* Tessellation: an edge's level is the projected diameter of the sphere around it (centre the
  edge's midpoint, diameter its length; both from the two endpoints only, so the two patches
  sharing an edge always agree) divided by the target triangle size:
  ``level = focal_px * |b - a| / |(a + b) / 2| / target_px``, clamped to [1, max_level]. The
  distance is the Euclidean one, not view depth, so turning the camera never changes a level.
* Octaves: octave i has wavelength ``scale / lacunarity^i`` metres; at distance d it spans
  ``focal_px * scale / (lacunarity^i d)`` pixels. Octaves are kept while that is at least
  ``octave_px``: ``count(d) = log_lac(focal_px * scale / (d * octave_px)) + 1``, clamped to
  [min_octaves, octaves]. The count is fractional and the fractal sum fades octave
  ``floor(count)`` in with its fraction, so the height is continuous in d (no pop).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from noisefx.passes.camera import focal_px as focal_px  # the LOD formulas' focal length


def edge_level(a: np.ndarray, b: np.ndarray, focal: float, target_px: float,
               max_level: float) -> np.ndarray:
    """Tessellation level of edges from camera-relative endpoints ``a``, ``b`` (..., 3)."""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    centre = np.linalg.norm(0.5 * (a + b), axis=-1)
    px = focal * np.linalg.norm(b - a, axis=-1) / np.maximum(centre, 1e-4)
    return np.clip(px / target_px, 1.0, max_level)


def octave_count(distance: np.ndarray, *, scale: float, focal: float, octave_px: float,
                 lacunarity: float, lo: float, hi: float) -> np.ndarray:
    """Fractional octave count at view distance ``distance`` (metres)."""
    d = np.maximum(np.asarray(distance, dtype=np.float64), 1e-3)
    n = np.log2(focal * scale / (d * octave_px)) / math.log2(lacunarity) + 1.0
    return np.clip(n, lo, hi)


def octave_constant(scale: float, focal: float, octave_px: float) -> float:
    """``focal * scale / octave_px``: what the shaders divide by the distance (u_octave_k)."""
    return focal * scale / octave_px


def height_bounds(weights: Sequence[float], octaves: float, absolute: bool
                  ) -> tuple[float, float]:
    """(lowest, highest) value of the fractal sum with these weights and octave count, in
    units of the height scale (|simplex2| <= 1; octave i weighs clamp(octaves - i, 0, 1))."""
    lo = hi = 0.0
    for i, w in enumerate(weights):
        fade = min(max(octaves - i, 0.0), 1.0)
        if fade <= 0.0:
            break
        if absolute:                 # |n| in [0, 1]: a negative weight pulls down
            lo += min(w, 0.0) * fade
            hi += max(w, 0.0) * fade
        else:
            lo -= abs(w) * fade
            hi += abs(w) * fade
    return lo, hi
