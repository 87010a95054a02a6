"""Empty-space skipping for the fire march: where a sample cannot be anything but empty.

A sample at local height ``y`` and radius ``rho`` looks the profile up at
``(rho, v)`` with ``v = y - roughness * turb * sqrt(y)`` and ``0 <= turb <= sum |w_i|``,
so ``v`` lies in ``[y - D(y), y]`` (``D(y) = roughness * sum|w| * sqrt(y)``; ``v < 0``
reads the base row). The occupancy texel ``(X, Y)`` holds the largest profile alpha the
bilinear lookup can see from any point of that texel: over columns ``X - 1 .. X + 1`` and the
rows that ``[y - D(y), y]`` can reach from the texel's height range, one row of margin each
side. Where it is 0 the shader skips the sample before evaluating any noise; the result is
unchanged (the skipped samples had density 0 exactly).
"""

from __future__ import annotations

import numpy as np


def occupancy(alpha: np.ndarray, roughness: float, max_turbulence: float) -> np.ndarray:
    """The occupancy grid (same shape as ``alpha``: rows bottom-up, float32) of a profile's
    alpha channel for a fire with ``roughness`` and turbulence bounded by ``max_turbulence``."""
    a = np.asarray(alpha, dtype=np.float32)
    rows = a.shape[0]
    # columns: a texel's bilinear footprint reaches one column either side
    wide = a.copy()
    wide[:, 1:] = np.maximum(wide[:, 1:], a[:, :-1])
    wide[:, :-1] = np.maximum(wide[:, :-1], a[:, 1:])
    # rows: running max from the bottom, so prefix[k] = max over rows 0..k
    out = np.zeros_like(a)
    y_top = (np.arange(rows) + 1.0) / rows                 # top of each texel row
    reach = roughness * max_turbulence * np.sqrt(y_top)
    lo = np.floor((np.arange(rows) / rows - reach) * rows).astype(int) - 1
    hi = np.minimum(np.arange(rows) + 1, rows - 1)
    lo = np.clip(lo, 0, rows - 1)
    for y in range(rows):
        out[y] = wide[lo[y]: hi[y] + 1].max(axis=0)
    return out


def radius_bound(alpha: np.ndarray) -> float:
    """The largest radius (fraction of the profile's width) the bilinear lookup sees non-zero
    alpha at: the right edge of the last non-empty column plus one texel."""
    cols = np.nonzero(np.asarray(alpha).max(axis=0) > 0.0)[0]
    if cols.size == 0:
        return 0.0
    return min(1.0, (cols[-1] + 2.0) / alpha.shape[1])
