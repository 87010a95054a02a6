"""The ground: the terrain's height field, offered by the landscape to every pass as a service
(:attr:`noisefx.passes.api.Services.ground`), the way the occluders offer their solids.

``h(x, z) = height_scale * f(xz / scale)``, with ``f`` the landscape's registered noise
function and its parameters (octaves, weights, lacunarity, hash, seed) - exactly what its
shaders displace the grid by near the camera, evaluated by the function's float64 twin in world
coordinates. A fire unit, an emitter or a solid with ``on_ground = true`` stands on it: its
``y`` is a height above the terrain, resolved here in float64 when the scene is built. An
emitter's is above the ground at its ``(x, z)`` (:func:`placed`); a fire unit's above the lowest
ground under its base (:func:`lowest_ground` over :func:`disc_offsets`), and a solid's centre
above the ground at its ``(x, z)`` with a plinth down to the lowest ground under its footprint
(:func:`noisefx.passes.solids.grounded`): nothing floats. A scene without a landscape has no
ground (``None``), and a key ``on_ground = true`` then fails validation
(:class:`OnGroundNeedsLandscape`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from noisefx.noise.params import NoiseParams, twin_kwargs
from noisefx.noise.ref_fractal import exact_octave_point
from noisefx.noise.registry import get
from noisefx.schema.fields import SceneRule

GROUND_PASS = "landscape"       # the section whose presence gives a scene its ground
ON_GROUND_DOC = ("stand on the terrain: `y` is a height above the landscape's ground at this "
                 "(x, z), resolved in float64 when the scene is built (needs a [landscape])")
ON_LOWEST_GROUND_DOC = ("stand on the terrain: `y` is a height above the lowest ground under "
                        "the unit's base (radius `width` x `size`, turned by `rotation`), "
                        "resolved in float64 when the scene is built (needs a [landscape])")
FOOTPRINT_STEP = 0.1    # metres between the ground samples under a footprint (edges included)


@dataclass(frozen=True)
class Ground:
    """A height field in world metres: ``height_scale * function(xz / scale)``."""

    function: str
    params: NoiseParams
    scale: float
    height_scale: float

    def height(self, xz: Any) -> np.ndarray:
        """Heights (metres) at world ``xz`` ((n, 2) or (2,)), by the float64 twin with every
        octave coordinate in float64 (:func:`~noisefx.noise.ref_fractal.exact_octave_point`):
        the landscape's shaders reach the same through the far-origin split, so the ground
        is as exact 1e7 m out as at the origin (float32 octave coordinates there would be off
        by up to a lattice step's thousandth x 2^octave)."""
        pts = np.atleast_2d(np.asarray(xz, dtype=np.float64))
        fn = get(self.function)
        return self.height_scale * fn.twin(pts / self.scale, **twin_kwargs(fn, self.params),
                                           octave_point=exact_octave_point)

    def normal(self, xz: Any, eps: float = 1e-3) -> np.ndarray:
        """Unit normals at world ``xz`` (central differences over ``eps`` metres)."""
        pts = np.atleast_2d(np.asarray(xz, dtype=np.float64))
        dx = np.array([eps, 0.0])
        dz = np.array([0.0, eps])
        hx = (self.height(pts + dx) - self.height(pts - dx)) / (2 * eps)
        hz = (self.height(pts + dz) - self.height(pts - dz)) / (2 * eps)
        n = np.stack([-hx, np.ones_like(hx), -hz], axis=-1)
        return n / np.linalg.norm(n, axis=-1, keepdims=True)


def placed(entries: Sequence[Any], ground: Ground | None, attr: str) -> tuple[Any, ...]:
    """``entries`` (dataclasses with ``on_ground`` and a point ``attr``) with every
    ``on_ground`` one's ``attr.y`` raised by the ground's height at its (x, z)."""
    out = []
    for e in entries:
        if getattr(e, "on_ground", False):
            if ground is None:
                raise ValueError(f"on_ground needs a [{GROUND_PASS}] section")
            x, y, z = getattr(e, attr)
            h = float(ground.height((x, z))[0])
            e = dataclasses.replace(e, **{attr: (x, y + h, z), "on_ground": False})
        out.append(e)
    return tuple(out)


def grid_offsets(half_u: float, half_v: float, step: float = FOOTPRINT_STEP) -> np.ndarray:
    """(n, 2) points covering the rectangle [-half_u, half_u] x [-half_v, half_v] at most
    ``step`` apart, its edges and corners included."""
    us = np.linspace(-half_u, half_u, max(2, int(np.ceil(2.0 * half_u / step)) + 1))
    vs = np.linspace(-half_v, half_v, max(2, int(np.ceil(2.0 * half_v / step)) + 1))
    uu, vv = np.meshgrid(us, vs, indexing="ij")
    return np.stack([uu.ravel(), vv.ravel()], axis=1)


def disc_offsets(radius: float, axes: Any, step: float = FOOTPRINT_STEP) -> np.ndarray:
    """(n, 3) world offsets from a disc's centre to points covering it at most ``step`` apart,
    its rim included: the disc of ``radius`` in the local xz plane of ``axes`` (3x3, world
    from local: a tilted disc's footprint is an ellipse)."""
    grid = grid_offsets(radius, radius, step)
    inside = grid[np.hypot(grid[:, 0], grid[:, 1]) <= radius]
    angles = np.linspace(0.0, 2.0 * np.pi, max(8, int(np.ceil(2.0 * np.pi * radius / step))),
                         endpoint=False)
    rim = radius * np.stack([np.cos(angles), np.sin(angles)], axis=1)
    local = np.concatenate([inside, rim])
    r = np.asarray(axes, dtype=np.float64)
    return local[:, :1] * r[:, 0] + local[:, 1:] * r[:, 2]


def lowest_ground(ground: Ground, point: Any, offsets: np.ndarray) -> float:
    """How high ``point`` (x, _, z) may stand so that none of the points ``point + offsets``
    ((n, 3) world offsets, e.g. a base's :func:`disc_offsets`) is above the ground and one is
    on it: the lowest of ``ground(xz) - offset y`` over them (the lowest ground under a level
    base)."""
    x, _, z = (float(c) for c in point)
    off = np.asarray(offsets, dtype=np.float64)
    return float((ground.height(off[:, [0, 2]] + (x, z)) - off[:, 1]).min())


@dataclass(frozen=True)
class OnGroundNeedsLandscape(SceneRule):
    """An entry of ``entries`` with ``on_ground = true`` needs a ``[landscape]`` section."""

    entries: str

    def check(self, section: Any, sections: Mapping[str, Any]) -> Iterator[tuple[str, object, str]]:
        if sections.get(GROUND_PASS) is not None:
            return
        # a section written as [[name]] tables (ITEMS) spells its entries name[i]
        where = "" if getattr(type(section), "ITEMS", None) == self.entries else self.entries
        for i, e in enumerate(getattr(section, self.entries)):
            if getattr(e, "on_ground", False):
                yield (f"{where}[{i}].on_ground", True,
                       f"needs a [{GROUND_PASS}] section in the scene (the ground)")

    def doc(self) -> str:
        return f"`{self.entries}[].on_ground` = true needs a `[{GROUND_PASS}]` section"


@dataclass(frozen=True, eq=False)
class GroundMap:
    """The ground baked on a square of nodes around a simulation's origin, for the GPU step and
    its twin alike: ``heights[j, i]`` (float32) is the ground's height at the node
    ``lo + (i, j) * cell`` (x, z), in the simulation's coordinates (world minus ``origin``).
    Between nodes it is bilinear; its normal is the bilinear surface's (:meth:`sample`,
    mirrored by ``ground_at`` in ``glsl/particles/step.glsl``). Outside the square there is no
    ground. Baked from the float64 twin; with cells of 0.25 m the bilinear surface is within a
    few millimetres of the twin on the landscapes bundled here (tests/test_particles_ground.py
    measures it)."""

    lo: tuple[float, float]        # simulation xz of node (0, 0)
    cell: float                    # metres between nodes
    heights: np.ndarray            # (n + 1, n + 1) float32, [z index, x index]

    @classmethod
    def bake(cls, ground: Ground, origin: Any, extent: float, cell: float) -> GroundMap:
        o = np.asarray(origin, dtype=np.float64).reshape(3)
        n = max(1, int(np.ceil(extent / cell)))
        lo = (-0.5 * n * cell, -0.5 * n * cell)
        ix = lo[0] + cell * np.arange(n + 1)
        iz = lo[1] + cell * np.arange(n + 1)
        zz, xx = np.meshgrid(iz, ix, indexing="ij")
        world = np.stack([xx.ravel() + o[0], zz.ravel() + o[2]], axis=1)
        heights = (ground.height(world) - o[1]).reshape(n + 1, n + 1).astype(np.float32)
        return cls(lo, float(cell), heights)

    @property
    def cells(self) -> int:
        return self.heights.shape[0] - 1

    def sample(self, xz: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(inside, height, normal) at simulation ``xz`` (n, 2): the bilinear surface."""
        g = (np.asarray(xz, dtype=np.float64) - self.lo) / self.cell
        n = self.cells
        inside = (g >= 0.0).all(axis=1) & (g < n).all(axis=1)
        i = np.clip(np.floor(g).astype(np.int64), 0, n - 1)
        f = g - i
        h = self.heights.astype(np.float64)
        h00 = h[i[:, 1], i[:, 0]]
        h10 = h[i[:, 1], i[:, 0] + 1]
        h01 = h[i[:, 1] + 1, i[:, 0]]
        h11 = h[i[:, 1] + 1, i[:, 0] + 1]
        fx, fz = f[:, 0], f[:, 1]
        height = (h00 + (h10 - h00) * fx) * (1 - fz) + (h01 + (h11 - h01) * fx) * fz
        dhx = ((h10 - h00) * (1 - fz) + (h11 - h01) * fz) / self.cell
        dhz = ((h01 - h00) * (1 - fx) + (h11 - h10) * fx) / self.cell
        normal = np.stack([-dhx, np.ones_like(dhx), -dhz], axis=1)
        normal /= np.linalg.norm(normal, axis=1, keepdims=True)
        return inside, height, normal
