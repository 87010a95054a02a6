"""The velocity field the particles are advected by, in float64: the twins of
``glsl/particles/field.glsl`` and of what it samples.

A field is a callable ``field(points (N, 3), dt_offset (N,) or float) -> (N, 3)`` in
simulation coordinates (metres from the pass's origin), ``dt_offset`` seconds after the step's
start (:data:`Field`). :func:`scene_field` builds the exact one (drift + the vortex twin
:func:`noisefx.effects.particles.twin.vortex.vortex_velocity` + the grid fluid sampled from its
velocity texture when one is given: :class:`FluidSampler`), :func:`simulation_field` the one a
:class:`~noisefx.effects.particles.particles.ParticleSimulation` steps with, also when it
bakes vortex + fluid on a grid (``[particles.vortex] grid``: :class:`BakedSampler`, the baked
texture read back, sampled as GL LINEAR with clamp-to-edge, frozen over the step; :func:`bake`
is the twin of the bake itself). The solids come from the caller (the pass's, from the solids
service), never from another pass.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from noisefx.effects.particles.twin import fluid as twin_fluid
from noisefx.effects.particles.twin.vortex import vortex_velocity

Field = Callable[[np.ndarray, Any], np.ndarray]


def scene_field(settings: Any, time: float, seed: int, solids: Sequence[Any] = (),
                fluid: Callable[[np.ndarray], np.ndarray] | None = None,
                vortex: bool = True) -> Field:
    """The field the pass advects by in the step starting at scene time ``time``: ``drift``
    + the vortex twin at ``time + dt_offset`` + ``fluid(points)`` (a sampler of the grid's
    velocity, frozen over the step; :func:`fluid_sampler`) when given. ``vortex`` False leaves
    the vortex out (tests of the step's own logic)."""
    drift = np.asarray(settings.drift, dtype=np.float64)
    origin = np.asarray(settings.origin, dtype=np.float64)

    def field(points: np.ndarray, dt_offset: Any) -> np.ndarray:
        pts = np.asarray(points, dtype=np.float64)
        u = np.broadcast_to(drift, pts.shape).copy()
        if vortex and len(pts):
            off = np.broadcast_to(np.asarray(dt_offset, dtype=np.float64), pts.shape[:1])
            u += vortex_velocity(pts, time + off, settings.vortex, seed, solids, origin)
        if fluid is not None and len(pts):
            u += fluid(pts)
        return u

    return field


def simulation_field(sim: Any, time: float) -> Field:
    """The field ``sim`` (a :class:`ParticleSimulation`) advects by in the step starting at
    scene time ``time``, read after that step: with a baked grid, drift + the grid (read back);
    otherwise the exact field with the grid fluid's texture (read back) if it has one."""
    if getattr(sim, "bake", None) is not None:
        drift = np.asarray(sim.settings.drift, dtype=np.float64)
        grid = BakedSampler.of(sim.bake)

        def baked(points: np.ndarray, dt_offset: Any) -> np.ndarray:
            return drift + grid(points)
        return baked
    fluid = FluidSampler.of(sim.fluid) if sim.fluid is not None else None
    return scene_field(sim.settings, time, sim.seed, sim.solids, fluid=fluid)


@dataclass(frozen=True)
class BakedSampler:
    """``particles_field`` with VORTEX_BAKED (``glsl/particles/field.glsl``) minus the drift:
    the baked grid (z, y, x, 3) at uvw = (p - lo) / (hi - lo), GL LINEAR between texel centres
    = cell centres, clamped to the edge texels beyond the box."""

    values: np.ndarray         # (nz, ny, nx, 3)
    lo: np.ndarray
    hi: np.ndarray

    @classmethod
    def of(cls, bake: Any) -> BakedSampler:
        """From a :class:`~noisefx.effects.particles.vortex_bake.VortexBake` (reads it back)."""
        f32 = lambda x: np.asarray(x, dtype=np.float32).astype(np.float64)  # noqa: E731
        return cls(bake.values().astype(np.float64), f32(bake.lo), f32(bake.hi))

    def __call__(self, points: np.ndarray) -> np.ndarray:
        uvw = (np.asarray(points, dtype=np.float64) - self.lo) / (self.hi - self.lo)
        size = np.array(self.values.shape[2::-1], dtype=np.float64)       # (nx, ny, nz)
        return trilinear(self.values, uvw * size)


def bake_centres(cells: Sequence[int], lo: Any, hi: Any) -> np.ndarray:
    """Simulation coordinates of the baked grid's cell centres, (nz * ny * nx, 3) in the
    texture's order (x fastest): ``lo + (c + 1/2) / cells (hi - lo)``."""
    nx, ny, nz = (int(c) for c in cells)
    k, j, i = np.meshgrid(np.arange(nz), np.arange(ny), np.arange(nx), indexing="ij")
    c = np.stack([i, j, k], axis=-1).reshape(-1, 3) + 0.5
    lo, hi = np.asarray(lo, dtype=np.float64), np.asarray(hi, dtype=np.float64)
    return lo + c / np.asarray([nx, ny, nz], dtype=np.float64) * (hi - lo)


def bake(settings: Any, time: float, seed: int, solids: Sequence[Any] = (),
         fluid: Callable[[np.ndarray], np.ndarray] | None = None) -> BakedSampler:
    """The twin of ``glsl/particles/vortex_bake.comp``: the exact vortex (+ ``fluid``) at the
    cell centres of ``settings.vortex.grid`` over the fluid box at the step's start."""
    s = settings
    centres = bake_centres(s.vortex.grid, s.fluid.lo, s.fluid.hi)
    exact = scene_field(dataclasses.replace(s, drift=(0.0, 0.0, 0.0)), time, seed, solids,
                        fluid=fluid)
    nx, ny, nz = s.vortex.grid
    return BakedSampler(exact(centres, 0.0).reshape(nz, ny, nx, 3),
                        np.asarray(s.fluid.lo, dtype=np.float64),
                        np.asarray(s.fluid.hi, dtype=np.float64))


def trilinear(texture: np.ndarray, coords: np.ndarray) -> np.ndarray:
    """GL ``LINEAR`` filtering of a 3D texture with CLAMP_TO_EDGE: ``texture`` (D, H, W, C)
    (z, y, x as GL stores it), ``coords`` (N, 3) texel-space positions (x, y, z), texel (i, j,
    k)'s centre at (i + 0.5, j + 0.5, k + 0.5); float64 weights."""
    tex = np.asarray(texture, dtype=np.float64)
    top = np.array(tex.shape[2::-1], dtype=np.int64) - 1                    # (W, H, D) - 1
    g = np.asarray(coords, dtype=np.float64) - 0.5
    i0 = np.floor(g).astype(np.int64)
    f = g - i0
    out = np.zeros((len(g), tex.shape[3]))
    for corner in range(8):
        d = np.array([corner & 1, (corner >> 1) & 1, (corner >> 2) & 1])
        i = np.clip(i0 + d, 0, top)
        w = np.prod(np.where(d == 1, f, 1.0 - f), axis=1)
        out += w[:, None] * tex[i[:, 2], i[:, 1], i[:, 0]]
    return out


@dataclass(frozen=True)
class FluidSampler:
    """``fluid_velocity`` of ``glsl/particles/fluid_sample.glsl`` on a copy of the grid's
    state texture: each component trilinear between its own staggered faces, clamped at its
    array's ends (GL LINEAR filtering with the shader's clamp;
    :func:`noisefx.effects.particles.twin.fluid.velocity`), 0 outside the box."""

    fields: Any                # twin_fluid.Fields of the state texture (float64)
    lo: np.ndarray             # (3,) the uniforms' float32 values
    inv_h: np.ndarray
    cells: np.ndarray          # (3,) float

    @classmethod
    def of(cls, grid: Any) -> FluidSampler:
        """From a :class:`~noisefx.effects.particles.fluid.FluidGrid` (reads its texture back)."""
        u = grid.uniforms()
        f32 = lambda x: np.asarray(x, dtype=np.float32).astype(np.float64)  # noqa: E731
        return cls(twin_fluid.from_state(grid.state_array()), f32(u["u_fluid_lo"]),
                   f32(u["u_fluid_inv_h"]), f32(u["u_fluid_cells"]))

    def __call__(self, points: np.ndarray) -> np.ndarray:
        g = (np.asarray(points, dtype=np.float64) - self.lo) * self.inv_h
        inside = np.all((g >= 0.0) & (g <= self.cells), axis=1)
        out = np.zeros_like(g)
        if inside.any():
            out[inside] = twin_fluid.velocity(self.fields, g[inside])
        return out
