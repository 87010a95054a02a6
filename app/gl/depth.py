"""The depth convention every pass shares: reversed-Z with a float depth buffer where the
driver allows it (GL 4.5 ``glClipControl``), else GL's standard depth.

Reversed-Z maps the near plane to depth 1 and the far plane to 0 with NDC depth in [0, 1];
with a 32-bit float buffer the float exponent then cancels the 1/z compression, so depth
resolves ~1e-7 relative at every distance (0.1 m to tens of km). Standard depth (24-bit fixed,
[-1, 1] NDC) loses most of its precision beyond ~1000 near-plane distances. Passes never
hard-code a depth function: the host sets ``func`` and the clear value; shaders that read the
depth copy turn it into view distance with ``glsl/lib/depth.glsl`` (or :meth:`distance`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class DepthConvention:
    reversed: bool       # near -> 1, far -> 0, NDC depth [0, 1], GREATER passes
    float_depth: bool    # 32-bit float depth buffer (else 24-bit fixed)

    @property
    def clear(self) -> float:
        return 0.0 if self.reversed else 1.0

    @property
    def func(self) -> str:
        """moderngl depth function: '>' for reversed-Z, '<' (GL's default) otherwise."""
        return ">" if self.reversed else "<"

    @property
    def define(self) -> dict[str, int]:
        """``DEPTH_REVERSED`` 1/0 for shaders that read depth (``glsl/lib/depth.glsl``)."""
        return {"DEPTH_REVERSED": int(self.reversed)}

    def projection(self, fov: float, aspect: float, near: float, far: float) -> np.ndarray:
        """Perspective projection (vertical ``fov`` degrees), float32 in pyrr's row-vector
        layout (its bytes upload as GLSL ``mat4``), for this convention."""
        f = 1.0 / math.tan(math.radians(fov) / 2.0)
        m = np.zeros((4, 4), dtype=np.float64)
        m[0, 0], m[1, 1] = f / aspect, f
        m[2, 3] = -1.0                       # w_clip = -z_view
        if self.reversed:                    # depth = near / d * (far - d) / (far - near)
            m[2, 2] = near / (far - near)
            m[3, 2] = far * near / (far - near)
        else:                                # GL: NDC z in [-1, 1]
            m[2, 2] = -(far + near) / (far - near)
            m[3, 2] = -2.0 * far * near / (far - near)
        return m.astype(np.float32)

    def distance(self, depth: np.ndarray, near: float, far: float) -> np.ndarray:
        """View distance along -z for window depths read back from the depth buffer."""
        d = np.asarray(depth, dtype=np.float64)
        if self.reversed:
            return far * near / (near + d * (far - near))
        ndc = 2.0 * d - 1.0
        return 2.0 * far * near / (far + near - ndc * (far - near))


STANDARD = DepthConvention(reversed=False, float_depth=False)
