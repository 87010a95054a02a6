"""Screen-space geometric error of a landscape render, from its depth buffer.

Every terrain pixel's depth gives its surface point P (camera-relative, float64). The true
surface at P's xz is the height field with every octave, evaluated by the float64 twin at the
world point (camera + P): the vertical segment from P to the true surface, projected onto the
screen, is how far the rendered surface sits from the true one in pixels (a heightfield's error
is vertical; the projection makes it small where the segment points at the camera and large
at silhouettes). Pixels whose coverage differs from the reference render's (terrain in one,
sky in the other) are silhouette errors: each counts as its column's number of such pixels
(how far that column's silhouette moved). Reported: max and 95th percentile over the pixels
that are terrain in either render.
"""

from __future__ import annotations

import numpy as np

from noisefx.effects.landscape.ground import landscape_ground
from noisefx.passes.depthview import ViewInfo, project, surface_points, terrain_mask

__all__ = ["ViewInfo", "geometric_error", "image_rmse", "project", "surface_points",
           "terrain_mask", "true_heights"]


def true_heights(world_xz: np.ndarray, settings, seed: int) -> np.ndarray:
    """Height in metres of the landscape with every octave, by the float64 twin (the ground
    service's height)."""
    return landscape_ground(settings, seed).height(world_xz)


def geometric_error(depth: np.ndarray, reference_depth: np.ndarray, view: ViewInfo,
                    settings, seed: int, stride: int = 1) -> dict[str, float]:
    """``max_px``, ``p95_px`` (see the module), ``coverage_px`` (pixels whose coverage
    differs) and ``pixels`` (terrain pixels scored). ``stride`` scores every n-th pixel of
    each axis for the vertical part (the twin costs ~1 us per point and octave)."""
    mask = terrain_mask(depth, view.depth)
    ref_mask = terrain_mask(reference_depth, view.depth)
    differ = mask != ref_mask
    per_column = differ.sum(axis=0)
    sub = np.zeros_like(mask)
    sub[::stride, ::stride] = True
    scored = mask & sub & ~differ
    points = surface_points(depth, view)[scored]
    world = points + view.camera
    truth = true_heights(world[:, [0, 2]], settings, seed)
    other = points.copy()
    other[:, 1] = truth - view.camera[1]
    px = np.linalg.norm(project(points, view) - project(other, view), axis=-1)
    silhouette = np.broadcast_to(per_column[None, :], differ.shape)[differ & sub]
    errors = np.concatenate([px, silhouette.astype(np.float64)])
    if errors.size == 0:
        return {"max_px": 0.0, "p95_px": 0.0, "coverage_px": 0.0, "pixels": 0.0}
    return {"max_px": float(errors.max()), "p95_px": float(np.percentile(errors, 95)),
            "coverage_px": float(differ.sum()), "pixels": float(errors.size)}


def image_rmse(image: np.ndarray, reference: np.ndarray) -> float:
    """RMS difference of two 8-bit RGB images, in 8-bit levels."""
    d = image.astype(np.float64) - reference.astype(np.float64)
    return float(np.sqrt(np.mean(d * d)))
