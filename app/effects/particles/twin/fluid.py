"""The float64 twin of the grid fluid (``glsl/particles/fluid/*.comp``,
:mod:`noisefx.effects.particles.fluid`): the same operations in the same order on numpy arrays
indexed ``[i, j, k]`` (x, y, z), for the tests; the pass uploads its :func:`ground_columns`.

Arrays: ``u`` (nx + 1, ny, nz) x-faces at grid (i, j + 1/2, k + 1/2), ``v`` (nx, ny + 1, nz),
``w`` (nx, ny, nz + 1), ``t`` (nx, ny, nz) cell temperatures; :func:`from_state` /
:func:`to_state` convert from / to the GPU state texture's layout ((nz + 1, ny + 1, nx + 1, 4),
[k, j, i] = (u, v, w, T)). Grid coordinates g = (x - lo) / h (cells).

Where the GPU differs on purpose: faces on closed walls and beside solids are fixed (0) in
both; the GPU computes a throw-away value for them first (from unclamped loads), the twin
does not.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from noisefx.effects.particles.fluid_settings import FluidSettings
from noisefx.passes.solids import Solid, occluders_sdf


@dataclass(frozen=True)
class Fields:
    u: np.ndarray
    v: np.ndarray
    w: np.ndarray
    t: np.ndarray

    def face(self, a: int) -> np.ndarray:
        return (self.u, self.v, self.w)[a]

    def with_face(self, a: int, values: np.ndarray) -> Fields:
        return replace(self, **{"uvw"[a]: values})


@dataclass(frozen=True)
class Geometry:
    """The grid and its static cell info (the twin of ``solids.comp``)."""

    cells: tuple[int, int, int]
    lo: np.ndarray
    h: np.ndarray
    open_top: bool
    solid: np.ndarray                  # (nx, ny, nz) bool
    free: tuple[np.ndarray, ...]       # per axis, face-shaped bool: not fixed
    inv_diag: np.ndarray               # (nx, ny, nz)

    @property
    def inv_h(self) -> np.ndarray:
        return 1.0 / self.h


def from_state(state: np.ndarray) -> Fields:
    """GPU state layout (nz + 1, ny + 1, nx + 1, 4) -> float64 fields."""
    s = np.asarray(state, dtype=np.float64).transpose(2, 1, 0, 3)
    nx, ny, nz = (n - 1 for n in s.shape[:3])
    return Fields(s[:, :ny, :nz, 0].copy(), s[:nx, :, :nz, 1].copy(), s[:nx, :ny, :, 2].copy(),
                  s[:nx, :ny, :nz, 3].copy())


def to_state(f: Fields, ambient: float) -> np.ndarray:
    """Fields -> the GPU state layout (padding 0, temperature padding ``ambient``)."""
    nx, ny, nz = f.t.shape
    s = np.zeros((nx + 1, ny + 1, nz + 1, 4))
    s[..., 3] = ambient
    s[:, :ny, :nz, 0] = f.u
    s[:nx, :, :nz, 1] = f.v
    s[:nx, :ny, :, 2] = f.w
    s[:nx, :ny, :nz, 3] = f.t
    return s.transpose(2, 1, 0, 3)


def cell_centres(settings: FluidSettings) -> np.ndarray:
    """(nx, ny, nz, 3) simulation coordinates of the cell centres."""
    lo, h = np.asarray(settings.lo, dtype=np.float64), np.asarray(settings.cell_size)
    idx = np.stack(np.meshgrid(*(np.arange(n) for n in settings.cells), indexing="ij"), -1)
    return lo + (idx + 0.5) * h


def ground_columns(settings: FluidSettings, ground: Any, origin: Any) -> np.ndarray:
    """(nx, nz) float32: the ground's height at each column's centre, in simulation
    coordinates (what ``solids.comp`` reads from ``u_ground``)."""
    o = np.asarray(origin, dtype=np.float64).reshape(3)
    centres = cell_centres(settings)[:, 0, :, :]                     # (nx, nz, 3)
    xz = centres[..., [0, 2]].reshape(-1, 2) + o[[0, 2]]
    heights = ground.height(xz).reshape(centres.shape[:2]) - o[1]
    return heights.astype(np.float32)


def solid_cells(settings: FluidSettings, solids: Sequence[Solid], origin: Any,
                ground: Any = None) -> np.ndarray:
    """(nx, ny, nz) bool: the cell centre (world = simulation + origin) inside an occluder, or
    below the ground (compared in float32, as the GPU does)."""
    centres = cell_centres(settings)
    out = np.zeros(tuple(settings.cells), dtype=bool)
    if solids:
        world = centres + np.asarray(origin, dtype=np.float64)
        out |= occluders_sdf(tuple(solids), world) < 0.0
    if ground is not None:
        below = centres[..., 1].astype(np.float32) < ground_columns(settings, ground,
                                                                    origin)[:, None, :]
        out |= below
    return out


def geometry(settings: FluidSettings, solid: np.ndarray) -> Geometry:
    """Free faces and the pressure equation's inverse diagonal for the solid cells ``solid``."""
    nx, ny, nz = cells = tuple(int(n) for n in settings.cells)
    h = np.asarray(settings.cell_size, dtype=np.float64)
    ih2 = 1.0 / (h * h)
    solid = np.asarray(solid, dtype=bool)
    fluid = ~solid
    free = []
    for a in range(3):
        shape = list(cells)
        shape[a] += 1
        ok = np.zeros(shape, dtype=bool)
        inner = [slice(None)] * 3
        inner[a] = slice(1, cells[a])
        lower = [slice(None)] * 3
        lower[a] = slice(0, cells[a] - 1)
        upper = [slice(None)] * 3
        upper[a] = slice(1, cells[a])
        ok[tuple(inner)] = fluid[tuple(lower)] & fluid[tuple(upper)]
        if a == 1 and settings.open_top:
            ok[:, ny, :] = fluid[:, ny - 1, :]
        free.append(ok)
    diag = np.zeros(cells)
    for a in range(3):
        pad = [(0, 0)] * 3
        pad[a] = (1, 1)
        f = np.pad(fluid, pad, constant_values=False).astype(np.float64)
        if a == 1 and settings.open_top:
            f[:, -1, :] = 1.0                  # the ghost above the open top (p = 0)
        before = [slice(None)] * 3
        before[a] = slice(0, cells[a])
        after = [slice(None)] * 3
        after[a] = slice(2, cells[a] + 2)
        diag += ih2[a] * (f[tuple(before)] + f[tuple(after)])
    with np.errstate(divide="ignore"):
        inv = np.where(fluid & (diag > 0), 1.0 / np.where(diag > 0, diag, 1.0), 0.0)
    return Geometry((nx, ny, nz), np.asarray(settings.lo, dtype=np.float64), h,
                    bool(settings.open_top), solid, tuple(free), inv)


