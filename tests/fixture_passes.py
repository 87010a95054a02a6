"""Test-only passes that prove the host's phases, depth copy, blending, state restore, seeds,
noise bindings and simulation stepping before any effect exists.

* ``test_box`` (opaque): a lit box, writes depth.
* ``test_quad`` (translucent): a vertical quad, premultiplied or additive, optionally modulated
  by seeded noise at camera-relative points (far-origin path), faded in front of the depth copy.
* ``test_counter`` (opaque, depth off): a simulation of ``cells`` values stepped by transform
  feedback (order-dependent hash per step), drawn as grey bars along the bottom.
* ``test_lamp`` (translucent, draws nothing): emits one point light from its settings, so the
  receivers (landscape, occluders) can be tested before the fire exists.

Used in-process (``SPECS`` passed to ``parse_scene``/``load_scene``) and by CLI subprocesses
through ``NOISEFX_PASS_MODULES=tests.fixture_passes``. Their GLSL lives in ``tests/glsl/``.
"""

# setting() returns dataclasses.Field objects (like field()); RUF009 cannot see that.
# ruff: noqa: RUF009

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import moderngl
import numpy as np

from noisefx.noise.registry import get
from noisefx.noise.settings import NoiseSettings, noise_table
from noisefx.passes.api import (
    BuildContext,
    FrameInputs,
    GLState,
    Pass,
    StepInputs,
    set_uniforms,
)
from noisefx.passes.lights import PointLight
from noisefx.passes.spec import PassSpec, Phase
from noisefx.schema.fields import setting
from noisefx.schema.kinds import Bool, Choice, Float, Int, Vec

GLSL = Path(__file__).parent / "glsl"
SCENES = Path(__file__).parent / "scenes"
Vec3 = tuple[float, float, float]
RGB = Vec(3, Float(0.0, 1.0), label="RGB")
POINT = Vec(3, Float(-1e7, 1e7))


@dataclass(frozen=True)
class BoxSettings:
    """A lit box (test pass, opaque phase)."""

    center: Vec3 = setting((0.0, 1.0, 0.0), POINT, "box centre")
    size: Vec3 = setting((1.0, 1.0, 1.0), Vec(3, Float(0.0, 1e6, lo_open=True)), "edge lengths")
    color: Vec3 = setting((0.8, 0.3, 0.2), RGB, "sRGB colour")


class BoxPass(Pass):
    name = "test_box"

    def __init__(self, build: BuildContext, settings: BoxSettings) -> None:
        self.settings = settings
        self.program = build.program(vertex="test_passes/box.vert",
                                     fragment="test_passes/box.frag")
        self.vao = build.res.vertex_array("test_box/box", self.program)

    def render(self, frame: FrameInputs) -> None:
        s = self.settings
        self.program["u_view_projection"].write(frame.view_projection_relative.tobytes())
        set_uniforms(self.program, {
            "u_center": tuple(float(v) for v in frame.relative(s.center)),
            "u_half": tuple(0.5 * v for v in s.size), "u_color": s.color,
            "u_sun_direction": frame.light_direction, "u_sun_color": frame.light_color,
            "u_ambient": frame.ambient})
        self.vao.render(moderngl.TRIANGLES, vertices=36)


@dataclass(frozen=True)
class QuadSettings:
    """A translucent quad facing +z (test pass, translucent phase)."""

    center: Vec3 = setting((0.0, 1.0, 1.0), POINT, "quad centre")
    size: float = setting(1.0, Float(0.0, 1e6, lo_open=True), "edge length")
    color: Vec3 = setting((0.2, 0.5, 1.0), RGB, "sRGB colour")
    alpha: float = setting(0.5, Float(0.0, 1.0), "coverage")
    blend: str = setting("premultiplied", Choice(("premultiplied", "additive")), "blending")
    pattern: bool = setting(False, Bool(), "modulate alpha by noise")
    soft: float = setting(0.0, Float(0.0, 100.0), "fade distance in front of the depth copy")
    noise: NoiseSettings = setting(None, noise_table(("simplex3", "fbm3"), scale=0.5),
                                   "the pattern's noise")


