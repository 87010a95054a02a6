"""The float64 twin of the landscape's evaluation stage (``glsl/landscape/landscape.tese``):
the height it displaces every tessellated vertex to - the fractal with the octave count the
LOD keeps at that point (:mod:`.common`, ``landscape_lod_distance`` and ``landscape_octaves``
in ``glsl/landscape/common.glsl``) - and the mesh the tessellator makes of a patch at a whole
odd level: equal cells whose corners carry those heights.

Positions are world metres; the grid centre follows the camera in whole patches
(:func:`noisefx.effects.landscape.grid.grid_centre`), as the pass's. The landscape's extreme
cases (:mod:`noisefx.effects.landscape.studies.extremes`) compare a frame's surface points
with it.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from noisefx.effects.landscape.grid import grid_centre
from noisefx.effects.landscape.twin import common
from noisefx.noise import ref_fractal


def height(settings: Any, params: Any, x: np.ndarray, z: np.ndarray, count: float
           ) -> np.ndarray:
    """The GPU height (metres, grid centre at the origin) at ``x``, ``z`` with ``count``
    octaves, for a landscape with ``settings`` and noise ``params``."""
    s = settings
    pts = np.column_stack([np.ravel(x), np.ravel(z)]) / s.noise.scale
    kw = {"seed": params.seed, "hash": params.hash, "weights": params.weights,
          "lacunarity": params.lacunarity, "octaves": params.octaves}
    if s.damped:
        return s.height_scale * ref_fractal.noise_octaves2_damped(pts, count, **kw)
    return s.height_scale * ref_fractal.noise_octaves2(pts, count, s.absolute, **kw)


def lod_heights(settings: Any, params: Any, xz: np.ndarray, camera: np.ndarray,
                height_mid: float, focal: float) -> np.ndarray:
    """The evaluation shader's height at world ``xz`` (N, 2) seen from ``camera`` (world, 3):
    the fractal with the octave count the LOD gives there (its distance to the point at
    ``height_mid``, the middle of the height bound; ``focal`` px). Octave floor(c) fades in
    with frac(c), so between whole counts the height is linear in c."""
    s, cam = settings, camera
    d = np.sqrt((xz[:, 0] - cam[0]) ** 2 + (cam[1] - height_mid) ** 2 + (xz[:, 1] - cam[2]) ** 2)
    counts = np.full(len(xz), s.octaves)
    if s.octave_lod:
        counts = common.octave_count(d, scale=s.noise.scale, focal=focal,
                                     octave_px=s.octave_px, lacunarity=params.lacunarity,
                                     lo=s.min_octaves, hi=s.octaves)
    out = np.empty(len(xz))
    whole = np.floor(counts)
    for k in np.unique(whole):
        at = whole == k
        lo = height(s, params, xz[at, 0], xz[at, 1], float(k))
        hi = height(s, params, xz[at, 0], xz[at, 1], float(k) + 1.0)
        out[at] = lo + (counts[at] - k) * (hi - lo)
    return out


def mesh_heights(settings: Any, params: Any, xz: np.ndarray, camera: np.ndarray,
                 height_mid: float, focal: float, segments: int
                 ) -> tuple[np.ndarray, np.ndarray]:
    """The tessellated mesh's height at world ``xz`` (N, 2), for patches each tessellated
    into ``segments`` x ``segments`` equal cells whose corners carry :func:`lod_heights`. A
    cell is two flat triangles split along one of its diagonals, and which one is the
    tessellator's choice (GL leaves it to the implementation): (split 00-11, split 10-01)."""
    s = settings
    centre = grid_centre(camera[[0, 2]], s.patch_size)
    cell = s.patch_size / segments
    local = (xz - centre) / cell
    ij = np.floor(local)
    u, v = (local - ij).T
    corners = np.concatenate([(ij + ab) * cell + centre for ab in ((0, 0), (1, 0), (0, 1),
                                                                    (1, 1))])
    unique, back = np.unique(corners, axis=0, return_inverse=True)
    h00, h10, h01, h11 = lod_heights(s, params, unique, camera, height_mid,
                                     focal)[back.ravel()].reshape(4, -1)
    main = np.where(u >= v, h00 + u * (h10 - h00) + v * (h11 - h10),
                    h00 + v * (h01 - h00) + u * (h11 - h01))          # split 00-11
    anti = np.where(u + v <= 1.0, h00 + u * (h10 - h00) + v * (h01 - h00),
                    h11 + (1.0 - u) * (h01 - h11) + (1.0 - v) * (h10 - h11))   # split 10-01
    return main, anti


def segments_per_edge(level: float, gl_max: float) -> int:
    """Segments per edge of a patch tessellated at ``level`` with fractional_odd_spacing: the
    level clamped to [1, ``gl_max`` - 1] (``gl_max``: GL_MAX_TESS_GEN_LEVEL) and rounded up to
    an odd integer (GL 4.6 section 11.2.2); an odd whole level gives that many equal
    segments."""
    n = math.ceil(min(max(level, 1.0), gl_max - 1.0))
    return n if n % 2 == 1 else n + 1
