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
* The normal split (``normal_split = "auto"``): the triangle edge at distance d is what the
  edge rule gives an edge there, ``e(d) = d * target_px / focal_px`` clamped to
  [patch_size / max_level, patch_size] (level 1 to max_level; a uniform level: patch_size /
  level); octave i goes per vertex while its wavelength spans ``split_triangles`` such edges:
  ``split(d) = log_lac(scale / (split_triangles * e(d))) + 1``, clamped to [0, the normal's
  count at d]. Where the edges follow the distance, the octaves per pixel are a constant
  ``log_lac(split_triangles * target_px / normal_px)``; up close, where the edges stop
  shrinking (max_level), the per-vertex count stops growing and the per-pixel share grows.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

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


def split_edges(settings: Any, focal: float, max_level: float) -> tuple[float, float, float]:
    """(metres of triangle edge per metre of distance, smallest edge, largest edge) of the
    split's edge rule: ``e(d) = clamp(d * k, lo, hi)``. Rings: no largest edge (their outer
    patches never reach level 1 at the defaults; the finest ring's clamp is the smallest)."""
    s = settings
    if s.uniform_level > 0:
        edge = s.patch_size / min(float(s.uniform_level), max_level)
        return 0.0, edge, edge
    hi = s.patch_size if s.layout == "grid" else 1e30
    return s.target_px / focal, s.patch_size / max_level, hi


def split_count(distance: np.ndarray, settings: Any, focal: float, max_level: float,
                lacunarity: float) -> np.ndarray:
    """Octaves of the normal per vertex at ``distance`` (metres): the GPU's
    ``landscape_split`` (``glsl/landscape/common.glsl``), float64; 0 with the split off."""
    s = settings
    d = np.asarray(distance, dtype=np.float64)
    normal = (octave_count(d, scale=s.noise.scale, focal=focal, octave_px=s.normal_px,
                           lacunarity=lacunarity, lo=s.min_octaves, hi=s.octaves)
              if s.octave_lod else np.full(d.shape, float(s.octaves)))
    if s.normal_split == "off":
        return np.zeros(d.shape)
    if s.normal_split == "fixed":
        return np.minimum(s.split_octaves, normal)
    k, lo, hi = split_edges(s, focal, max_level)
    edge = np.clip(d * k, lo, hi)
    n = np.log2(s.noise.scale / (s.split_triangles * edge)) / math.log2(lacunarity) + 1.0
    return np.clip(n, 0.0, normal)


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
