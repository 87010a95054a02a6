"""The ``[particles.fluid]`` table: the coarse 3D grid fluid the particles are advected through.

A staggered (MAC) grid of ``cells`` over the box ``lo``..``hi`` (simulation coordinates: world
minus the pass's origin, metres, y up). Each step: semi-Lagrangian advection of velocity and
temperature, the sources (the emitters: temperature and a push), buoyancy, optional vorticity
confinement, then a pressure projection by ``iterations`` Jacobi or red-black Gauss-Seidel
sweeps (from the last step's pressure: warm start). Occluder cells are solid (free-slip); the
box walls are closed (free-slip) except the top when ``open_top``. See
:mod:`noisefx.effects.particles.fluid`.

Defaults are sized for llvmpipe (2 cores): 32 x 48 x 32 cells of 6.25 cm over a 2 x 3 x 2 m
box and 10 warm-started red-black Gauss-Seidel iterations over-relaxed by 1.6, ~9 ms a step
unloaded (advection ~3 ms, an iteration ~0.4 ms). In a rising plume they leave max |div u|
~0.02 1/s against velocity gradients up to 9 1/s (plain Gauss-Seidel: 0.13; 20 iterations:
0.008). The mean (~0.002 1/s) hardly falls with more iterations: the smooth error modes of
the pressure need a multigrid. A GPU affords 64-128 cells per axis and more iterations.
"""

# setting() returns dataclasses.Field objects (like field()); RUF009 cannot see that.
# ruff: noqa: RUF009

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any, ClassVar

from noisefx.schema.fields import Rule, setting
from noisefx.schema.kinds import Bool, Choice, Float, Int, Vec

Vec3 = tuple[float, float, float]
Cells = tuple[int, int, int]
MIN_CELLS, MAX_CELLS = 4, 128
MAX_ITERATIONS = 1000
MAX_STEP_EVERY = 16            # fluid.step_every: the fluid advances at least every 16 steps
SOLVERS = ("jacobi", "rbgs")
BOX = Vec(3, Float(-1e5, 1e5))


@dataclass(frozen=True)
class BoxOrdered(Rule):
    """``hi`` must exceed ``lo`` on every axis."""

    def check(self, obj: Any, prefix: str) -> Iterator[tuple[str, object, str]]:
        bad = [a for a, lo, hi in zip("xyz", obj.lo, obj.hi, strict=True) if not hi > lo]
        if bad:
            yield ("hi", obj.hi, f"greater than {prefix}.lo ({list(obj.lo)}) on every axis; "
                                 f"not on {', '.join(bad)}")

    def doc(self) -> str:
        return "`hi` > `lo` on every axis"


@dataclass(frozen=True)
class FluidSettings:
    """A coarse grid fluid on the GPU (compute shaders) whose velocity the particles sample
    trilinearly: semi-Lagrangian advection, buoyancy from a temperature field the emitters
    feed, optional vorticity confinement, pressure projection (Jacobi or red-black
    Gauss-Seidel), occluders as solid free-slip boundaries."""

    enabled: bool = setting(True, Bool(),
                            "simulate the fluid and advect the particles through it (false: "
                            "no grid is built)")
    cells: Cells = setting((32, 48, 32), Vec(3, Int(MIN_CELLS, MAX_CELLS)),
                           "grid cells along x, y, z (staggered velocity: one face per cell "
                           "per axis, plus the far wall)")
    lo: Vec3 = setting((-1.0, 0.0, -1.0), BOX,
                       "the grid box's lower corner in simulation coordinates (world minus "
                       "the pass's origin), metres")
    hi: Vec3 = setting((1.0, 3.0, 1.0), BOX, "the grid box's upper corner, metres")
    iterations: int = setting(10, Int(0, MAX_ITERATIONS),
                              "pressure iterations per step, each about one pass over the "
                              "cells (0: none; the last step's pressure gradient is still "
                              "subtracted with `warm_start`)")
    step_every: int = setting(1, Int(1, MAX_STEP_EVERY),
                              "advance the fluid every this many particle steps, by that "
                              "many steps' time at once, and hold its field in between (1: "
                              "every step). The particles' step measures what it costs: "
                              "`noisefx report particles`, the fluid-rate rows")
    warm_start: bool = setting(True, Bool(),
                               "start each projection from the last step's pressure (false: "
                               "from 0; the pressure then is no state)")
    solver: str = setting("rbgs", Choice(SOLVERS),
                          "pressure solver: jacobi, or rbgs (red-black Gauss-Seidel, "
                          "over-relaxed by `relaxation`: ~1.3x the cost per iteration on "
                          "llvmpipe, several times the convergence)")
    relaxation: float = setting(1.6, Float(1.0, 1.95),
                                "rbgs over-relaxation factor omega (p += omega (p_GS - p); 1: "
                                "plain Gauss-Seidel); in a plume on the default grid 10 "
                                "iterations at 1.6 leave less divergence than 40 at 1")
    buoyancy: float = setting(2.0, Float(-1e4, 1e4),
                              "upward acceleration per unit of temperature above `ambient`, "
                              "m/s^2 (temperatures in the emitters' units, 1 = a hot plume; "
                              "in kelvin use g / T0 = 0.0335, Boussinesq air at 293 K)")
    cooling: float = setting(0.3, Float(0.0, 1e4),
                             "rate temperature relaxes to `ambient` (T - ambient decays as "
                             "exp(-cooling t)), 1/s")
    dissipation: float = setting(0.1, Float(0.0, 1e4),
                                 "velocity decay rate (u decays as exp(-dissipation t)), 1/s")
    vorticity: float = setting(0.0, Float(0.0, 1e3),
                               "vorticity confinement strength epsilon (force epsilon h (N x "
                               "omega), Fedkiw et al. 2001); 0: off (its two passes are not "
                               "built)")
    ambient: float = setting(0.0, Float(-1e4, 1e4),
                             "temperature of the surrounding air (the grid starts at it; "
                             "buoyancy acts on T - ambient)")
    source_rate: float = setting(10.0, Float(0.0, 1e4),
                                 "how fast a source drives the cells it covers towards its "
                                 "temperature (and pushes towards its velocity): rate at its "
                                 "centre, falling smoothly to 0 at its radius, 1/s")
    max_speed: float = setting(20.0, Float(0.0, 1e5, lo_open=True),
                               "clamp on each velocity component after the forces, m/s (keeps "
                               "huge temperatures finite; advection is stable at any speed)")
    open_top: bool = setting(True, Bool(),
                             "the box's top (y = hi) is open: pressure 0 beyond it, flow "
                             "leaves (and enters) freely; the other walls are closed")

    RULES: ClassVar[tuple[Rule, ...]] = (BoxOrdered(),)

    @property
    def cell_size(self) -> Vec3:
        """Edge lengths of one cell, metres."""
        x, y, z = ((hi - lo) / n for lo, hi, n in zip(self.lo, self.hi, self.cells, strict=True))
        return x, y, z
