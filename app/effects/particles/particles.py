"""The particles pass (translucent phase) and its simulation (paper section 5).

:class:`ParticleSimulation` keeps the pool in two GPU buffers and advances it by transform
feedback (``glsl/particles/step.vert``) or by the same step in a compute kernel
(``glsl/particles/step.comp``; ``stepper``, :func:`stepper_of`: only the chosen one is built),
ping-ponging between them; before each particle step
the grid fluid (:mod:`noisefx.effects.particles.fluid`) takes its own step with the emitters as
heat sources (with ``fluid.step_every`` = N, at every N-th step index, by N steps' time;
its field is held in between). Everything depends only on the host's step index, the fixed
dt and the pass's seed, so replay from reset or a snapshot is bit-identical. The particles
move by the host's step clamped to ``max_dt`` and the vortex's clock advances by the same
clamped step (:func:`~noisefx.effects.particles.params.step_time`). The pass draws the current
buffer as sprites (``render = "sprites"``: GL points, or splatted by compute with ``sprites =
"splat"``) or hands it to the voxel renderer (``"voxels"``); only the chosen path is built.

Per-step counters (GL 4.3 storage buffer, summed over the steps since the last frame
statistics): NaN/Inf states respawned, the largest substep count and the substeps beyond the
first, summed over the particles.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import moderngl
import numpy as np

from noisefx.effects.particles.emitters import EmitterLayout
from noisefx.effects.particles.fluid import FluidGrid, FluidSource
from noisefx.effects.particles.limits import (
    ATTRIBUTES,
    GLSL_DEFINES,
    MAX_EMITTERS,
    STATE_BYTES,
    STATE_DTYPE,
    STEP_GROUP,
    VARYINGS,
    integrator_id,
    state_format,
)
from noisefx.effects.particles.look import frame_light_uniforms, look_defines, look_uniforms
from noisefx.effects.particles.params import StepParams, cfl_length, step_dt, step_time
from noisefx.effects.particles.settings import ParticlesSettings
from noisefx.effects.particles.splat import SpriteSplat
from noisefx.effects.particles.vortex_bake import VortexBake
from noisefx.effects.particles.vortex_program import bind_vortex, vortex_defines
from noisefx.effects.particles.voxels import VoxelRenderer
from noisefx.gl.caps import Capabilities, GLNeed
from noisefx.gl.context import ContextError
from noisefx.passes.api import BuildContext, FrameInputs, GLState, Pass, StepInputs, set_uniforms
from noisefx.passes.ground import Ground, GroundMap, placed
from noisefx.passes.solids import occluder_uniforms

# what the particles need of the context (the spec's ``requires``; the host checks it before
# building any pass): OpenGL 4.3 (the step's #version 430 storage block, the compute kernels)
# and a storage block in the vertex stage, which 4.3 allows a driver not to offer (the minimum
# of GL_MAX_VERTEX_SHADER_STORAGE_BLOCKS is 0)
GL_NEED = GLNeed("storage buffers in the step", 430,
                 limits=(("GL_MAX_VERTEX_SHADER_STORAGE_BLOCKS", 1),))
MAX_BUFFER_BYTES = 1 << 30             # per state buffer: 2M particles need 72 MB


class ParticleError(ContextError, ValueError):
    """A pool this context cannot hold or step (one line naming the limit; the CLI prints it
    and exits 2, as for any context that lacks what a scene needs)."""


def stepper_of(stepper: str, renderer: str) -> str:
    """The stepper that ``particles.stepper`` picks on ``renderer`` (the context's
    GL_RENDERER): ``auto`` is ``compute`` on llvmpipe, which runs the vertex stage (so the
    transform feedback) on one thread and compute on every core, and ``feedback`` elsewhere
    (the paper's path); ``feedback`` and ``compute`` are themselves."""
    if stepper != "auto":
        return stepper
    return "compute" if "llvmpipe" in str(renderer) else "feedback"


class ParticleSimulation:
    """The pool on the GPU, stepped by transform feedback or a compute kernel (the host's
    Simulation protocol; :attr:`stepper` says which, :func:`stepper_of`).
    ``extra_defines``: more defines of the step shader, for a study's variants only
    (``PARTICLES_PROFILE_NO_SPAWN``: :mod:`noisefx.effects.particles.studies.profile`)."""

    def __init__(self, build: BuildContext, settings: ParticlesSettings,
                 solids: tuple[Any, ...], extra_defines: dict[str, Any] | None = None) -> None:
        s = self.settings = settings
        ctx = self.ctx = build.ctx
        caps = Capabilities.of(ctx)
        lacking = GL_NEED.unmet(caps)                      # the spec's: the host checked it
        if lacking is not None:                            # first, a standalone build not
            raise ParticleError(f"particles need {lacking}")
        nbytes = s.count * STATE_BYTES
        if nbytes > MAX_BUFFER_BYTES:
            raise ParticleError(f"{s.count} particles need {nbytes >> 20} MiB per state "
                                f"buffer; the limit is {MAX_BUFFER_BYTES >> 20} MiB")
        self.origin = np.asarray(s.origin, dtype=np.float64)
        self.layout = EmitterLayout.of(s)
        ground = build.services.ground
        self.ground = (GroundMap.bake(ground, self.origin, s.ground_extent, s.ground_cell)
                       if ground is not None else None)
        self.params = StepParams.of(s, solids=solids, ground=self.ground)   # GPU's and twin's
        self.rates = tuple(e.rate for e in s.emitters)
        self.solids = solids
        self.noise = build.noise
        # the solids relative to the simulation origin, for the step and the bake alike
        self.occluder_values = occluder_uniforms(solids, self.origin)
        self.fluid = None
        defines: dict[str, Any] = {**GLSL_DEFINES,
                                   "PARTICLES_INTEGRATOR": integrator_id(s.integrator)}
        self.ground_texture = None
        if self.ground is not None:
            g = self.ground
            self.ground_texture = build.res.texture(
                "particles/ground", (g.cells + 1, g.cells + 1), 1,
                np.ascontiguousarray(g.heights, dtype=np.float32).tobytes(), dtype="f4")
            self.ground_unit = build.slots.texture_unit("particles/ground")
            defines["PARTICLES_GROUND"] = 1
        if s.fluid.enabled:
            self.fluid = FluidGrid(build, s.fluid, solids, self.origin,
                                   build.services.ground)
            defines["PARTICLES_FLUID"] = 1

        defines.update(vortex_defines(s.vortex))
        self.bake = None
        if s.vortex.baked:
            self.bake = VortexBake(build, s.vortex, s.fluid.lo, s.fluid.hi,
                                   self.occluder_values, self.fluid)
            defines["VORTEX_BAKED"] = 1
        self.buffers = [build.res.buffer(f"particles/state{i}", reserve=nbytes)
                        for i in range(2)]
        self.stepper = stepper_of(s.stepper, caps.renderer)
        self._build_stepper(build, {**defines, **(extra_defines or {})})
        self.counter_buffer = build.res.buffer("particles/counters", reserve=16)
        self.counter_binding = build.slots.storage_binding("particles/counters")
        block = self.program.get("ParticleCounters", None)
        if block is not None:
            block.binding = self.counter_binding
        self.current = 0
        self.seed = 0
        self._static_uniforms()

    def _build_stepper(self, build: BuildContext, defines: dict[str, Any]) -> None:
        """The chosen stepper's program, only that one: the transform feedback's and its two
        vertex arrays (``vaos``: buffer i as the source), or the compute kernel and its
        storage bindings (``vaos`` empty)."""
        self.vaos: list[Any] = []
        if self.stepper == "feedback":
            self.program = build.program(vertex="particles/step.vert", varyings=VARYINGS,
                                         defines=defines)
            self.vaos = [build.res.vertex_array(f"particles/step{i}", self.program,
                                                [(b, state_format(), *ATTRIBUTES)])
                         for i, b in enumerate(self.buffers)]
            return
        self.program = build.compute("particles/step.comp", defines)
        self.source_binding = build.slots.storage_binding("particles/step_source")
        self.target_binding = build.slots.storage_binding("particles/step_target")
        self.program["StepSource"].binding = self.source_binding
        self.program["StepTarget"].binding = self.target_binding

    def _static_uniforms(self) -> None:
        values = {**self.params.uniforms(), "u_drift": tuple(self.settings.drift),
                  **self.occluder_values}
        if self.ground is not None:
            values.update(u_ground=self.ground_unit, u_ground_lo=self.ground.lo,
                          u_ground_cell=self.ground.cell, u_ground_cells=self.ground.cells)
        set_uniforms(self.program, values)

    def cfl_length(self) -> float:
        """The substeps' length scale, metres (:func:`noisefx.effects.particles.params.
        cfl_length`; ``u_cfl_length`` is its float32 value)."""
        return cfl_length(self.settings)

    # -- the Simulation protocol ---------------------------------------------------------------

    def reset(self, seed: int) -> None:
        self.seed = int(seed) & 0xFFFFFFFF
        self.buffers[0].write(self.layout.initial_state(self.rates).tobytes())
        self.current = 0
        self.counter_buffer.write(np.zeros(4, dtype=np.uint32).tobytes())
        if self.fluid is not None:
            self.fluid.reset()

    def sources(self) -> list[Any]:
        """The emitters as the fluid's heat sources (simulation coordinates)."""
        return fluid_sources(self.settings)

    def step(self, step: StepInputs) -> None:
        dt = step_dt(self.settings, step.dt)
        t = step_time(self.settings, step.index, step.dt)     # the vortex's clock: clamped too
        if self.fluid is not None:
            every = self.settings.fluid.step_every
            if step.index % every == 0:       # a fluid step of `every` steps' time, then held
                self.fluid.step(dt * every, self.sources())
            if self.bake is None:
                self.fluid.bind(self.program)

        set_uniforms(self.program, {"u_dt": dt, "u_seed": self.seed})
        if self.ground_texture is not None:
            self.ground_texture.use(self.ground_unit)
        bind_vortex(self.noise, self.program, self.settings.vortex, t, self.seed, self.origin)
        if self.bake is not None:
            self.bake.step(t, self.seed, self.origin, step.index, dt)  # key steps of dt
            self.bake.bind(self.program)
        self.counter_buffer.bind_to_storage_buffer(self.counter_binding)
        src = self.current
        if self.stepper == "feedback":
            self.vaos[src].transform(self.buffers[1 - src], moderngl.POINTS,
                                     vertices=self.settings.count)
        else:
            self.dispatch(self.buffers[src], self.buffers[1 - src])
        self.current = 1 - src

    def dispatch(self, source: Any, target: Any) -> None:
        """The compute stepper (``stepper == "compute"``): ``source``'s pool stepped into
        ``target`` (buffers of at least ``count`` records; nothing beyond is written).

        Its stores are shader writes, incoherent with every later read (OpenGL 4.6 core,
        7.13.2 Shader Memory Access Synchronization), so the barrier after it names each way
        the state is read next: SHADER_STORAGE_BARRIER_BIT (the next step, the sprite and
        voxel splats read it as storage), VERTEX_ATTRIB_ARRAY_BARRIER_BIT (the point
        sprites and a transform feedback draw it as vertex attributes),
        BUFFER_UPDATE_BARRIER_BIT (state(), snapshot() and restore() read and write it
        with Get/BufferSubData). No barrier is needed before it: ``target`` was last read
        (drawn, splatted) while it was the current pool, and then by the step that made the
        other buffer current, whose barrier orders those reads before these stores. llvmpipe
        runs commands in order and forgives a missing barrier; other drivers need it. One
        invocation per particle in groups of STEP_GROUP: 31,250 groups for the largest pool,
        within GL's least MAX_COMPUTE_WORK_GROUP_COUNT (65,535)."""
        source.bind_to_storage_buffer(self.source_binding)
        target.bind_to_storage_buffer(self.target_binding)
        count = self.settings.count
        self.program["u_count"].value = count
        self.program.run(-(-count // STEP_GROUP), 1, 1)
        self.ctx.memory_barrier(moderngl.SHADER_STORAGE_BARRIER_BIT
                                | moderngl.VERTEX_ATTRIB_ARRAY_BARRIER_BIT
                                | moderngl.BUFFER_UPDATE_BARRIER_BIT)

    def snapshot(self) -> Any:
        fluid = self.fluid.snapshot() if self.fluid is not None else None
        return self.buffers[self.current].read(), fluid

    def restore(self, snapshot: Any) -> None:
        state, fluid = snapshot
        self.buffers[0].write(state)
        self.current = 0
        if self.fluid is not None:
            self.fluid.restore(fluid)

    # -- reading back ------------------------------------------------------------------------

    def state(self) -> np.ndarray:
        """The current pool as a structured array (pos_age, vel_life, gen)."""
        return np.frombuffer(self.buffers[self.current].read(), dtype=STATE_DTYPE).copy()

    def take_counters(self) -> dict[str, float]:
        """The counters since the last call (then zeroed).

        The step's atomics are shader writes: reading the buffer back (and the zeros written
        over it) needs BUFFER_UPDATE_BARRIER_BIT first (OpenGL 4.6 core, 7.13.2 Shader Memory
        Access Synchronization), or another driver may hand back the values before the last
        step's increments."""
        self.ctx.memory_barrier(moderngl.BUFFER_UPDATE_BARRIER_BIT)
        nan, top, total, ground = np.frombuffer(self.counter_buffer.read(), dtype=np.uint32)
        self.counter_buffer.write(np.zeros(4, dtype=np.uint32).tobytes())
        out = {"nan_respawns": float(nan), "max_substeps": float(max(top, 1)),
               "extra_substeps": float(total)}
        if self.ground is not None:
            out["ground_contacts"] = float(ground)     # substeps that ended below the ground
        return out


def fluid_sources(settings: ParticlesSettings) -> list[Any]:
    """The emitters of ``settings`` as the fluid's heat sources (simulation coordinates:
    centres minus ``origin``)."""

    origin = np.asarray(settings.origin, dtype=np.float64)
    return [FluidSource(tuple(np.asarray(e.center) - origin), max(e.radius, 1e-3),
                        e.temperature, (0.0, 0.0, 0.0)) for e in settings.emitters]


def grounded(settings: ParticlesSettings, ground: Ground | None) -> ParticlesSettings:
    """``settings`` with every ``on_ground`` emitter's centre placed on the ground (the
    simulation, its twin and the sprites all read these)."""
    emitters = placed(settings.emitters, ground, "center")
    return settings if emitters == settings.emitters else dataclasses.replace(
        settings, emitters=emitters)


class ParticlesPass(Pass):
    """Draws the simulation's pool by the chosen path, only that one built: GL point sprites
    (``render = "sprites"``, ``sprites = "points"``), the compute sprite splat
    (``sprites = "splat"``, :mod:`noisefx.effects.particles.splat`) or the voxels
    (``render = "voxels"``, :mod:`noisefx.effects.particles.voxels`)."""

    name = "particles"

    def __init__(self, build: BuildContext, settings: ParticlesSettings) -> None:
        self.ground = build.services.ground
        self.settings = s = grounded(settings, self.ground)     # emitters on_ground placed
        self.simulation = ParticleSimulation(build, s, build.services.solids)
        sim = self.simulation
        self.voxels = self.splat = None
        if s.render == "voxels":
            self.state = GLState(depth_test=False, cull="front", blend="premultiplied")
            self.voxels = VoxelRenderer(build, s, sim)
        elif s.sprites == "splat":
            # the splat tests depth itself; its resolve only adds
            self.state = GLState(depth_test=False, blend="additive")
            self.splat = SpriteSplat(build, s, sim)
        else:
            self.state = GLState(depth_test=True, blend="additive", program_point_size=True)
            self.point_lights = build.services.point_lights
            self.program = build.program(
                vertex="particles/sprite.vert", fragment="particles/sprite.frag",
                defines={**GLSL_DEFINES, **look_defines(s, self.point_lights)})
            sprite = ("pos_age", "vel_life")
            self.vaos = [build.res.vertex_array(
                f"particles/sprites{i}", self.program,
                [(b, state_format(sprite), *(f"in_{name}" for name in sprite))])
                for i, b in enumerate(sim.buffers)]
            self._sprite_uniforms()

    def _sprite_uniforms(self) -> None:
        s, lay = self.settings, self.simulation.layout
        colors = [tuple(e.color) for e in s.emitters]
        colors += [(0.0, 0.0, 0.0)] * (MAX_EMITTERS - len(colors))
        set_uniforms(self.program, {
            "u_emitter_count": len(s.emitters),
            "u_emitter_first": list(lay.first) + [0] * (MAX_EMITTERS - len(lay.first)),
            "u_emitter_color": np.array(colors, dtype=np.float32),
            "u_smoke": tuple(s.smoke), "u_brightness": s.brightness,
            **look_uniforms(s),
        })

    def update(self, settings: ParticlesSettings) -> bool:
        """Keys marked ``live="uniform"`` changed (the sprites' size and brightness); the
        simulation is untouched. The voxel renderer takes them at build, and a look turned
        on or off needs other programs (:func:`~noisefx.effects.particles.look.look_defines`):
        rebuild."""
        if self.voxels is not None or look_defines(settings, 1) != look_defines(self.settings, 1):
            return False
        self.settings = grounded(settings, self.ground)
        if self.splat is not None:
            self.splat.update(self.settings)
        else:
            self._sprite_uniforms()
        return True

    def render(self, frame: FrameInputs) -> None:
        if self.voxels is not None:
            self.voxels.render(frame)
            return
        if self.splat is not None:
            self.splat.render(frame)
            return
        s = self.settings
        self.program["u_view_projection"].write(frame.view_projection_relative.tobytes())
        set_uniforms(self.program, {
            "u_offset": tuple(frame.relative(self.simulation.origin)),
            "u_size_px": s.size * frame.focal_px,
            **frame_light_uniforms(s, frame, self.point_lights),
        })
        self.vaos[self.simulation.current].render(moderngl.POINTS, vertices=s.count)

    def counters(self) -> dict[str, float]:
        out = {"particles": float(self.settings.count), **self.simulation.take_counters()}
        if self.splat is not None:
            out["splat_tiled"] = float(self.splat.tiled())   # sprites the tiled kernel drew
        return out
