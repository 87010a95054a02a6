"""The particles' limits and layouts come from Python alone (app/effects/particles/limits.py):
every program variant builds with them, the driver's view of each program agrees with them
(uniform array lengths, the step's attributes, the transform-feedback record), and a program
compiled without them stops at its ``#error`` instead of using a value of its own.

Variants: render = sprites | voxels, the grid fluid on | off, the vortex baked | exact | off,
each integrator, with the transform-feedback stepper (its attributes and varyings); the compute
stepper's kernel (particles/step.comp) with each integrator and vortex, its work group and its
records (the same 36-byte stride, nothing written beyond the pool). The numbers the tests
expect are written here (8 emitters, 32 fluid sources, 4 vortex octaves, a 36-byte state of 9
words, a step work group of 64), not read from the module under test, so a
change of a limit has to be made in the module and here. The vortex's per-octave far-origin
uniforms are the noise library's (``u_noise_octave_cell`` / ``_frac``), none of its own.
"""

from __future__ import annotations

import dataclasses
import itertools
from typing import Any

import moderngl
import numpy as np
import pytest

from noisefx.effects.particles import limits
from noisefx.effects.particles.fluid_settings import FluidSettings
from noisefx.effects.particles.particles import ParticlesPass
from noisefx.effects.particles.settings import MAX_COUNT, Emitter, ParticlesSettings
from noisefx.effects.particles.vortex import VortexSettings
from noisefx.effects.particles.vortex_program import vortex_defines
from noisefx.gl.shaders import ShaderError
from noisefx.passes.api import Services, set_uniforms
from noisefx.passes.solids import Solid
from noisefx.scene.standalone import standalone_build

EMITTERS = 8            # [[particles.emitters]] tables at most (the scene reference says so)
FLUID_SOURCES = 32      # heat sources of the grid fluid
VORTEX_OCTAVES = 4      # octaves of the vortex potential
STATE_BYTES = 36        # pos_age vec4 + vel_life vec4 + gen uint
GL_FLOAT_VEC4, GL_UNSIGNED_INT = 0x8B52, 0x1405

FLUID = FluidSettings(cells=(8, 12, 8), lo=(-1.0, 0.0, -1.0), hi=(1.0, 3.0, 1.0))
VORTEX = {"exact": VortexSettings(scale=0.6, amplitude=0.5),
          "baked": VortexSettings(scale=0.6, amplitude=0.5, grid=(8, 12, 8)),
          "off": VortexSettings(enabled=False)}
SOLIDS = (Solid(shape="sphere", center=(0.0, 1.0, 0.0), radius=0.3),)


def settings(render: str, fluid: bool, vortex: str, integrator: str,
             stepper: str = "feedback") -> ParticlesSettings:
    return ParticlesSettings(
        count=64, integrator=integrator, render=render, voxel_cells=(8, 8, 8), stepper=stepper,
        emitters=tuple(Emitter(center=(0.1 * k, 0.2, 0.0), rate=100.0 + k,
                               color=(0.1 * k, 0.5, 0.2)) for k in range(3)),
        fluid=dataclasses.replace(FLUID, enabled=fluid), vortex=VORTEX[vortex])


def array_length(program: Any, name: str) -> int:
    return program[name].array_length


VARIANTS = list(itertools.product(("sprites", "voxels"), (True, False),
                                  ("exact", "baked", "off"), limits.INTEGRATORS))


def test_the_limits_are_the_documented_values() -> None:
    assert limits.MAX_EMITTERS == EMITTERS
    assert limits.MAX_FLUID_SOURCES == FLUID_SOURCES
    assert limits.STATE_BYTES == STATE_BYTES == limits.STATE_DTYPE.itemsize
    assert limits.STATE_WORDS * 4 == STATE_BYTES
    assert limits.state_format() == "4f 4f 1u"
    assert limits.state_format(("pos_age", "vel_life")) == "4f 4f 4x"
    assert limits.INTEGRATORS == ("euler", "rk2", "rk4")
    assert [limits.integrator_id(i) for i in limits.INTEGRATORS] == [0, 1, 2]
    assert dict(limits.SHAPES) == {"point": 0, "disk": 1, "sphere": 2}
    defines = limits.GLSL_DEFINES
    assert defines["PARTICLES_STATE_WORDS"] == 9
    assert (defines["PARTICLES_STATE_POS_AGE"], defines["PARTICLES_STATE_VEL_LIFE"],
            defines["PARTICLES_STATE_GEN"]) == (0, 4, 8)


