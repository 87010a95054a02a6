"""The demo window's interactive camera: orbit around a target by dragging, zoom by scrolling,
fly with W A S D Q E. Simulations never see it; the window's frames differ from
``capture --frame`` only in this camera."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from noisefx.passes.camera import CameraState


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
