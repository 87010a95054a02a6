"""The particles' two steppers (``particles.stepper``): the paper's transform feedback
(glsl/particles/step.vert) and the compute kernel (glsl/particles/step.comp) run the same
particles_step (glsl/particles/step.glsl), so after the same steps from the same start their
pools are the same bytes and their counters equal: no tolerance, any difference is a bug (a
wrong layout, a missing barrier, an fma contracted in one stage and not the other).

Cases: the bundled particles scene (its full pool, the grid fluid and the baked vortex), the
showcase's pool on its ground (ground contacts and CFL substeps, a smaller pool), the mixed pool
of the twin checks (NaN/Inf respawns, every spawn rule, three solids, substeps at the cap), the
stiff field at its substep cap, and pools that are not a multiple of the kernel's work group.
``auto`` picks compute on llvmpipe (one thread for the vertex stage, every core for compute) and
feedback elsewhere; a value that is none of the three is a one-line scene error.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

import moderngl
import numpy as np
import pytest

from noisefx.effects.particles.limits import STEP_GROUP
from noisefx.effects.particles.particles import grounded, stepper_of
from noisefx.effects.particles.studies.common import field_settings, pool_settings, start_state
from noisefx.effects.particles.studies.scaling import scaled
from noisefx.effects.particles.studies.standalone import Standalone
from noisefx.effects.particles.studies.twin_check import DT, SOLIDS, mixed_state, settings
from noisefx.passes.api import Services
from noisefx.scene.loader import load_scene
from noisefx.scene.services import scene_services
from noisefx.scene.standalone import standalone_build
from tests.scenes import scene_error

STEPPERS = ("feedback", "compute")
PARTICLES = load_scene("particles")
SHOWCASE = load_scene("showcase")


def step_both(ctx: Any, s: Any, steps: int, services: Services | None = None, dt: float = DT,
              start: Callable[[Standalone], np.ndarray] | None = None
              ) -> dict[str, tuple[np.ndarray, dict[str, float]]]:
    """Each stepper's pool and summed counters after ``steps`` steps of ``s`` (seed 11) from
    its reset, or from ``start(sa)`` written over it."""
    services = services or Services(solids=SOLIDS)
    out = {}
    for stepper in STEPPERS:
        build = standalone_build(ctx, "particles", services=services)
        with Standalone(build, dataclasses.replace(s, stepper=stepper), services.solids,
                        seed=11, dt=dt) as sa:
            assert sa.sim.stepper == stepper
            if start is not None:
                sa.write(start(sa))
            total: dict[str, float] = {}
            for _ in range(steps):
                sa.step()
                for name, value in sa.counters().items():       # per step: max_substeps too
                    total[name] = max(total.get(name, 0.0), value) if name == "max_substeps" \
                        else total.get(name, 0.0) + value
            out[stepper] = (sa.state(), total)
    return out


def assert_same(pools: dict[str, tuple[np.ndarray, dict[str, float]]]) -> None:
    """The two steppers' pools are the same bytes and their counters are equal."""
    (a, ca), (b, cb) = pools["feedback"], pools["compute"]
    if a.tobytes() != b.tobytes():
        diff = {f: int(np.sum(a[f] != b[f])) for f in ("pos_age", "vel_life", "gen")}
        pytest.fail(f"the pools differ in {diff} components")
    assert ca == cb


def test_the_particles_scene_steps_to_the_same_pool_in_both_steppers(ctx) -> None:
    """The bundled particles scene, its 200,000 particles, 40 steps (the fluid and the vortex
    bake as the scene has them): the same bytes; some thousands born and moved."""
    s = PARTICLES.passes["particles"]
    pools = step_both(ctx, s, 40, Services(), dt=1.0 / PARTICLES.render.fps)
    assert_same(pools)
    state = pools["compute"][0]
    born = state["pos_age"][:, 3] >= 0.0
    assert born.sum() > 1000 and np.abs(state["vel_life"][born, :3]).max() > 0.0


def test_the_showcase_on_its_ground_steps_to_the_same_pool_in_both_steppers(ctx) -> None:
    """The showcase's pool (20,000 of it, the same lifetimes) on its baked ground among its
    solids, 60 steps: the same bytes and counters, ground contacts among them."""
    services = scene_services(SHOWCASE)
    s = scaled(grounded(SHOWCASE.passes["particles"], services.ground), 20_000)
    pools = step_both(ctx, s, 60, Services(ground=services.ground, solids=services.solids),
                      dt=1.0 / SHOWCASE.render.fps)
    assert_same(pools)
    assert pools["compute"][1]["ground_contacts"] > 0