@pytest.mark.parametrize(("render", "fluid", "vortex", "integrator"), VARIANTS)
def test_every_program_variant_agrees_with_the_limits(ctx, render: str, fluid: bool,
                                                      vortex: str, integrator: str) -> None:
    """Each program of the variant builds, its uniform arrays have the Python lengths and the
    step's attributes are the state's fields with their types."""
    build = standalone_build(ctx, "particles", services=Services(solids=SOLIDS))
    try:
        p = ParticlesPass(build, settings(render, fluid, vortex, integrator))
        sim = p.simulation
        step = sim.program
        for name in ("u_emitter_shape", "u_emitter_center", "u_emitter_normal",
                     "u_emitter_radius", "u_emitter_life", "u_emitter_first"):
            assert array_length(step, name) == EMITTERS, name
        attributes = {name: step[name] for name in limits.ATTRIBUTES}
        assert [a.location for a in attributes.values()] == [0, 1, 2]
        assert [a.gl_type for a in attributes.values()] == [GL_FLOAT_VEC4, GL_FLOAT_VEC4,
                                                           GL_UNSIGNED_INT]
        if render == "sprites":
            for name in ("u_emitter_first", "u_emitter_color"):
                assert array_length(p.program, name) == EMITTERS, name
        else:
            v = p.voxels
            for name in ("u_emitter_first", "u_emitter_channel"):
                assert array_length(v.splat_shader, name) == EMITTERS, name
            assert array_length(v.resolve_shader, "u_channel_color") == EMITTERS + 1
        if fluid:
            advect = sim.fluid.kernels["advect"]
            for name in ("u_source_sphere", "u_source_value"):
                assert array_length(advect, name) == FLUID_SOURCES, name
        else:
            assert sim.fluid is None
        vortex_programs = {"exact": [step], "baked": [sim.bake.shader] if sim.bake else [],
                           "off": []}[vortex]
        assert (sim.bake is not None) == (vortex == "baked")
        for prog in vortex_programs:      # the noise library's far-origin rows, none its own
            for name in ("u_noise_octave_cell", "u_noise_octave_frac"):
                assert array_length(prog, name) >= VORTEX_OCTAVES, name
            assert not [n for n in prog if n in ("u_vortex_cell", "u_vortex_frac")]
    finally:
        build.res.release()


@pytest.mark.parametrize(("vortex", "integrator"),
                         list(itertools.product(("exact", "baked", "off"), limits.INTEGRATORS)))
