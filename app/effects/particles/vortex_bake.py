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
"""

from __future__ import annotations

from typing import Any

import moderngl
import numpy as np

from noisefx.effects.particles.limits import BAKE_GROUP, BAKE_IMAGE, GLSL_DEFINES
from noisefx.effects.particles.vortex import VortexSettings, bind_vortex, vortex_defines
from noisefx.passes.api import BuildContext, set_uniforms

IMAGE_UNIT = BAKE_IMAGE         # bound just before the dispatch (as the fluid's kernels do)


class VortexBake:
    """A 3D RGBA32F texture of the vortex velocity at cell centres, refreshed per step."""

    def __init__(self, build: BuildContext, settings: VortexSettings, lo: Any, hi: Any,
                 occluder_values: dict[str, Any], fluid: Any = None) -> None:
        self.settings = settings
        self.fluid = fluid
        self.noise = build.noise
        self.cells = tuple(int(c) for c in settings.grid)
        self.lo = np.asarray(lo, dtype=np.float64)
        self.hi = np.asarray(hi, dtype=np.float64)
        defines = {**GLSL_DEFINES, **vortex_defines(settings)}
        if fluid is not None:
            defines["PARTICLES_FLUID"] = 1
        self.shader = build.compute("particles/vortex_bake.comp", defines)
        self.texture = build.res.texture3d("particles/vortex_grid", self.cells, 4, dtype="f4")
        self.texture.filter = (moderngl.LINEAR, moderngl.LINEAR)
        self.texture.repeat_x = self.texture.repeat_y = self.texture.repeat_z = False
        self.unit = build.slots.texture_unit("particles/vortex_grid")
        set_uniforms(self.shader, {**occluder_values,
                                   "u_bake_lo": tuple(self.lo), "u_bake_hi": tuple(self.hi),
                                   "u_bake_cells": self.cells})

    def step(self, t: float, seed: int, origin: Any) -> None:
        """Bake the field at the step's start time ``t``."""
        bind_vortex(self.noise, self.shader, self.settings, t, seed, origin)
        if self.fluid is not None:
            self.fluid.bind(self.shader)
        self.texture.bind_to_image(IMAGE_UNIT, read=False, write=True)
        groups = (-(-self.cells[0] // BAKE_GROUP), self.cells[1], self.cells[2])   # G x 1 x 1
        self.shader.run(*groups)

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
