"""The velocity field baked on a grid once per step (``[particles.vortex] grid``): the
vortex plus the grid fluid (resampled from its staggered faces at cell centres).

Exact curl noise costs ~50 ms per 200k evaluations on llvmpipe (three flow-noise gradients per
octave, the solid ramps), and RK2 evaluates it twice per particle per substep. Baking it at
the cells of a grid over the fluid box (a compute shader, ``glsl/particles/vortex_bake.comp``)
and sampling it trilinearly - one fetch per RK stage, also for the fluid's three staggered
ones - makes the step's cost independent of the noise. The price: the
field is frozen over the step (the RK stages' time offsets are ignored), detail below two
cells is lost, and trilinear interpolation of a divergence-free field is not exactly
divergence-free (measured in tests/test_particles_step.py). Tests and the convergence sweep
use the exact field.

The vortex's bake is the dear part (the fluid's resample is cheap), and its inputs change
only with its clock: :class:`VortexBake` bakes the vortex alone at *key* steps and, every
step, mixes the two key bakes around the step linearly in time and adds the fluid
(``bake_every`` > 1), or bakes it once when the clock stands still (``speed`` = 0: nothing
it depends on changes; the grid then equals the per-step bake's bit for bit). With
``bake_every`` = 1 and a running clock it bakes vortex + fluid in one kernel every step. A key
bake depends only on its step's time and the seed, so replaying from a snapshot gives the same
grids.
"""

from __future__ import annotations

from typing import Any

import moderngl
import numpy as np

from noisefx.effects.particles.limits import (
    BAKE_GROUP,
    BAKE_IMAGE,
    BAKE_KEY_IMAGES,
    GLSL_DEFINES,
)
from noisefx.effects.particles.vortex import VortexSettings
from noisefx.effects.particles.vortex_program import bind_vortex, vortex_defines
from noisefx.passes.api import BuildContext, set_uniforms

IMAGE_UNIT = BAKE_IMAGE         # bound just before the dispatch (as the fluid's kernels do)