# -- sampling ----------------------------------------------------------------------------------


def trilinear(arr: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``arr`` at array coordinates ``x`` (..., 3), clamped into [0, shape - 1] per axis."""
    top = np.asarray(arr.shape, dtype=np.float64) - 1.0
    x = np.clip(x, 0.0, top)
    i0 = np.minimum(np.floor(x), top - 1.0).astype(np.int64)
    f = x - i0
    i, j, k = i0[..., 0], i0[..., 1], i0[..., 2]
    fx, fy, fz = f[..., 0], f[..., 1], f[..., 2]

    def lerp(a: np.ndarray, b: np.ndarray, t: np.ndarray) -> np.ndarray:
        return a * (1.0 - t) + b * t

    c00 = lerp(arr[i, j, k], arr[i + 1, j, k], fx)
    c10 = lerp(arr[i, j + 1, k], arr[i + 1, j + 1, k], fx)
    c01 = lerp(arr[i, j, k + 1], arr[i + 1, j, k + 1], fx)
    c11 = lerp(arr[i, j + 1, k + 1], arr[i + 1, j + 1, k + 1], fx)
    return lerp(lerp(c00, c10, fy), lerp(c01, c11, fy), fz)


def _offset(a: int) -> np.ndarray:
    """Array coordinates of face-array a = grid coordinates + this."""
    off = np.full(3, -0.5)
    off[a] = 0.0
    return off


def sample_face(f: Fields, a: int, g: np.ndarray) -> np.ndarray:
    return trilinear(f.face(a), g + _offset(a))


def sample_temperature(f: Fields, g: np.ndarray) -> np.ndarray:
    return trilinear(f.t, g - 0.5)


def velocity(f: Fields, g: np.ndarray) -> np.ndarray:
    """The staggered velocity at grid coordinates ``g`` (..., 3), each component trilinear
    (what ``fluid_sample.glsl`` returns, given simulation coordinates)."""
    return np.stack([sample_face(f, a, g) for a in range(3)], axis=-1)


def face_grid(a: int, cells: Sequence[int]) -> np.ndarray:
    """Grid coordinates of every a-face, shape (face array shape, 3)."""
    shape = list(cells)
    shape[a] += 1
    idx = np.stack(np.meshgrid(*(np.arange(n) for n in shape), indexing="ij"), -1)
    return idx - _offset(a)


# -- sources -----------------------------------------------------------------------------------


def source_weight(sphere: np.ndarray, x: np.ndarray, rate_dt: float) -> np.ndarray:
    """1 - exp(-rate dt (1 - q)^2), q = |x - c|^2 / r^2 < 1 (advect.comp's source_weight)."""
    d = (x - sphere[:3]) / sphere[3]
    q = np.sum(d * d, axis=-1)
    return np.where(q < 1.0, 1.0 - np.exp(-rate_dt * (1.0 - q) ** 2), 0.0)


# -- the step's parts --------------------------------------------------------------------------


def advect(f: Fields, geo: Geometry, s: FluidSettings, dt: float, spheres: np.ndarray,
           values: np.ndarray) -> Fields:
    """advect.comp: transport, decay/cooling, buoyancy, sources, clamp, boundaries.
    ``spheres`` / ``values``: (n, 4) source uniforms
    (:func:`noisefx.effects.particles.fluid.source_arrays`)."""
    decay, cool = math.exp(-s.dissipation * dt), math.exp(-s.cooling * dt)
    rate_dt, buoy_dt, amb, top = s.source_rate * dt, s.buoyancy * dt, s.ambient, s.max_speed
    nx, ny, nz = geo.cells
    out = []
    for a in range(3):
        g = face_grid(a, geo.cells)
        back = g - dt * velocity(f, g) * geo.inv_h
        u = decay * sample_face(f, a, back)
        if a == 1:
            t = np.empty((nx, ny + 1, nz))
            t[:, 1:ny] = 0.5 * (f.t[:, :-1] + f.t[:, 1:])
            t[:, ny] = f.t[:, ny - 1]
            t[:, 0] = amb                              # a fixed face: unused
            u = u + np.clip(buoy_dt * (t - amb), -top, top)
        x = geo.lo + g * geo.h
        for sphere, value in zip(spheres, values, strict=True):
            target = value[a]
            if target == 0.0:
                continue
            wgt = source_weight(sphere, x, rate_dt)
            slower = (u < target) if target > 0 else (u > target)
            u = np.where(slower, u + wgt * (target - u), u)
        u = np.clip(u, -top, top)
        out.append(np.where(geo.free[a], u, 0.0))
    g = np.stack(np.meshgrid(*(np.arange(n) + 0.5 for n in geo.cells), indexing="ij"), -1)
    centre = 0.5 * np.stack([f.u[:-1] + f.u[1:], f.v[:, :-1] + f.v[:, 1:],
                             f.w[:, :, :-1] + f.w[:, :, 1:]], axis=-1)
    t = amb + cool * (sample_temperature(f, g - dt * centre * geo.inv_h) - amb)
    x = geo.lo + g * geo.h
    for sphere, value in zip(spheres, values, strict=True):
        t = t + source_weight(sphere, x, rate_dt) * (value[3] - t)
    t = np.where(geo.solid, amb, t)
    return Fields(out[0], out[1], out[2], t)


def _edge(a: np.ndarray) -> np.ndarray:
    pad = [(1, 1)] * 3 + [(0, 0)] * (a.ndim - 3)
    return np.pad(a, pad, mode="edge")


def _central(a: np.ndarray, axis: int, inv_h: float) -> np.ndarray:
    """(a[i + 1] - a[i - 1]) / 2h along ``axis`` with indices clamped into the grid."""
    p = _edge(a)
    hi = [slice(1, -1)] * 3
    lo = [slice(1, -1)] * 3
    hi[axis] = slice(2, None)
    lo[axis] = slice(0, -2)
    return (p[tuple(hi)] - p[tuple(lo)]) * (0.5 * inv_h)


def curl(f: Fields, geo: Geometry) -> np.ndarray:
    """curl.comp: (nx, ny, nz, 3) vorticity of the cell-centred velocity, 0 in solids."""
    centre = 0.5 * np.stack([f.u[:-1] + f.u[1:], f.v[:, :-1] + f.v[:, 1:],
                             f.w[:, :, :-1] + f.w[:, :, 1:]], axis=-1)
    dx, dy, dz = (_central(centre, a, geo.inv_h[a]) for a in range(3))
    omega = np.stack([dy[..., 2] - dz[..., 1], dz[..., 0] - dx[..., 2],
                      dx[..., 1] - dy[..., 0]], axis=-1)
    return np.where(geo.solid[..., None], 0.0, omega)


def confine(f: Fields, geo: Geometry, s: FluidSettings, dt: float) -> Fields:
    """confine.comp: u += dt epsilon h (N x omega), face = mean of its two cells."""
    omega = curl(f, geo)
    norm = np.linalg.norm(omega, axis=-1)
    grad = np.stack([_central(norm, a, geo.inv_h[a]) for a in range(3)], axis=-1)
    length = np.linalg.norm(grad, axis=-1, keepdims=True)
    n = np.where(length > 0.0, grad / np.where(length > 0.0, length, 1.0), 0.0)
    force = np.cross(n, omega)
    k = s.vorticity * float(np.mean(geo.h)) * dt
    out = f
    for a in range(3):
        fa = force[..., a]
        pad = [(0, 0)] * 3
        pad[a] = (1, 1)
        p = np.pad(fa, pad)
        lo = [slice(None)] * 3
        hi = [slice(None)] * 3
        lo[a] = slice(0, -1)
        hi[a] = slice(1, None)
        face = 0.5 * (p[tuple(lo)] + p[tuple(hi)])
        if a == 1:
            face[:, -1] = fa[:, -1]                    # the open top: the cell below
        u = np.clip(f.face(a) + k * face, -s.max_speed, s.max_speed)
        out = out.with_face(a, np.where(geo.free[a], u, f.face(a)))
    return out


def divergence(f: Fields, geo: Geometry) -> np.ndarray:
    """divergence.comp: (nx, ny, nz) div u, 0 in solid cells."""
    ih = geo.inv_h
    d = ((f.u[1:] - f.u[:-1]) * ih[0] + (f.v[:, 1:] - f.v[:, :-1]) * ih[1]
         + (f.w[:, :, 1:] - f.w[:, :, :-1]) * ih[2])
    return np.where(geo.solid, 0.0, d)


def relax(p: np.ndarray, div: np.ndarray, geo: Geometry) -> np.ndarray:
    """pressure.glsl's relaxed() at every cell (one Jacobi iteration)."""
    ih2 = geo.inv_h ** 2
    q = np.pad(p, 1)
    total = (ih2[0] * (q[:-2, 1:-1, 1:-1] + q[2:, 1:-1, 1:-1])
             + ih2[1] * (q[1:-1, :-2, 1:-1] + q[1:-1, 2:, 1:-1])
             + ih2[2] * (q[1:-1, 1:-1, :-2] + q[1:-1, 1:-1, 2:]))
    return (total - div) * geo.inv_diag


def red_black(p: np.ndarray, div: np.ndarray, geo: Geometry, omega: float = 1.0
              ) -> np.ndarray:
    """One red-black Gauss-Seidel iteration over-relaxed by ``omega`` (rbgs.comp): parity 0,
    then 1."""
    i, j, k = np.meshgrid(*(np.arange(n) for n in geo.cells), indexing="ij")
    parity = (i + j + k) % 2
    for colour in (0, 1):
        p = np.where(parity == colour, p + omega * (relax(p, div, geo) - p), p)
    return p


def subtract(f: Fields, p: np.ndarray, geo: Geometry) -> Fields:
    """gradient.comp: u -= grad p on the free faces (p = 0 beyond the open top)."""
    out = f
    for a in range(3):
        after = [(0, 0)] * 3
        after[a] = (0, 1)
        before = [(0, 0)] * 3
        before[a] = (1, 0)
        grad = (np.pad(p, after) - np.pad(p, before)) * geo.inv_h[a]
        out = out.with_face(a, np.where(geo.free[a], f.face(a) - grad, f.face(a)))
    return out


def step(state: np.ndarray, geo: Geometry, s: FluidSettings, dt: float, spheres: np.ndarray,
         values: np.ndarray, pressure: np.ndarray | None = None,
         iterations: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """One FluidGrid.step in float64: (new state in the GPU layout, pressure (nx, ny, nz)).
    ``pressure``: the last step's (the warm start; zeros when None or without warm start)."""
    f = from_state(state)
    if dt == 0.0:
        return to_state(f, s.ambient), (np.zeros(geo.cells) if pressure is None else pressure)
    f = advect(f, geo, s, dt, spheres, values)
    if s.vorticity > 0.0:
        f = confine(f, geo, s, dt)
    div = divergence(f, geo)
    p = np.zeros(geo.cells) if pressure is None or not s.warm_start else pressure.copy()
    for _ in range(s.iterations if iterations is None else iterations):
        p = relax(p, div, geo) if s.solver == "jacobi" else red_black(p, div, geo,
                                                                       s.relaxation)
    f = subtract(f, p, geo)
    return to_state(f, s.ambient), p