class QuadPass(Pass):
    name = "test_quad"

    def __init__(self, build: BuildContext, settings: QuadSettings) -> None:
        self.settings, self.build = settings, build
        self.state = GLState(depth_test=True, blend=settings.blend)
        self.noise = settings.noise
        defines = dict(build.depth.define)
        self.fn = get(self.noise.function)
        self.params = self.noise.params(build.seed)
        if settings.pattern:
            defines.update(build.noise.defines(self.params, origin=True))
            defines["QUAD_NOISE"] = 1 if self.fn.name == "simplex3" else 2
        self.program = build.program(vertex="test_passes/quad.vert",
                                     fragment="test_passes/quad.frag", defines=defines)
        self.vao = build.res.vertex_array("test_quad/quad", self.program)
        self.unit = build.slots.texture_unit("test_quad/depth_copy")

    def render(self, frame: FrameInputs) -> None:
        s = self.settings
        self.program["u_view_projection"].write(frame.view_projection_relative.tobytes())
        values: dict[str, Any] = {
            "u_center": tuple(float(v) for v in frame.relative(s.center)),
            "u_half": 0.5 * s.size, "u_color": s.color, "u_alpha": s.alpha, "u_soft": s.soft,
            "u_depth_near": frame.camera.near, "u_depth_far": frame.camera.far,
            "u_noise_scale": self.noise.scale}
        if s.soft > 0.0:
            frame.targets.depth_copy.use(self.unit)
            values["u_depth_copy"] = self.unit
        if s.pattern:
            split = frame.noise_origin(self.fn, self.params, self.noise.scale)
            self.build.noise.bind(self.program, self.fn, self.params, split)
        set_uniforms(self.program, values)
        self.vao.render(moderngl.TRIANGLES, vertices=6)


@dataclass(frozen=True)
class CounterSettings:
    """Grey bars whose brightness is a simulated state (test pass, opaque phase, no depth)."""

    cells: int = setting(16, Int(1, 256), "number of simulated cells (bars)")


class CounterSimulation:
    """``cells`` float32 values, stepped by transform feedback between two buffers."""

    def __init__(self, build: BuildContext, cells: int) -> None:
        self.cells = cells
        self.program = build.program(vertex="test_passes/counter_step.vert",
                                     varyings=("out_value",))
        self.buffers = [build.res.buffer(f"test_counter/state{i}", reserve=4 * cells)
                        for i in range(2)]
        self.vaos = [build.res.vertex_array(f"test_counter/step{i}", self.program,
                                            [(b, "f", "in_value")]) for i, b in
                     enumerate(self.buffers)]
        self.current = 0
        self.seed = 0
        self.steps_taken = 0

    def reset(self, seed: int) -> None:
        self.seed = seed
        rng = np.random.default_rng(seed)
        self.buffers[0].write(rng.random(self.cells, dtype=np.float32).tobytes())
        self.current = 0

    def step(self, step: StepInputs) -> None:
        self.program["u_step"].value = step.index
        self.program["u_seed"].value = self.seed
        src = self.current
        self.vaos[src].transform(self.buffers[1 - src], moderngl.POINTS, vertices=self.cells)
        self.current = 1 - src
        self.steps_taken += 1

    def snapshot(self) -> bytes:
        return self.buffers[self.current].read()

    def restore(self, snapshot: bytes) -> None:
        self.buffers[0].write(snapshot)
        self.current = 0

    def values(self) -> np.ndarray:
        return np.frombuffer(self.snapshot(), dtype=np.float32).copy()


