"""The scene host: builds exactly the passes a scene asks for and renders frames offscreen.

``SceneHost(ctx, config)`` -> one pass per present section, from the pass specs
(:mod:`noisefx.scene.registry`), each made from a :class:`~noisefx.passes.api.BuildContext`
(its seed, the noise bindings, the texture-unit allocator, the shared targets). ``frame(i)`` then:

1. sets the fixed clock (``t = i / fps``) and brings every simulation to step ``i``
   (:class:`~noisefx.scene.simulation.Stepper`: forward, or rewind to a snapshot / reset and
   replay; never the camera, never the wall clock);
2. renders the phases into one linear HDR target with one depth buffer: opaque (depth test +
   write), background (the sky, only where the depth is still at the far plane), the depth
   copy (only if a translucent pass exists),
   translucent (depth test, no write, blending), each pass with its declared GL state set
   before it and GL's defaults restored after it;
3. runs the output step (``render.exposure``, tone map, sRGB) into the 8-bit image that capture
   reads back and the window blits. Below ``render.scale`` 1 every pass drew into targets of
   scale x size (:attr:`SceneTargets.size`; :attr:`FrameInputs.size` is that size, so the
   passes' pixel measures, the depth copy and the particles' splat follow it) and the output
   step tone maps at that size, then upscales to the full size (``render.upscaler``,
   :mod:`noisefx.gl.upscale`); at scale 1 no upscale runs at all.

Depth follows :mod:`noisefx.gl.depth` (reversed-Z with float depth where GL 4.5 allows).
Before anything is built the host checks what every pass needs of the context
(``PassSpec.requires``): a scene whose passes cannot all be built raises
:class:`UnbuildableError`, one line naming each such pass and what it needs.
``built()`` lists every GL object the scene allocated; ``stats`` (when enabled) the last
frame's :class:`~noisefx.scene.stats.FrameStats`.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import moderngl
import numpy as np
from pyrr import matrix44

from noisefx.gl import state as gl_state
from noisefx.gl.caps import Capabilities
from noisefx.gl.context import ContextError
from noisefx.gl.depth import STANDARD, DepthConvention
from noisefx.gl.rawgl import RawGL
from noisefx.gl.resources import Built, Resources
from noisefx.gl.slots import Slots
from noisefx.gl.targets import SceneTargets
from noisefx.gl.upscale import Upscaler
from noisefx.noise.bindings import NoiseBindings
from noisefx.passes.api import BuildContext, FrameInputs, GLState, Pass, linear_rgb
from noisefx.passes.camera import CameraState
from noisefx.passes.spec import (
    PHASE_STATE,
    PassSpec,
    Phase,
    check_state,
    pass_seed,
    refusal,
    unbuildable,
)
from noisefx.scene.clock import FixedClock
from noisefx.scene.config import SceneConfig
from noisefx.scene.sections import scaled_size
from noisefx.scene.services import scene_services
from noisefx.scene.simulation import OwnedSimulation, Stepper, StepProgress, StepReport
from noisefx.scene.stats import FrameStats, PassStats


class UnbuildableError(ContextError):
    """The context cannot build some of a scene's passes: one line listing every one with
    what it needs (raised before anything is built; the CLI prints it and exits 2)."""

    def __init__(self, message: str, missing: dict[str, str]) -> None:
        super().__init__(message)
        self.missing = missing


def check_buildable(ctx: moderngl.Context, specs: Sequence[PassSpec]) -> None:
    """Raise :class:`UnbuildableError` naming every pass of ``specs`` that ``ctx`` cannot
    build (:attr:`PassSpec.requires`); nothing is built either way."""
    caps = Capabilities.of(ctx)
    missing = unbuildable(specs, caps)
    if missing:
        raise UnbuildableError(refusal(missing, caps, len(specs)), missing)


class SceneHost:
    """Owns the passes, simulations and render targets of one scene on one context."""

    def __init__(self, ctx: moderngl.Context, config: SceneConfig,
                 size: tuple[int, int] | None = None) -> None:
        specs = [config.spec(name) for name in config.passes]
        check_buildable(ctx, specs)          # before anything is made: the whole list
        self.ctx, self.config = ctx, config
        self.clock = FixedClock(config.render.fps)
        self.res = Resources(ctx)
        self.slots = Slots.for_context(ctx)
        self._shared: set[int] = set()      # ids of the noise tables (shared by every pass)
        self.noise = NoiseBindings(ctx, self.slots, on_build=self._noise_built)
        self.raw = RawGL.of(ctx)
        self.depth = (DepthConvention(reversed=True, float_depth=True)
                      if self.raw is not None and self.raw.has_clip_control else STANDARD)
        self.size = tuple(int(v) for v in (size or config.render.size))
        self.services = scene_services(config)
        self.point_lights = self.services.point_lights
        translucent = any(s.phase is Phase.TRANSLUCENT for s in specs)
        self.targets = SceneTargets(self.res, self.render_size, self.depth, self.raw,
                                    translucent, output_size=self.size)
        self.passes: list[tuple[PassSpec, Pass, GLState]] = [
            self._build_pass(spec, config.passes[spec.name]) for spec in specs]
        self.stepper = Stepper(self._simulations(), 1.0 / config.render.fps,
                               config.render.snapshot_every,
                               snapshot_budget=config.render.snapshot_budget)
        self.output = self.res.program(vertex="common/fullscreen.vert",
                                       fragment="output/output.frag")
        self._output_vao = self.res.vertex_array("output/fullscreen", self.output)
        self.upscaler = Upscaler(self.res, self.slots)
        self.collect_stats = False
        self.stats: FrameStats | None = None
        self._queries: dict[str, Any] = {}

    def _noise_built(self, kind: str, name: str, obj: Any) -> None:
        self._shared.add(id(obj))
        self.res.record(kind, name, obj)

    def _build_pass(self, spec: PassSpec, settings: Any) -> tuple[PassSpec, Pass, GLState]:
        with self.res.owned_by(spec.name):
            made = spec.factory(self._build_context(spec), settings)
        return spec, made, _checked_state(spec, made)

    def _simulations(self) -> list[tuple[OwnedSimulation, int]]:
        """Each pass's simulation (reset with the pass's own seed; what its steps make is the
        pass's)."""
        seed = self.config.render.seed
        return [(OwnedSimulation(sim, self.res, spec.name), pass_seed(seed, spec.name))
                for spec, p, _ in self.passes
                if (sim := p.simulation) is not None]

    # -- live changes (the demo's panel, hot reload: noisefx.scene.live) -----------------------

    def has_simulation(self, name: str) -> bool:
        return any(spec.name == name and p.simulation is not None
                   for spec, p, _ in self.passes)

    def update_pass(self, name: str, settings: Any) -> bool:
        """Hand ``settings`` to the running pass ``name``, which reads them while drawing (only
        keys marked ``live="uniform"`` differ). False when the pass cannot take them in place
        (no ``update``, or it says so): build it again instead."""
        p = self.passes[self.pass_names().index(name)][1]
        if not p.update(settings):
            return False
        self.config = self.config.with_pass(name, settings)
        return True

    def rebuild_pass(self, name: str, settings: Any, stale: Sequence[Any] = ()) -> bool:
        """Build pass ``name`` again from ``settings``. The new pass is built first, as a
        trial: when that raises (a shader that does not compile, a bad profile image) the
        running pass stays as it was and the error goes to the caller. Then what the old pass
        made is released (cached programs and the shared noise tables stay, but the ``stale``
        programs, evicted from the cache by a shader reload, go too). Returns whether the
        simulations were reset (the pass has one): the next frame replays them."""
        i = self.pass_names().index(name)
        spec, old, _ = self.passes[i]
        trial = f"{name} (rebuilding)"
        try:
            with self.res.owned_by(trial):
                made = spec.factory(self._build_context(spec), settings)
            state = _checked_state(spec, made)
        except BaseException:
            self.res.release_owned(trial, keep=self._kept)
            self.res.retag(trial, name)
            raise
        self._queries.pop(name, None)
        self.res.release_owned(name, keep=self._kept)
        self.res.release_objects(list(stale))
        self.res.retag(trial, name)
        self.passes[i] = (spec, made, state)
        self.config = self.config.with_pass(name, settings)
        simulated = any(p.simulation is not None for p in (old, made))
        if simulated:
            self.reset_simulations()
        return simulated

    def _kept(self, built: Built, obj: Any) -> bool:
        return built.kind == "program" or id(obj) in self._shared

    def shader_files(self) -> dict[str, frozenset[Path]]:
        """Per pass, the shader files (absolute, includes included) of its programs."""
        out: dict[str, set[Path]] = {}
        for built, obj in self.res.items:
            if built.kind == "program":
                out.setdefault(built.owner, set()).update(self.res.shaders.files_of(obj))
        return {k: frozenset(v) for k, v in out.items()}

    def reset_simulations(self) -> None:
        """Forget every simulation state (snapshots included): the next frame replays."""
        self.stepper.sims = self._simulations()
        self.stepper.step = None
        self.stepper.snapshots.clear()

    @property
    def render_size(self) -> tuple[int, int]:
        """The size the passes draw at: :attr:`size` (the output's) x ``render.scale``."""
        return scaled_size(self.size, self.config.render.scale)

    def set_fixed(self, config: SceneConfig) -> None:
        """Take ``config``'s camera, light and output keys (read every frame; a new
        ``render.scale`` re-creates the targets at the new render size) and, when they
        changed, ``render.snapshot_every`` and ``render.snapshot_memory_mb`` (otherwise the
        stepper keeps its interval, doubled by the budget, and what the demo set); the passes
        and simulations are unchanged."""
        old, new = self.config.render, config.render
        self.config = dataclasses.replace(self.config, camera=config.camera,
                                          light=config.light, render=new)
        if self.render_size != self.targets.size:
            self.targets.resize(self.render_size, self.size)
        if (old.snapshot_every, old.snapshot_memory_mb) != (new.snapshot_every,
                                                            new.snapshot_memory_mb):
            self.stepper.configure(new.snapshot_every, new.snapshot_budget)

    def _build_context(self, spec: PassSpec) -> BuildContext:
        search = (spec.glsl_root,) if spec.glsl_root else ()
        return BuildContext(spec.name, self.res, pass_seed(self.config.render.seed, spec.name),
                            self.noise, self.slots, self.targets, self.depth, search,
                            self.services)

    # -- frames --------------------------------------------------------------------------------

    def camera_at(self, t: float) -> CameraState:
        cam = self.config.camera
        position, target, up, fov = cam.at(t)
        return CameraState(tuple(position), tuple(target), tuple(up), fov, cam.near, cam.far)

    def advance_to(self, index: int, on_step: StepProgress | None = None) -> StepReport:
        """Bring the simulations to frame ``index`` without drawing (``on_step(done, total)``
        after each step: the progress of a long replay)."""
        self.targets.use()          # a complete framebuffer bound, also for transform feedback
        try:
            return self.stepper.advance_to(index, on_step)
        finally:
            gl_state.restore(self.ctx, self.targets.fbo, self.raw)

    def frame(self, index: int, camera: CameraState | None = None) -> None:
        """Render frame ``index`` (scene time ``index / fps``, simulations after ``index``
        steps) into the targets; ``camera`` overrides the scene's camera (the demo's orbit)."""
        start = time.perf_counter()
        t = self.clock.time(index)
        steps = self.advance_to(index)
        if self.collect_stats:
            self.ctx.finish()
        step_ms = (time.perf_counter() - start) * 1000.0
        inputs = self.inputs(index, t, camera or self.camera_at(t))
        inputs = self.with_lights(inputs)
        if self.depth.reversed:     # only chosen when raw GL has glClipControl
            self.raw.clip_control(zero_to_one=True)
        try:
            stats = self._draw(inputs)
        finally:
            if self.depth.reversed:
                self.raw.clip_control(zero_to_one=False)
            gl_state.restore(self.ctx, self.targets.fbo, self.raw)
        if self.collect_stats:
            self.ctx.finish()
            total = (time.perf_counter() - start) * 1000.0
            self.stats = FrameStats(index, t, total, steps.steps, step_ms, tuple(stats),
                                    len(self.stepper.snapshots), self.stepper.snapshot_bytes())

    def inputs(self, index: int, t: float, state: CameraState) -> FrameInputs:
        """The per-frame inputs of every pass for ``state`` at scene time ``t`` (``size``: the
        render size; the projection keeps the output's aspect)."""
        aspect = self.size[0] / self.size[1]
        proj = self.depth.projection(state.fov, aspect, state.near, state.far)
        rel = state.view()
        rel[3, :3] = 0.0                                  # rotation only: camera at the origin
        vp_rel = matrix44.multiply(rel, proj)
        light = self.config.light
        return FrameInputs(
            index=index, time=t, dt=1.0 / self.config.render.fps, size=self.targets.size,
            camera=state,
            camera_position=np.asarray(state.position, dtype=np.float64),
            projection=proj, view_relative=rel,
            view_projection_relative=vp_rel, inverse_view_projection_relative=_inverse(vp_rel),
            light_direction=tuple(light.direction), light_color=tuple(light.color),
            light_intensity=light.intensity, ambient=light.ambient, targets=self.targets,
            depth=self.depth)

    def with_lights(self, inputs: FrameInputs) -> FrameInputs:
        """``inputs`` with this frame's point lights from every pass that emits them."""
        if not self.point_lights:
            return inputs
        lights = [light for _, p, _ in self.passes for light in p.lights(inputs)]
        return dataclasses.replace(inputs, point_lights=tuple(lights[: self.point_lights]))

    def _draw(self, inputs: FrameInputs) -> list[PassStats]:
        ctx, stats = self.ctx, []
        self.targets.use()
        ctx.clear(*linear_rgb(self.config.render.background), 1.0, depth=self.depth.clear)
        copied = False
        for spec, p, state in self.passes:
            if spec.phase is Phase.TRANSLUCENT and not copied:
                self.targets.copy_depth()
                copied = True
            self.targets.use()
            gl_state.apply(ctx, self.targets.fbo, state, self.depth, self.raw)
            with self.res.owned_by(spec.name):   # noise tables a pass's first bind makes
                if self.collect_stats:
                    stats.append(self._measured(spec.name, p, inputs))
                else:
                    p.render(inputs)
            gl_state.restore(ctx, self.targets.fbo, self.raw)
        if self.collect_stats and self.targets.scaled:
            stats.append(self._timed("upscale", self._output_step))
        else:
            self._output_step()
        return stats

    def _timed(self, name: str, run: Any) -> PassStats:
        self.ctx.finish()
        start = time.perf_counter()
        run()
        self.ctx.finish()
        return PassStats(name, (time.perf_counter() - start) * 1000.0, 0, {})

    def _measured(self, name: str, p: Pass, inputs: FrameInputs) -> PassStats:
        query = self._queries.get(name)
        if query is None:
            query = self._queries[name] = self.ctx.query(primitives=True)
        self.ctx.finish()
        start = time.perf_counter()
        with query:
            p.render(inputs)
        self.ctx.finish()
        ms = (time.perf_counter() - start) * 1000.0
        return PassStats(name, ms, int(query.primitives), dict(p.counters()))

    def _output_step(self) -> None:
        """Tone map into the output (scale 1), or into ``targets.low`` and upscale."""
        unit = self.slots.texture_unit("output/hdr")
        targets = self.targets
        fbo = targets.low_fbo if targets.scaled else targets.output_fbo
        fbo.use()
        fbo.viewport = (0, 0, *targets.size)
        targets.hdr.use(unit)
        self.output["u_hdr"].value = unit
        self.output["u_exposure"].value = self.config.render.exposure
        self._output_vao.render(moderngl.TRIANGLES, vertices=3)
        if targets.scaled:
            self.upscaler.run(targets, self.config.render.upscaler)
        else:
            self.upscaler.release_intermediate()

    # -- output, size, accounting ------------------------------------------------------------

    def read_rgb(self) -> np.ndarray:
        """The last frame as (height, width, 3) uint8, top row first, at the output size."""
        return self.targets.read_rgb()

    def resize(self, size: tuple[int, int]) -> None:
        """Re-create the targets at a new size (the window's framebuffer changed)."""
        size = (int(size[0]), int(size[1]))
        if size == self.size or min(size) <= 0:
            return
        self.size = size
        self.targets.resize(self.render_size, size)

    def built(self) -> list[Built]:
        """Every GL object this scene allocated: programs, buffers, textures, framebuffers."""
        return self.res.built()

    def pass_objects(self) -> list[Built]:
        """The objects the passes made themselves: :meth:`built` less the programs (cached by
        their sources) and the noise tables (shared, cached by their parameters)."""
        return [b for b, obj in self.res.items
                if b.kind != "program" and id(obj) not in self._shared]

    def pass_names(self) -> list[str]:
        return [spec.name for spec, _, _ in self.passes]

    def release(self) -> None:
        """Release every GL object of the scene (the noise bindings' ones included: they were
        recorded in :attr:`res`)."""
        self._queries.clear()
        self.res.release()


def _checked_state(spec: PassSpec, made: Any) -> GLState:
    """The GL state pass ``made`` of ``spec`` draws with (its own, else its phase's), checked
    against the phase; a factory that made no :class:`Pass` is a TypeError naming it."""
    if not isinstance(made, Pass):
        raise TypeError(f"pass {spec.name!r}: its factory made a {type(made).__name__}, not a "
                        "noisefx.passes.api.Pass (subclass it)")
    state = made.state or PHASE_STATE[spec.phase]
    check_state(spec.phase, state, spec.name)
    return state


def _inverse(m: np.ndarray) -> np.ndarray:
    return np.linalg.inv(m.astype(np.float64)).astype(np.float32)
