"""Placement shared by passes that put objects in the world (fire units, occluders)."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np


def rotation_matrix(degrees: Sequence[float]) -> np.ndarray:
    """float64 R = Rz Ry Rx for rotations (x, y, z) in degrees - about x first, then y, then
    z: world-from-local, its columns the local axes (the scene keys' `rotation`)."""
    ax, ay, az = (math.radians(float(a)) for a in degrees)
    cx, sx, cy, sy, cz, sz = (math.cos(ax), math.sin(ax), math.cos(ay), math.sin(ay),
                              math.cos(az), math.sin(az))
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cx, -sx], [0.0, sx, cx]])
    ry = np.array([[cy, 0.0, sy], [0.0, 1.0, 0.0], [-sy, 0.0, cy]])
    rz = np.array([[cz, -sz, 0.0], [sz, cz, 0.0], [0.0, 0.0, 1.0]])
    return rz @ ry @ rx