def test_the_compute_stepper_agrees_with_the_limits(ctx, vortex: str, integrator: str) -> None:
    """stepper = "compute": the kernel alone is built (no transform-feedback program, no vertex
    arrays), with the emitter arrays of the Python length, its two state blocks and the
    counters, and the work group the dispatch's count assumes."""
    build = standalone_build(ctx, "particles", services=Services(solids=SOLIDS))
    try:
        sim = ParticlesPass(build, settings("sprites", True, vortex, integrator,
                                            "compute")).simulation
        assert sim.stepper == "compute" and sim.vaos == []
        assert isinstance(sim.program, moderngl.ComputeShader)
        for name in ("u_emitter_shape", "u_emitter_center", "u_emitter_life",
                     "u_emitter_first"):
            assert array_length(sim.program, name) == EMITTERS, name
        for block in ("StepSource", "StepTarget", "ParticleCounters"):
            assert sim.program.get(block, None) is not None, block
        assert limits.STEP_GROUP == 64
        assert work_group(ctx, sim.program) == (64, 1, 1)
        # the largest pool's dispatch is within GL's least MAX_COMPUTE_WORK_GROUP_COUNT
        assert -(-MAX_COUNT // limits.STEP_GROUP) == 31_250 <= 65_535
    finally:
        build.res.release()


def test_the_sprite_splat_agrees_with_the_limits(ctx) -> None:
    """sprites = "splat": both kernels have the emitter arrays of the Python length, the
    resolve reads the sums' block, and no point program is built."""
    s = dataclasses.replace(settings("sprites", False, "off", "rk2"), sprites="splat")
    build = standalone_build(ctx, "particles")
    try:
        p = ParticlesPass(build, s)
        assert p.splat is not None and p.voxels is None and not hasattr(p, "program")
        for shader in (p.splat.splat_shader, p.splat.tiled_shader):
            for name in ("u_emitter_first", "u_emitter_color"):
                assert array_length(shader, name) == EMITTERS, name
        assert "SpriteAccum" in p.splat.resolve
    finally:
        build.res.release()


@pytest.mark.parametrize("stepper", ["feedback", "compute"])
def test_the_step_captures_one_state_record_per_particle(ctx, stepper: str) -> None:
    """Unborn particles only age: stepping them writes their records back with age + dt and
    nothing else changed, at a stride of 36 bytes, and not a byte beyond the pool (the
    buffer's tail keeps its sentinel): the transform feedback's varyings and the compute
    kernel's words (5 particles, not a multiple of its work group) alike."""
    s = dataclasses.replace(settings("sprites", False, "exact", "rk2", stepper), count=5)
    build = standalone_build(ctx, "particles")
    try:
        p = ParticlesPass(build, s)
        sim = p.simulation
        state = np.zeros(5, dtype=limits.STATE_DTYPE)
        state["pos_age"] = [(0.1 * i, 0.2, -0.3, -10.0 - i) for i in range(5)]
        state["vel_life"] = [(1.0, 2.0, 3.0 + i, 4.0) for i in range(5)]
        state["gen"] = [7, 8, 9, 0xFFFFFFFF, 11]
        assert len(state.tobytes()) == 5 * STATE_BYTES
        sim.buffers[0].write(state.tobytes())
        out = build.res.buffer("probe/out", b"\xab" * (6 * STATE_BYTES))
        fbo = build.res.framebuffer("probe", [build.res.texture("probe", (1, 1), 4)])
        fbo.use()
        dt = 0.25
        set_uniforms(sim.program, {"u_dt": dt, "u_seed": 0})
        if stepper == "feedback":
            sim.vaos[0].transform(out, moderngl.POINTS, vertices=5)
        else:
            sim.dispatch(sim.buffers[0], out)
        data = out.read()
    finally:
        build.res.release()
    assert data[5 * STATE_BYTES:] == b"\xab" * STATE_BYTES
    got = np.frombuffer(data[:5 * STATE_BYTES], dtype=limits.STATE_DTYPE)
    want = state.copy()
    want["pos_age"][:, 3] += np.float32(dt)
    assert got.tobytes() == want.tobytes()


@pytest.mark.parametrize(("stages", "needs"), [
    ({"vertex": "particles/sprite.vert", "fragment": "particles/sprite.frag"}, "MAX_EMITTERS"),
    ({"vertex": "particles/step.vert"}, "MAX_EMITTERS"),
    ({"vertex": "particles/sprite_resolve.vert", "fragment": "particles/sprite_resolve.frag"},
     "SPRITE_SPLAT_WORDS"),
])
def test_a_program_without_the_python_defines_stops_at_its_error(ctx, stages, needs) -> None:
    build = standalone_build(ctx, "particles")
    try:
        with pytest.raises(ShaderError, match=rf"{needs}.*noisefx\.effects\.particles"):
            build.program(**stages, defines={"VORTEX": 0})
    finally:
        build.res.release()


@pytest.mark.parametrize("path", ["particles/voxel_splat.comp", "particles/fluid/advect.comp",
                                  "particles/sprite_splat.comp", "particles/step.comp"])
def test_a_compute_shader_without_the_python_defines_stops_at_its_error(ctx, path) -> None:
    build = standalone_build(ctx, "particles")
    try:
        with pytest.raises(ShaderError, match=r"noisefx\.effects\.particles"):
            build.compute(path)
    finally:
        build.res.release()


# -- the compute kernels' layouts ---------------------------------------------------------------

GL_COMPUTE_WORK_GROUP_SIZE = 0x8267


def work_group(ctx, shader: Any) -> tuple[int, int, int]:
    """The local size the driver compiled ``shader`` (a moderngl ComputeShader) with."""
    import ctypes

    from noisefx.gl.rawgl import proc_of

    proc = proc_of(ctx)
    if proc is None:
        pytest.skip("this context has no GL function pointers (not made by noisefx.gl)")
    get = ctypes.CFUNCTYPE(None, ctypes.c_uint, ctypes.c_uint,
                           ctypes.POINTER(ctypes.c_int))(proc("glGetProgramiv"))
    size = (ctypes.c_int * 3)()
    get(shader.glo, GL_COMPUTE_WORK_GROUP_SIZE, size)
    return tuple(size)


@pytest.mark.parametrize(("path", "extra", "want"), [
    ("particles/fluid/advect.comp", {}, (8, 4, 2)),       # every fluid kernel: grid.glsl
    ("particles/fluid/rbgs.comp", {}, (8, 4, 2)),
    ("particles/voxel_splat.comp", {}, (128, 1, 1)),      # the splat: one particle each
    ("particles/voxel_splat.comp", {"VOXEL_RESOLVE": 1}, (8, 8, 4)),
    ("particles/voxel_splat.comp", {"VOXEL_BRICKS": 1}, (8, 8, 4)),
    ("particles/vortex_bake.comp", "vortex", (32, 1, 1)),
    ("particles/sprite_splat.comp", "depth", (64, 1, 1)),       # one particle each
    ("particles/sprite_splat.comp", "tiled", (8, 8, 1)),        # one tile of a sprite each
    ("particles/step.comp", "step", (64, 1, 1)),                # the compute stepper
])
def test_compute_kernels_use_the_work_groups_the_dispatches_assume(ctx, path, extra,
                                                                  want) -> None:
    """The dispatch counts Python computes (fluid._groups, the splat's rows, the bake's
    G x 1 x 1, the step's ceil(count / 64)) assume the kernels' local sizes: the driver
    reports exactly the limits' values (written here as numbers, so a change is made in
    limits.py and here)."""
    assert limits.FLUID_GROUP == (8, 4, 2) and limits.SPLAT_GROUP == 128
    assert limits.RESOLVE_GROUP == (8, 8, 4) and limits.BAKE_GROUP == 32
    assert limits.SPRITE_GROUP == 64 and limits.SPRITE_TILE == 8 and limits.STEP_GROUP == 64
    if extra == "vortex":
        extra = vortex_defines(VORTEX["exact"])
    elif extra == "step":
        extra = {**vortex_defines(VORTEX["exact"]), "PARTICLES_INTEGRATOR": 1}
    elif extra in ("depth", "tiled"):
        extra = {"DEPTH_REVERSED": 1, **({"SPRITE_SPLAT_TILED": 1} if extra == "tiled" else {})}
    build = standalone_build(ctx, "particles")
    try:
        shader = build.compute(path, {**limits.GLSL_DEFINES, **extra})
        assert work_group(ctx, shader) == want
    finally:
        build.res.release()


@pytest.mark.parametrize(("path", "missing"), [
    ("particles/fluid/advect.comp", "FLUID_GROUP_X"),
    ("particles/fluid/jacobi.comp", "FLUID_IMAGE_STATE"),
    ("particles/voxel_splat.comp", "VOXEL_SPLAT_GROUP"),
    ("particles/voxel_splat.comp", "VOXEL_BRICK"),
    ("particles/vortex_bake.comp", "VORTEX_BAKE_GROUP"),
    ("particles/vortex_bake.comp", "VORTEX_BAKE_KEY_IMAGE_0"),
    ("particles/sprite_splat.comp", "SPRITE_SPLAT_GROUP"),
    ("particles/sprite_splat.comp", "SPRITE_SPLAT_TILE"),
    ("particles/sprite_splat.comp", "SPRITE_SPLAT_WORDS"),
    ("particles/sprite_splat.comp", "SPRITE_MAX_PX"),
    ("particles/step.comp", "PARTICLES_STEP_GROUP"),
    ("particles/step.comp", "PARTICLES_STATE_WORDS"),
    ("particles/step.comp", "PARTICLES_STATE_GEN"),
])
def test_a_kernel_missing_one_layout_define_stops_at_its_error(ctx, path, missing) -> None:
    """Each layout value has no GLSL fallback: leave one out and the kernel does not build."""
    defines = {k: v for k, v in limits.GLSL_DEFINES.items() if k != missing}
    build = standalone_build(ctx, "particles")
    try:
        with pytest.raises(ShaderError, match=r"noisefx\.effects\.particles\.limits"):
            build.compute(path, {**defines, **vortex_defines(VORTEX["exact"]),
                                 "DEPTH_REVERSED": 1, "PARTICLES_INTEGRATOR": 1})
    finally:
        build.res.release()