class CounterPass(Pass):
    name = "test_counter"
    # opaque phase, drawn first with depth (as every opaque pass: the sky draws after it where
    # the depth is still clear; GL writes no depth without the depth test)
    state = GLState(depth_test=True, depth_write=True)

    def __init__(self, build: BuildContext, settings: CounterSettings) -> None:
        self.simulation = CounterSimulation(build, settings.cells)
        self.program = build.program(vertex="test_passes/counter.vert",
                                     fragment="test_passes/counter.frag")
        self.vaos = [build.res.vertex_array(f"test_counter/bars{i}", self.program,
                                            [(b, "f/i", "in_value")])
                     for i, b in enumerate(self.simulation.buffers)]
        self.cells = settings.cells

    def render(self, frame: FrameInputs) -> None:
        self.program["u_cells"].value = self.cells
        self.vaos[self.simulation.current].render(moderngl.TRIANGLES, vertices=6,
                                                  instances=self.cells)

    def counters(self) -> dict[str, float]:
        return {"steps_taken": float(self.simulation.steps_taken)}


@dataclass(frozen=True)
class LeakSettings:
    """Changes GL state behind the host's back and draws nothing (test pass)."""


class LeakPass(Pass):
    """Leaves blending, culling, wireframe, a depth function and a bound texture changed, as a
    careless pass would; the host must restore GL's defaults before the next pass."""

    name = "test_leak"

    def __init__(self, build: BuildContext, settings: LeakSettings) -> None:
        self.ctx = build.ctx
        self.texture = build.res.texture("test_leak/junk", (4, 4), 4)

    def render(self, frame: FrameInputs) -> None:
        ctx = self.ctx
        ctx.enable(moderngl.BLEND | moderngl.CULL_FACE | moderngl.DEPTH_TEST)
        ctx.blend_func = (moderngl.ONE, moderngl.ONE)
        ctx.blend_equation = moderngl.MAX
        ctx.cull_face = "front_and_back"
        ctx.depth_func = "0"
        ctx.fbo.depth_mask = False
        ctx.fbo.color_mask = (True, False, True, False)
        ctx.wireframe = True
        for unit in range(4):
            self.texture.use(unit)


@dataclass(frozen=True)
class LampSettings:
    """One point light (test pass: emits light, draws nothing)."""

    position: Vec3 = setting((0.0, 1.0, 0.0), POINT, "light position, world")
    color: Vec3 = setting((1.0, 0.6, 0.3), Vec(3, Float(0.0, 1e4)),
                          "linear RGB irradiance at 1 m facing the light")
    radius: float = setting(0.1, Float(0.0, 100.0, lo_open=True),
                            "source radius, metres (falloff 1 / (d^2 + r^2))")


class LampPass(Pass):
    name = "test_lamp"

    def __init__(self, build: BuildContext, settings: LampSettings) -> None:
        self.light = PointLight(tuple(settings.position), tuple(settings.color),
                                settings.radius)

    def lights(self, frame: FrameInputs) -> tuple[PointLight, ...]:
        return (self.light,)

    def render(self, frame: FrameInputs) -> None:
        pass


LEAK = PassSpec("test_leak", LeakSettings, LeakPass, Phase.OPAQUE, glsl_root=GLSL)   # drawn first

SPECS: tuple[PassSpec, ...] = (
    PassSpec("test_box", BoxSettings, BoxPass, Phase.OPAQUE,
             scene=str(SCENES / "test_box.toml"), glsl_root=GLSL),
    PassSpec("test_quad", QuadSettings, QuadPass, Phase.TRANSLUCENT,
             scene=str(SCENES / "test_quad.toml"), glsl_root=GLSL),
    PassSpec("test_counter", CounterSettings, CounterPass, Phase.OPAQUE,
             scene=str(SCENES / "test_counter.toml"), glsl_root=GLSL),
    PassSpec("test_lamp", LampSettings, LampPass, Phase.TRANSLUCENT,
             scene=str(SCENES / "test_lamp.toml"), point_lights=lambda s: 1),
)
