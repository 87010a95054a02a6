"""The coarse grid fluid the particles are advected through (paper section 5: "each particle
is simulated using fluid dynamics"), in compute shaders (``glsl/particles/fluid/``).

Grid: a staggered (MAC) grid of ``settings.cells`` cells over the box ``lo``..``hi`` in
simulation coordinates (world minus ``origin``, float64, metres, y up). One RGBA32F 3D texture
of ``cells + 1`` texels per axis holds the state: texel (i, j, k) = (u of the x-face at grid
(i, j + 1/2, k + 1/2), v of the y-face at (i + 1/2, j, k + 1/2), w of the z-face at (i + 1/2,
j + 1/2, k), temperature of cell (i, j, k)); entries outside an array's own range are padding
(0, temperature ambient). Particles sample it with ``glsl/particles/fluid_sample.glsl``
(:meth:`FluidGrid.bind`).

One :meth:`FluidGrid.step` (3 dispatches, 5 with vorticity, plus the iterations): advection
(semi-Lagrangian, explicit Euler back-trace, trilinear, clamped) with velocity decay and
cooling, buoyancy from the temperature at the step's start, the sources, the speed clamp and
the boundaries, in one pass -> vorticity confinement (``vorticity > 0``) -> divergence ->
``iterations`` Jacobi or red-black (over-relaxed) Gauss-Seidel sweeps from the last step's
pressure (``warm_start``; else 0) -> u -= grad p. Between steps the state is the projected one.

Boundaries: cells whose centre lies inside an occluder (``occluders_sdf < 0``) are solid; the
faces beside them and on closed walls are fixed at zero normal velocity (free-slip: nothing
constrains the tangential components) and the pressure equation has no term across them
(Neumann). The box's walls are closed except the top (y = hi) with ``open_top``: pressure 0
beyond it, so a plume leaves (and air may enter) there.

Deterministic: every invocation writes only its own texel, red-black sweeps read only the
other colour, no atomics; the same steps from the same state give bit-identical textures.
Twin: :mod:`noisefx.effects.particles.twin.fluid` (float64, the same operations). What it
costs and how far its projection gets: :mod:`noisefx.effects.particles.studies.fluid`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import moderngl
import numpy as np

from noisefx.effects.particles.fluid_settings import FluidSettings
from noisefx.effects.particles.limits import (
    FLUID_GROUP,
    FLUID_IMAGES,
    GLSL_DEFINES,
    MAX_FLUID_SOURCES,
)
from noisefx.effects.particles.twin.fluid import ground_columns
from noisefx.passes.api import BuildContext, set_uniforms
from noisefx.passes.ground import Ground
from noisefx.passes.solids import Solid, occluder_uniforms

MAX_TEMPERATURE = 1e30           # source temperatures are clamped to +- this (float32 safe)
MAX_DT = 1e6                     # seconds; a longer step is an error, not a clamp
SHADERS = ("advect", "divergence", "gradient")
# image units of the kernels (limits.FLUID_IMAGES, the FLUID_IMAGE_* defines of
# glsl/particles/fluid/*.comp; bound right before each dispatch, so they do not need the Slots
# table, which is for texture units)
STATE, STATE_OUT, INFO, DIV, PRESSURE, PRESSURE_OUT, CURL = (
    FLUID_IMAGES[k] for k in ("STATE", "STATE_OUT", "INFO", "DIV", "PRESSURE", "PRESSURE_OUT",
                              "CURL"))


@dataclass(frozen=True)
class FluidSource:
    """What an emitter feeds the fluid: a ball (``center`` in simulation coordinates, metres;
    ``radius``, metres, at least one cell is used) that drives the temperature of the cells it
    covers towards ``temperature`` (the emitters' units; buoyancy acts on T - ambient) and
    pushes the flow towards ``velocity`` (m/s, per component, only where the component is
    non-zero), at ``source_rate`` at its centre falling smoothly to 0 at its edge."""

    center: tuple[float, float, float]
    radius: float
    temperature: float
    velocity: tuple[float, float, float] = (0.0, 0.0, 0.0)


def source_arrays(sources: Sequence[FluidSource], h: Any, max_speed: float
                  ) -> tuple[np.ndarray, np.ndarray]:
    """The sources as the kernels get them, float64 (n, 4) each: (centre, radius at least the
    largest cell edge) and (velocity clamped to +-max_speed, temperature clamped to
    +-MAX_TEMPERATURE). Raises ValueError for a NaN or infinite value (but the temperature,
    which may be +-inf: clamped)."""
    n = len(sources)
    spheres, values = np.zeros((n, 4)), np.zeros((n, 4))
    largest = float(np.max(h))
    for i, src in enumerate(sources):
        t = float(src.temperature)
        if math.isnan(t) or not all(map(math.isfinite, (*src.center, src.radius,
                                                         *src.velocity))):
            raise ValueError(f"fluid source {i}: not finite ({src})")
        spheres[i, :3] = src.center
        spheres[i, 3] = max(abs(float(src.radius)), largest)
        values[i, :3] = np.clip(np.asarray(src.velocity, dtype=np.float64), -max_speed,
                                max_speed)
        values[i, 3] = min(max(t, -MAX_TEMPERATURE), MAX_TEMPERATURE)
    return spheres, values


def _groups(size: Sequence[int]) -> tuple[int, int, int]:
    x, y, z = (-(-int(n) // g) for n, g in zip(size, FLUID_GROUP, strict=True))
    return x, y, z


class FluidGrid:
    """The grid fluid of one particles pass (see the module docstring)."""

    def __init__(self, build: BuildContext, settings: FluidSettings,
                 solids: Sequence[Solid] = (), origin: Any = (0.0, 0.0, 0.0),
                 ground: Ground | None = None) -> None:
        self.settings = s = settings
        self.ctx: moderngl.Context = build.ctx
        self.cells = tuple(int(n) for n in s.cells)
        self.lo = np.asarray(s.lo, dtype=np.float64)
        self.hi = np.asarray(s.hi, dtype=np.float64)
        self.h = (self.hi - self.lo) / np.asarray(self.cells, dtype=np.float64)
        self.origin = np.asarray(origin, dtype=np.float64).reshape(3)
        self.iterations = int(s.iterations)
        nx, ny, nz = self.cells
        self.size = (nx + 1, ny + 1, nz + 1)
        name = f"{build.name}/fluid"
        res = build.res
        # the state and the advection's target, swapped every step (bind() each frame)
        self.state, self.scratch = (res.texture3d(f"{name}/state{i}", self.size, 4, dtype="f4")
                                    for i in range(2))
        for tex in (self.state, self.scratch):
            tex.filter = (moderngl.LINEAR, moderngl.LINEAR)
            tex.repeat_x = tex.repeat_y = tex.repeat_z = False
        self.info = res.texture3d(f"{name}/cells", self.size, 4, dtype="f4")
        self.div = res.texture3d(f"{name}/divergence", self.cells, 2, dtype="f4")
        self.pressure = [res.texture3d(f"{name}/pressure", self.cells, 1, dtype="f4")]
        if s.solver == "jacobi":
            self.pressure.append(res.texture3d(f"{name}/pressure2", self.cells, 1, dtype="f4"))
        self.curl = (res.texture3d(f"{name}/curl", self.cells, 4, dtype="f4")
                     if s.vorticity > 0.0 else None)
        kernels = [*SHADERS, "jacobi" if s.solver == "jacobi" else "rbgs"]
        if self.curl is not None:
            kernels += ["curl", "confine"]
        self.kernels = {k: build.compute(f"particles/fluid/{k}.comp", GLSL_DEFINES)
                        for k in kernels}
        self.unit = build.slots.texture_unit(f"{build.name}/fluid_velocity")
        inv_h = 1.0 / self.h
        self._grid = {"u_cells": self.cells, "u_lo": tuple(self.lo), "u_h": tuple(self.h),
                      "u_inv_h": tuple(inv_h), "u_inv_h2": tuple(inv_h * inv_h),
                      "u_open_top": int(s.open_top), "u_ambient": float(s.ambient),
                      "u_max_speed": float(s.max_speed)}
        for kernel in self.kernels.values():
            set_uniforms(kernel, self._grid)
        self.ground = ground
        self._solids(build, solids)
        self.reset()

    # -- set-up --------------------------------------------------------------------------------

    def _solids(self, build: BuildContext, solids: Sequence[Solid]) -> None:
        """Classify the cells once (the occluders and the ground are static): solid flag and
        the pressure equation's inverse diagonal (glsl/particles/fluid/solids.comp). With a
        ground the cells whose centre is below it are solid: its height at every column's
        centre, computed by the float64 twin, is an (nx, nz) R32F texture the shader reads."""
        defines = dict(GLSL_DEFINES)
        values = {**self._grid, **occluder_uniforms(tuple(solids), self.origin)}
        columns = None
        if self.ground is not None:
            defines["FLUID_GROUND"] = 1
            heights = ground_columns(self.settings, self.ground, self.origin)   # (nx, nz)
            columns = build.res.texture(f"{build.name}/fluid/ground", heights.shape, 1,
                                        np.ascontiguousarray(heights.T).tobytes(), dtype="f4")
            unit = build.slots.texture_unit(f"{build.name}/fluid_ground")
            columns.use(unit)
            values["u_ground"] = unit
        shader = build.compute("particles/fluid/solids.comp", defines)
        set_uniforms(shader, values)
        self.info.bind_to_image(INFO, read=False, write=True)
        shader.run(*_groups(self.size))
        self.ctx.memory_barrier()
        self._fluid = ~self.solid_cells()

    def _run(self, kernel: str, size: Sequence[int], images: dict[int, tuple[Any, str]],
             **uniforms: Any) -> None:
        shader = self.kernels[kernel]
        set_uniforms(shader, uniforms)
        for unit, (tex, access) in images.items():
            tex.bind_to_image(unit, read="r" in access, write="w" in access)
        shader.run(*_groups(size))
        self.ctx.memory_barrier()

    def reset(self) -> None:
        """Still air at ambient temperature, pressure 0."""
        data = np.zeros((*self.size[::-1], 4), dtype=np.float32)
        data[..., 3] = self.settings.ambient
        self.state.write(data.tobytes())
        self.pressure[0].write(bytes(4 * int(np.prod(self.cells))))

    # -- stepping ------------------------------------------------------------------------------

    def step(self, dt: float, sources: Sequence[FluidSource] = (),
             iterations: int | None = None) -> None:
        """Advance by ``dt`` seconds (0 <= dt <= MAX_DT; 0 changes nothing) with the
        emitters' ``sources`` (at most MAX_FLUID_SOURCES); ``iterations`` overrides the
        settings' pressure iterations for this step (sweeps)."""
        dt = float(dt)
        if not (0.0 <= dt <= MAX_DT):
            raise ValueError(f"fluid step dt = {dt!r}: must be in 0..{MAX_DT:g} s")
        if len(sources) > MAX_FLUID_SOURCES:
            raise ValueError(f"{len(sources)} fluid sources: at most {MAX_FLUID_SOURCES}")
        if dt == 0.0:
            return
        s = self.settings
        self._run("advect", self.size, {STATE: (self.state, "r"), STATE_OUT: (self.scratch, "w"),
                                        INFO: (self.info, "r")},
                  u_dt=dt, u_decay=math.exp(-s.dissipation * dt),
                  u_cool=math.exp(-s.cooling * dt), u_rate_dt=s.source_rate * dt,
                  u_buoyancy_dt=s.buoyancy * dt, **self._source_uniforms(sources))
        self.state, self.scratch = self.scratch, self.state
        if self.curl is not None:
            self._run("curl", self.cells, {STATE: (self.state, "r"), INFO: (self.info, "r"),
                                           CURL: (self.curl, "w")})
            self._run("confine", self.size, {STATE: (self.state, "rw"), INFO: (self.info, "r"),
                                             CURL: (self.curl, "r")},
                      u_confine_dt=s.vorticity * float(np.mean(self.h)) * dt)
        self._project(self.iterations if iterations is None else int(iterations))

    def _source_uniforms(self, sources: Sequence[FluidSource]) -> dict[str, Any]:
        spheres, values = source_arrays(sources, self.h, self.settings.max_speed)
        sphere = np.zeros((MAX_FLUID_SOURCES, 4), dtype=np.float32)
        value = np.zeros((MAX_FLUID_SOURCES, 4), dtype=np.float32)
        sphere[:len(sources)], value[:len(sources)] = spheres, values
        return {"u_source_count": len(sources), "u_push": int(bool(values[:, :3].any())),
                "u_source_sphere": sphere, "u_source_value": value}

    def _project(self, iterations: int) -> None:
        p = self.pressure
        self._run("divergence", self.cells, {STATE: (self.state, "r"), INFO: (self.info, "r"),
                                             DIV: (self.div, "w"), PRESSURE: (p[0], "w")},
                  u_zero_pressure=int(not self.settings.warm_start))
        common = {DIV: (self.div, "r")}
        nx, ny, nz = self.cells
        for _ in range(max(iterations, 0)):
            if len(p) == 2:
                self._run("jacobi", self.cells, {**common, PRESSURE: (p[0], "r"),
                                                 PRESSURE_OUT: (p[1], "w")})
                p.reverse()                   # the newest pressure is always p[0]
            else:
                for parity in (0, 1):
                    self._run("rbgs", ((nx + 1) // 2, ny, nz),
                              {**common, PRESSURE: (p[0], "rw")}, u_parity=parity,
                              u_omega=self.settings.relaxation)
        self._run("gradient", self.size, {STATE: (self.state, "rw"), INFO: (self.info, "r"),
                                          PRESSURE: (p[0], "r")})

    # -- for the particles ---------------------------------------------------------------------

    @property
    def velocity(self) -> moderngl.Texture3D:
        """The state texture (what ``u_fluid_velocity`` samples; one of two, swapped by
        every step)."""
        return self.state

    def uniforms(self) -> dict[str, Any]:
        """The uniforms of ``glsl/particles/fluid_sample.glsl`` but the sampler's unit."""
        return {"u_fluid_lo": tuple(map(float, self.lo)),
                "u_fluid_inv_h": tuple(map(float, 1.0 / self.h)),
                "u_fluid_cells": tuple(map(float, self.cells)),
                "u_fluid_ambient": float(self.settings.ambient)}

    def bind(self, program: Any) -> None:
        """Bind the velocity texture to ``program``'s ``u_fluid_velocity`` (its own texture
        unit from the Slots table) and set the other uniforms of fluid_sample.glsl; call it
        after every step (the state texture alternates)."""
        self.state.use(self.unit)
        set_uniforms(program, {"u_fluid_velocity": self.unit, **self.uniforms()})

    # -- state ---------------------------------------------------------------------------------

    def snapshot(self) -> bytes:
        """The whole state, exact: velocity and temperature, and the pressure (the next
        projection's first guess) with ``warm_start``."""
        snap = bytes(self.state.read())
        return snap + bytes(self.pressure[0].read()) if self.settings.warm_start else snap

    def restore(self, snapshot: bytes) -> None:
        n_state = int(np.prod(self.size)) * 16
        n_pressure = int(np.prod(self.cells)) * 4 if self.settings.warm_start else 0
        if not isinstance(snapshot, bytes | bytearray) or len(snapshot) != n_state + n_pressure:
            raise ValueError("not a snapshot of this fluid grid (expected "
                             f"{n_state + n_pressure} bytes)")
        self.state.write(snapshot[:n_state])
        if n_pressure:
            self.pressure[0].write(snapshot[n_state:])

    def state_array(self) -> np.ndarray:
        """The state as float32 (nz + 1, ny + 1, nx + 1, 4): [k, j, i] = (u, v, w, T)."""
        return np.frombuffer(self.state.read(), dtype=np.float32).reshape(
            *self.size[::-1], 4).copy()

    def solid_cells(self) -> np.ndarray:
        """bool (nz, ny, nx): cells inside an occluder."""
        nx, ny, nz = self.cells
        return self.info_array()[:nz, :ny, :nx, 0] > 0.5

    def info_array(self) -> np.ndarray:
        """The static cell info (glsl/particles/fluid/info.glsl) as float32 (nz + 1, ny + 1,
        nx + 1, 4): solid flag, inverse pressure diagonal, free-face bits."""
        return np.frombuffer(self.info.read(), dtype=np.float32).reshape(
            *self.size[::-1], 4).copy()

    def pressure_array(self) -> np.ndarray:
        """The last projection's pressure (m^2/s: u -= grad p) as float32 (nz, ny, nx)."""
        return np.frombuffer(self.pressure[0].read(), dtype=np.float32).reshape(
            self.cells[::-1]).copy()

    def divergence(self) -> tuple[float, float]:
        """(max, mean) |div u| over the fluid cells of the current (projected) state, 1/s."""
        self._run("divergence", self.cells, {STATE: (self.state, "r"), INFO: (self.info, "r"),
                                             DIV: (self.div, "w"),
                                             PRESSURE: (self.pressure[0], "w")},
                  u_zero_pressure=0)
        div = np.abs(np.frombuffer(self.div.read(), dtype=np.float32).reshape(
            *self.cells[::-1], 2)[..., 0].astype(np.float64))
        fluid = self._fluid
        if not fluid.any():
            return 0.0, 0.0
        return float(div[fluid].max()), float(div[fluid].mean())