def test_the_mixed_pool_with_nan_and_solids_steps_alike_in_both_steppers(ctx) -> None:
    """The twin checks' mixed pool (every state the step tells apart, NaN/Inf among them, three
    solids, a fast vortex), 3 steps of 0.1 s: NaN respawns and substeps at the cap (4) in
    both, the same bytes."""
    s = settings()
    pools = step_both(ctx, s, 3, start=lambda sa: mixed_state(sa)[0])
    assert_same(pools)
    counters = pools["compute"][1]
    assert counters["nan_respawns"] > 0 and counters["max_substeps"] == s.max_substeps == 4


def test_the_stiff_field_at_its_substep_cap_steps_alike_in_both_steppers(ctx) -> None:
    """The stiff study's field (scale 0.2 m, 2 m/s), RK4 with up to 8 CFL substeps, 30,000
    particles uniform in a 3 m cube, 4 steps of 0.1 s (3 times the study's frame): the cap is
    reached, the same bytes."""
    s = pool_settings(field_settings("stiff"), "rk4", 30_000, max_substeps=8)
    pools = step_both(ctx, s, 4, Services(), dt=0.1,
                      start=lambda sa: start_state(30_000, half=1.5))
    assert_same(pools)
    assert pools["compute"][1]["max_substeps"] == 8


@pytest.mark.parametrize("count", [1, STEP_GROUP - 1, 3 * STEP_GROUP + 37])
def test_a_pool_not_a_multiple_of_the_work_group_steps_alike(ctx, count: int) -> None:
    """The particles scene's pool cut to ``count`` (the same lifetimes), 20 steps: the last,
    partial work group steps its particles and no others (tests/test_particles_limits.py
    checks that nothing is written beyond the pool)."""
    s = scaled(PARTICLES.passes["particles"], count)
    pools = step_both(ctx, s, 20, Services(), dt=1.0 / PARTICLES.render.fps)
    assert_same(pools)
    assert count % STEP_GROUP != 0


def test_the_dispatch_is_followed_by_a_barrier_for_every_later_read(ctx, monkeypatch) -> None:
    """llvmpipe runs commands in order, so a missing barrier changes no pool here: the step is
    checked to issue, after its kernel runs, one barrier with the bits of each way the state is
    read next (the next step's and the splats' storage reads, the point sprites' vertex
    fetches, state() / snapshot()'s read-back; OpenGL 4.6 core, 7.13.2)."""
    calls: list[Any] = []
    build = standalone_build(ctx, "particles")
    s = dataclasses.replace(scaled(PARTICLES.passes["particles"], 100), stepper="compute")
    with Standalone(build, s) as sa:
        run = sa.sim.program.run
        monkeypatch.setattr(sa.sim.program, "run", lambda *a: (calls.append("run"), run(*a)))
        monkeypatch.setattr(ctx, "memory_barrier",
                            lambda bits=moderngl.ALL_BARRIER_BITS: calls.append(bits))
        sa.sim.dispatch(sa.sim.buffers[0], sa.sim.buffers[1])
    need = (moderngl.SHADER_STORAGE_BARRIER_BIT | moderngl.VERTEX_ATTRIB_ARRAY_BARRIER_BIT
            | moderngl.BUFFER_UPDATE_BARRIER_BIT)
    assert calls[0] == "run" and len(calls) == 2 and calls[1] & need == need, calls


def test_auto_is_compute_on_llvmpipe_and_feedback_elsewhere(ctx) -> None:
    """``auto`` reads the renderer string as the landscape's draw chunks do; the two named
    steppers are themselves everywhere. On this context the default pool builds only the
    chosen stepper's program."""
    llvmpipe = "llvmpipe (LLVM 15.0.6, 256 bits)"
    assert stepper_of("auto", llvmpipe) == "compute"
    assert stepper_of("auto", "NVIDIA GeForce RTX 4090/PCIe/SSE2") == "feedback"
    assert stepper_of("feedback", llvmpipe) == "feedback"
    assert stepper_of("compute", "AMD Radeon") == "compute"
    s = scaled(PARTICLES.passes["particles"], 100)
    assert s.stepper == "auto"
    build = standalone_build(ctx, "particles")
    with Standalone(build, s) as sa:
        want = stepper_of("auto", ctx.info["GL_RENDERER"])
        assert sa.sim.stepper == want
        compute = isinstance(sa.sim.program, moderngl.ComputeShader)
        assert compute == (want == "compute") and (sa.sim.vaos == []) == compute
        if "llvmpipe" in ctx.info["GL_RENDERER"]:
            assert want == "compute"


def test_a_stepper_that_is_none_of_the_three_is_a_one_line_scene_error() -> None:
    err = scene_error('[particles]\nstepper = "vertex"\n', "particles.stepper")
    assert "feedback" in str(err) and "compute" in str(err)