class VortexBake:
    """A 3D RGBA32F texture of the velocity (vortex + fluid) at cell centres, refreshed per
    step; with key bakes (``bake_every`` > 1 or a still clock) two more of the vortex alone."""

    def __init__(self, build: BuildContext, settings: VortexSettings, lo: Any, hi: Any,
                 occluder_values: dict[str, Any], fluid: Any = None,
                 keyed: bool | None = None) -> None:
        """``keyed``: None bakes the vortex at key steps when ``bake_every`` > 1 or its clock
        stands still; False bakes vortex + fluid every step (what tests compare against)."""
        self.settings = settings
        self.fluid = fluid
        self.noise, self.res, self.ctx = build.noise, build.res, build.ctx
        self.cells = tuple(int(c) for c in settings.grid)
        self.lo = np.asarray(lo, dtype=np.float64)
        self.hi = np.asarray(hi, dtype=np.float64)
        self.every = int(settings.bake_every)
        self.still = settings.speed == 0.0           # the clock stands: one key bake for all
        self.keyed = (self.still or self.every > 1) if keyed is None else keyed
        defines = {**GLSL_DEFINES, **vortex_defines(settings)}
        if fluid is not None:
            defines["PARTICLES_FLUID"] = 1
        box = {"u_bake_lo": tuple(self.lo), "u_bake_hi": tuple(self.hi),
               "u_bake_cells": self.cells}
        self.texture = self._grid("particles/vortex_grid")
        self.texture.filter = (moderngl.LINEAR, moderngl.LINEAR)
        self.unit = build.slots.texture_unit("particles/vortex_grid")
        if self.keyed:
            self.shader = build.compute("particles/vortex_bake.comp",
                                        {**defines, "VORTEX_BAKE_KEY": 1})
            self.combine = build.compute("particles/vortex_bake.comp",
                                         {**defines, "VORTEX_BAKE_COMBINE": 1})
            set_uniforms(self.combine, box)
            self.keys = [self._grid(f"particles/vortex_key{i}") for i in range(2 - self.still)]
            if self.still:
                self.keys.append(self.keys[0])     # one key bake, for every step
        else:
            self.shader = build.compute("particles/vortex_bake.comp", defines)
        set_uniforms(self.shader, {**occluder_values, **box})
        self.held: tuple[int, int, int] | None = None   # (seed, first key step, second)
        self.key_bakes = 0                              # vortex bakes so far (tests)

    def _grid(self, name: str) -> moderngl.Texture3D:
        """An RGBA32F texture of the bake's cells, clamped at its edges."""
        tex = self.res.texture3d(name, self.cells, 4, dtype="f4")
        tex.repeat_x = tex.repeat_y = tex.repeat_z = False
        return tex

    def _groups(self) -> tuple[int, int, int]:
        return -(-self.cells[0] // BAKE_GROUP), self.cells[1], self.cells[2]   # G x 1 x 1

    def step(self, t: float, seed: int, origin: Any, index: int | None = None,
             dt: float = 0.0) -> None:
        """Bake the field of the step starting at ``t`` (step ``index`` of ``dt`` seconds:
        ``t = index dt``; needed with key bakes).

        Barriers (OpenGL 4.6 core, 7.13.2 Shader Memory Access Synchronization; image stores
        are incoherent with the texture fetches of other commands): before the grid is
        written, SHADER_IMAGE_ACCESS_BARRIER_BIT, so the stores wait for the fetches the
        last step made of it (write after read); after it, TEXTURE_FETCH_BARRIER_BIT, so the
        step's fetches through ``u_vortex_grid`` see this bake (read after write). llvmpipe
        runs commands in order and forgives both; other drivers need them."""
        self.ctx.memory_barrier(moderngl.SHADER_IMAGE_ACCESS_BARRIER_BIT)
        if not self.keyed:
            bind_vortex(self.noise, self.shader, self.settings, t, seed, origin)
            if self.fluid is not None:
                self.fluid.bind(self.shader)
            self.texture.bind_to_image(IMAGE_UNIT, read=False, write=True)
            self.shader.run(*self._groups())
            self.ctx.memory_barrier(moderngl.TEXTURE_FETCH_BARRIER_BIT)
            return
        if index is None:
            raise ValueError("a keyed vortex bake needs the step's index")
        first = 0 if self.still else index - index % self.every
        second = first if self.still else first + self.every
        self._keys(seed, origin, first, second, dt)
        mix = 0.0 if self.still else (index - first) / self.every
        self.combine["u_bake_mix"].value = mix
        if self.fluid is not None:
            self.fluid.bind(self.combine)
        self.keys[0].bind_to_image(BAKE_KEY_IMAGES[0], read=True, write=False)
        self.keys[1].bind_to_image(BAKE_KEY_IMAGES[1], read=True, write=False)
        self.texture.bind_to_image(IMAGE_UNIT, read=False, write=True)
        self.combine.run(*self._groups())
        self.ctx.memory_barrier()

    def _keys(self, seed: int, origin: Any, first: int, second: int, dt: float) -> None:
        """Make ``keys`` the vortex at steps ``first`` and ``second`` (kept while they are;
        the old second key becomes the first when the steps move on by one interval)."""
        held = self.held
        if held == (seed, first, second):
            return
        if held is not None and held[0] == seed and held[2] == first and first != second:
            self.keys.reverse()
            todo = [(1, second)]
        elif first == second:
            todo = [(0, first)]
        else:
            todo = [(0, first), (1, second)]
        for i, key in todo:
            bind_vortex(self.noise, self.shader, self.settings, key * dt, seed, origin)
            self.keys[i].bind_to_image(IMAGE_UNIT, read=False, write=True)
            self.shader.run(*self._groups())
            self.key_bakes += 1
        self.ctx.memory_barrier()
        self.held = (seed, first, second)

    def bind(self, program: Any) -> None:
        """Bind the grid to the step program's ``u_vortex_grid`` and its box uniforms."""
        self.texture.use(self.unit)
        set_uniforms(program, {"u_vortex_grid": self.unit, "u_vortex_grid_lo": tuple(self.lo),
                               "u_vortex_grid_hi": tuple(self.hi)})

    def values(self) -> np.ndarray:
        """The baked velocities, (z, y, x, 3) float32 (tests)."""
        data = np.frombuffer(self.texture.read(), dtype=np.float32)
        nx, ny, nz = self.cells
        return data.reshape(nz, ny, nx, 4)[..., :3].copy()
