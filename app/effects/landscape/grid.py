"""The landscape's patch grid: a square of quad patches centred on the camera's patch.

Control points are grid-local xz positions (metres, exact multiples of the patch size, so the
two patches sharing an edge give bit-identical endpoints). Patches are ordered nearest first,
so the depth test rejects hidden terrain before it is shaded. The grid centre follows the
camera in whole patches (:func:`grid_centre`, float64): the noise origin is that centre, so a
vertex's noise input is its exact grid-local position and the terrain under the camera is the
same numbers from frame to frame; when the grid steps, only its far border changes.
"""

from __future__ import annotations

import numpy as np


def grid_centre(camera_xz: np.ndarray, patch_size: float) -> np.ndarray:
    """The grid centre for a camera at ``camera_xz`` (float64): the nearest patch corner."""
    return np.round(np.asarray(camera_xz, dtype=np.float64) / patch_size) * patch_size


def patch_points(patches: int, patch_size: float) -> tuple[np.ndarray, np.ndarray]:
    """(corners (M, 2) float32 grid-local xz, indices (patches^2 * 4,) uint32), 4 indices per
    patch in the order (x0,z0), (x1,z0), (x0,z1), (x1,z1); patches nearest the centre first."""
    n = int(patches)
    coords = (np.arange(n + 1, dtype=np.float64) - n / 2) * patch_size
    xs, zs = np.meshgrid(coords, coords, indexing="xy")
    corners = np.column_stack([xs.ravel(), zs.ravel()]).astype(np.float32)
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="xy")       # i: x, j: z
    i, j = i.ravel(), j.ravel()
    centre = (i + 0.5 - n / 2) ** 2 + (j + 0.5 - n / 2) ** 2
    order = np.argsort(centre, kind="stable")
    i, j = i[order], j[order]
    v00 = j * (n + 1) + i
    quad = np.column_stack([v00, v00 + 1, v00 + n + 1, v00 + n + 2]).astype(np.uint32)
    return corners, quad.ravel()
