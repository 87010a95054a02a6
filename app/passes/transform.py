"""Placement shared by passes that put objects in the world (fire units, occluders, the
particles' voxel box): rotations and the proxy cube they rasterize."""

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


def cube_corners() -> np.ndarray:
    """36 vertices of the [-1, 1]^3 cube, counter-clockwise seen from outside (float32): the
    proxy box the fire units and the particle voxels rasterize by their back faces."""
    tris = []
    for axis in range(3):
        for sign in (-1.0, 1.0):
            u, v = (axis + 1) % 3, (axis + 2) % 3
            quad = []
            for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                p = np.zeros(3)
                p[axis], p[u], p[v] = sign, a, b
                quad.append(p)
            if sign < 0:
                quad.reverse()
            tris += [quad[0], quad[1], quad[2], quad[0], quad[2], quad[3]]
    return np.asarray(tris, dtype=np.float32)
