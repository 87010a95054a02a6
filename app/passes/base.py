"""What every pass receives per frame, and the interface a pass implements.

A pass is built from its own config section; it allocates only through :class:`Resources` and
never reaches into another pass. Shared inputs (camera, time, light) arrive in
:class:`FrameInputs`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from app.gl.resources import Resources
from app.scene.camera import CameraState


@dataclass(frozen=True)
class FrameInputs:
    """Everything shared that a pass may use to draw one frame."""

    index: int
    time: float                      # seconds, double precision, = index / fps in capture
    size: tuple[int, int]
    camera: CameraState
    view: np.ndarray                 # float32 4x4, pyrr layout (uploads as GLSL mat4)
    projection: np.ndarray
    view_projection: np.ndarray
    inverse_view_projection: np.ndarray
    light_direction: tuple[float, float, float]   # unit, towards the sun
    light_color: tuple[float, float, float]
    light_intensity: float
    ambient: float


def set_uniforms(program: Any, values: dict[str, Any]) -> None:
    """Set each uniform the program has; the compiler may drop ones a variant does not use."""
    for name, value in values.items():
        member = program.get(name, None)
        if member is not None:
            member.value = value


class Pass(Protocol):
    """A renderable effect built from one scene section."""

    name: str

    def render(self, frame: FrameInputs) -> None: ...


class PassFactory(Protocol):
    def __call__(self, res: Resources, section: Any) -> Pass: ...
