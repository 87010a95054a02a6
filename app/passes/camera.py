"""Camera matrices (pyrr): where the camera is for one frame and its view and projection.

Matrices are pyrr's row-vector convention; their bytes upload unchanged to GLSL column-major
``mat4`` so shaders write ``u_proj * u_view * p``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from pyrr import Vector3, matrix44


def focal_px(fov_deg: float, height_px: int) -> float:
    """Pixels per unit of (lateral size / distance) at the image centre, for a vertical field
    of view ``fov_deg`` over ``height_px`` rows."""
    return 0.5 * height_px / math.tan(math.radians(fov_deg) / 2.0)


@dataclass(frozen=True)
class CameraState:
    """Where the camera is for one frame."""

    position: tuple[float, float, float]
    target: tuple[float, float, float]
    up: tuple[float, float, float]
    fov: float      # vertical, degrees
    near: float
    far: float

    def view(self) -> np.ndarray:
        """The view matrix, computed in float64 (the view direction stays exact far from the
        origin; the host drops the translation for the camera-relative matrices)."""
        return matrix44.create_look_at(Vector3(self.position, dtype=np.float64),
                                       Vector3(self.target, dtype=np.float64),
                                       Vector3(self.up, dtype=np.float64),
                                       dtype=np.float64).astype(np.float32)

    def projection(self, aspect: float) -> np.ndarray:
        return matrix44.create_perspective_projection(self.fov, aspect, self.near, self.far,
                                                      dtype=np.float32)

    def view_projection(self, aspect: float) -> np.ndarray:
        """``proj * view`` in GLSL terms (pyrr multiplies in row-vector order)."""
        return matrix44.multiply(self.view(), self.projection(aspect))
