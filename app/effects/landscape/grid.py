"""The landscape's patch grid: a square of quad patches centred on the camera's patch.

Control points are grid-local xz positions (metres, exact multiples of the patch size, so the
two patches sharing an edge give bit-identical endpoints). Patches are ordered nearest first,
so the depth test rejects hidden terrain before it is shaded. The grid centre follows the
camera in whole patches (:func:`grid_centre`, float64): the noise origin is that centre, so a
vertex's noise input is its exact grid-local position and the terrain under the camera is the
same numbers from frame to frame; when the grid steps, only its far border changes.
"""

from __future__ import annotations

import math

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


# -- rings: a hierarchy of patch sizes around the camera ---------------------------------------

# Edge flags (2 bits per edge, edge e at bits 2e): which side of a size change the edge is on.
EDGE_FINE = 1         # the edge lies on the outer border of a finer ring: half a coarse edge
EDGE_COARSE = 2       # the edge lies on the border of its ring's hole: two fine edges
# Edge e of a patch with cells (x0, z0)-(x1, z1): 0 = x0 side, 1 = z0 side, 2 = x1, 3 = z1
# (the control shader's outer-level order: gl_TessLevelOuter[e]).


def ring_levels(extent: float, ring_patches: int, patch_size: float) -> int:
    """Rings needed so the outermost one spans at least ``extent`` metres: ring l has patches
    of ``patch_size * 2^l`` and ``ring_patches`` of them per side."""
    span = ring_patches * patch_size
    return 1 + max(0, math.ceil(math.log2(max(extent / span, 1.0)) - 1e-12))


def ring_centres(camera_xz: np.ndarray, patch_size: float, levels: int) -> np.ndarray:
    """(levels, 2) int64: each ring's centre in cells of ``patch_size`` (world, from x = z = 0).
    Ring l's centre is the camera's nearest multiple of twice its patch size, so the hole
    ring l leaves for ring l - 1 lies on ring l's cell lines."""
    cam = np.asarray(camera_xz, dtype=np.float64) / patch_size
    out = np.empty((levels, 2), dtype=np.int64)
    for level in range(levels):
        step = 2 ** (level + 1)
        out[level] = np.round(cam / step).astype(np.int64) * step
    return out


def ring_patches_of(centres: np.ndarray, ring_patches: int, origin: np.ndarray,
                    camera_cells: np.ndarray) -> np.ndarray:
    """Every ring's patches as (P, 4) int64 rows (x0, z0, span, edge flags), cells relative to
    ``origin`` (cells of the finest patch size), nearest the camera first.

    Ring 0 is a square of ``ring_patches``^2 patches; ring l > 0 is the square of
    ``ring_patches``^2 patches of span 2^l minus the hole ring l - 1 covers (its square is
    aligned to ring l's cells and lies at least one cell inside it, so neighbouring patches
    differ by at most one size). An edge on a hole's border carries EDGE_COARSE on the outer
    patch and EDGE_FINE on each of the two inner patches along it."""
    n, half, quarter = ring_patches, ring_patches // 2, ring_patches // 4
    rows = []
    for level, centre in enumerate(centres):
        span = 2 ** level
        lo = centre // span - half                    # ring l's first cell, in cells of span
        i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="xy")
        i, j = i.ravel() + lo[0], j.ravel() + lo[1]
        flags = np.zeros(i.shape, dtype=np.int64)
        if level > 0:
            hole = centres[level - 1] // span - quarter       # hole's first cell, span units
            inside = ((i >= hole[0]) & (i < hole[0] + half)
                      & (j >= hole[1]) & (j < hole[1] + half))
            i, j, flags = i[~inside], j[~inside], flags[~inside]
            in_x = (j >= hole[1]) & (j < hole[1] + half)
            in_z = (i >= hole[0]) & (i < hole[0] + half)
            flags |= np.where(in_x & (i == hole[0] + half), EDGE_COARSE << 0, 0)   # x0 side
            flags |= np.where(in_x & (i == hole[0] - 1), EDGE_COARSE << 4, 0)      # x1 side
            flags |= np.where(in_z & (j == hole[1] + half), EDGE_COARSE << 2, 0)   # z0 side
            flags |= np.where(in_z & (j == hole[1] - 1), EDGE_COARSE << 6, 0)      # z1 side
        if level + 1 < len(centres):                  # the next ring's hole border is ours
            flags |= np.where(i == lo[0], EDGE_FINE << 0, 0)
            flags |= np.where(i == lo[0] + n - 1, EDGE_FINE << 4, 0)
            flags |= np.where(j == lo[1], EDGE_FINE << 2, 0)
            flags |= np.where(j == lo[1] + n - 1, EDGE_FINE << 6, 0)
        x0, z0 = i * span - origin[0], j * span - origin[1]
        rows.append(np.column_stack([x0, z0, np.full(x0.shape, span), flags]))
    out = np.concatenate(rows)
    mid = out[:, :2] + 0.5 * out[:, 2:3] - (np.asarray(camera_cells) - origin)
    return out[np.argsort((mid ** 2).sum(axis=1), kind="stable")]


def ring_points(patches: np.ndarray) -> np.ndarray:
    """Control points of ``patches`` (rows x0, z0, span, flags): (4 P, 4) int32 rows
    (cell x, cell z, span, flags), 4 per patch in the order (x0,z0), (x1,z0), (x0,z1),
    (x1,z1), the grid's corner order."""
    x0, z0, span, flags = (patches[:, k] for k in range(4))
    corners = [(x0, z0), (x0 + span, z0), (x0, z0 + span), (x0 + span, z0 + span)]
    pts = np.stack([np.column_stack([cx, cz, span, flags]) for cx, cz in corners], axis=1)
    return pts.reshape(-1, 4).astype(np.int32)
