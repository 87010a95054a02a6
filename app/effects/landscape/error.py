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

from dataclasses import dataclass

import numpy as np
from noisefx.gl.depth import DepthConvention
from noisefx.noise.params import twin_kwargs
from noisefx.noise.registry import get


@dataclass(frozen=True)
class ViewInfo:
    """What the metric needs of one rendered frame."""

    size: tuple[int, int]           # width, height
    camera: np.ndarray              # float64 world position
    view_relative: np.ndarray       # float32 rotation-only view matrix (pyrr row-vector)
    projection: np.ndarray          # float32 projection (the host's convention)
    near: float
    far: float
    depth: DepthConvention


def terrain_mask(depth: np.ndarray, convention: DepthConvention) -> np.ndarray:
    """Pixels the terrain covered (depth differs from the clear value)."""
    return depth != np.float32(convention.clear)


def surface_points(depth: np.ndarray, view: ViewInfo) -> np.ndarray:
    """(H, W, 3) camera-relative points of the depth buffer (top row first), float64."""
    w, h = view.size
    dist = view.depth.distance(depth, view.near, view.far)
    xs = (np.arange(w) + 0.5) / w * 2.0 - 1.0
    ys = 1.0 - (np.arange(h) + 0.5) / h * 2.0           # top row first
    proj = view.projection.astype(np.float64)
    vx = xs[None, :] / proj[0, 0] * dist
    vy = ys[:, None] / proj[1, 1] * dist
    p_view = np.stack([vx, vy, -dist], axis=-1)
    rot = view.view_relative.astype(np.float64)[:3, :3]  # v_view = v_rel @ rot
    return p_view @ rot.T


def project(points: np.ndarray, view: ViewInfo) -> np.ndarray:
    """Pixel coordinates (x right, y down) of camera-relative points (..., 3)."""
    w, h = view.size
    rot = view.view_relative.astype(np.float64)[:3, :3]
    p_view = points @ rot
    proj = view.projection.astype(np.float64)
    depth = np.maximum(-p_view[..., 2], 1e-9)
    x = p_view[..., 0] * proj[0, 0] / depth
    y = p_view[..., 1] * proj[1, 1] / depth
    return np.stack([(x + 1.0) * 0.5 * w, (1.0 - y) * 0.5 * h], axis=-1)


def true_heights(world_xz: np.ndarray, settings, seed: int) -> np.ndarray:
    """Height in metres of the landscape with every octave, by the float64 twin."""
    s = settings
    params = s.noise.params(seed, octaves=s.octaves)
    fn = get(s.noise.function)
    return s.height_scale * fn.twin(world_xz / s.noise.scale, **twin_kwargs(fn, params))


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
