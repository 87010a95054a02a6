"""Camera matrices (pyrr) and the interactive orbit/fly camera of the demo window.

Matrices are pyrr's row-vector convention; their bytes upload unchanged to GLSL column-major
``mat4`` so shaders write ``u_proj * u_view * p``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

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


@dataclass
class OrbitCamera:
    """Mouse orbit/zoom around a target and WASD flying, for the demo window."""

    target: np.ndarray
    distance: float
    yaw: float      # radians, around +y
    pitch: float    # radians, clamped short of the poles
    base: CameraState

    @classmethod
    def from_state(cls, state: CameraState) -> OrbitCamera:
        offset = np.subtract(state.position, state.target)
        distance = float(np.linalg.norm(offset)) or 1.0
        yaw = math.atan2(offset[0], offset[2])
        pitch = math.asin(max(-1.0, min(1.0, offset[1] / distance)))
        return cls(np.array(state.target, dtype=np.float64), distance, yaw, pitch, state)

    def orbit(self, dx: float, dy: float) -> None:
        self.yaw -= dx * 0.005
        self.pitch = max(-1.5, min(1.5, self.pitch + dy * 0.005))

    def look(self, dx: float, dy: float) -> None:
        """Turn the view around the eye (fly mode): the eye stays, the target moves."""
        eye = self.target + self._offset_dir() * self.distance
        self.orbit(dx, dy)
        self.target = eye - self._offset_dir() * self.distance

    def zoom(self, steps: float) -> None:
        self.distance = max(0.05, self.distance * (0.9 ** steps))

    def fly(self, forward: float, right: float, up: float) -> None:
        """Move target and eye together, in view-relative directions, by world units."""
        fwd = -self._offset_dir()
        side = np.cross(fwd, (0.0, 1.0, 0.0))
        side /= np.linalg.norm(side) or 1.0
        self.target = self.target + fwd * forward + side * right + np.array((0, up, 0))

    def _offset_dir(self) -> np.ndarray:
        cp = math.cos(self.pitch)
        return np.array((math.sin(self.yaw) * cp, math.sin(self.pitch),
                         math.cos(self.yaw) * cp))

    def state(self) -> CameraState:
        eye = self.target + self._offset_dir() * self.distance
        return replace(self.base, position=tuple(eye), target=tuple(self.target))
