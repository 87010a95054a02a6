"""Point lights that one pass emits and others shade with (the fire lights the scene).

A pass that emits light declares ``lights(frame) -> Sequence[PointLight]`` (called by the host
once per frame, before any pass draws) and its spec says how many it can emit
(``PassSpec.point_lights(settings)``). Passes that receive light read
``BuildContext.point_lights`` (the scene's total, 0 when nothing emits: then they compile no
light code, so scenes without a fire render exactly as before) and each frame upload
:func:`point_light_uniforms` for ``glsl/lib/point_lights.glsl``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

MAX_POINT_LIGHTS = 8       # uniform array size in glsl/lib/point_lights.glsl


@dataclass(frozen=True)
class PointLight:
    """An isotropic light: ``position`` (world, float64), ``color`` (linear RGB, already
    scaled by the intensity: the irradiance at 1 m facing the light) and ``radius`` (metres:
    the falloff is ``1 / (d^2 + radius^2)``, finite inside the source)."""

    position: tuple[float, float, float]
    color: tuple[float, float, float]
    radius: float


def point_light_count(count: int) -> int:
    """The size of the shaders' light arrays for ``count`` emitted lights (clamped)."""
    return max(0, min(int(count), MAX_POINT_LIGHTS))


def point_light_uniforms(lights: Sequence[PointLight], camera_position: np.ndarray,
                         capacity: int) -> dict[str, Any]:
    """Uniform values for ``lib/point_lights.glsl`` with arrays of ``capacity``: positions
    camera-relative (float64 subtraction, then float32), unused slots black."""
    used = list(lights)[:capacity]
    pos = np.zeros((max(capacity, 1), 3), dtype=np.float64)
    col = np.zeros((max(capacity, 1), 4), dtype=np.float64)
    for i, light in enumerate(used):
        pos[i] = np.asarray(light.position, dtype=np.float64) - camera_position
        col[i, :3] = light.color
        col[i, 3] = max(float(light.radius), 1e-6) ** 2
    return {
        "u_point_count": len(used),
        "u_point_position": pos.astype(np.float32),
        "u_point_color": col.astype(np.float32),
    }
