"""A rendered frame's depth buffer as geometry: which pixels an opaque surface covered, the
camera-relative float64 point behind each pixel, and the projection back to pixels.

Studies measure with it (the landscape's screen-space error, the fire's occluder mask), so it
lives below the effects: every effect may use it, none owns it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from noisefx.gl.depth import DepthConvention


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
