"""The limits Python owns and passes to the GLSL as defines agree with what the driver compiled,
in every program every bundled scene builds.

``noisefx.passes.api.LIBRARY_DEFINES`` gives every pass program the solids' limit
(``MAX_OCCLUDERS``) and the noise library's (``NOISE_MAX_OCTAVES``); the point lights' array
size is the scene's emitted count (``POINT_LIGHTS``). The GLSL keeps no value of its own
(``#ifndef ... #error``), so a program that built has the Python value - this reads the
uniform arrays' lengths back from each program to prove it, and proves each limit was seen in
at least one program (the test is not vacuous). The particles' own limits and layouts have
their test in tests/test_particles_limits.py.
"""

from __future__ import annotations

from collections import Counter
from typing import Any

import moderngl
import pytest

from noisefx.noise.params import MAX_OCTAVES
from noisefx.passes.solids import MAX_OCCLUDERS
from noisefx.scene.loader import bundled_scenes, load_scene
from noisefx.scene.overrides import apply_sets
from tests.frames import hosted

OCCLUDER_ARRAYS = ("u_occluder_shape", "u_occluder_center", "u_occluder_axes",
                   "u_occluder_params", "u_occluder_color")
OCTAVE_ARRAYS = ("u_noise_octave_cell", "u_noise_octave_frac")
LIGHT_ARRAYS = ("u_point_position", "u_point_color")


def programs(host: Any) -> list[tuple[str, Any]]:
    """(name, program) of every program and compute shader the host's scene built."""
    return [(built.name, obj) for built, obj in host.res.items
            if isinstance(obj, moderngl.Program | moderngl.ComputeShader)]


def array_lengths(program: Any, names: tuple[str, ...]) -> dict[str, int]:
    found = {}
    for name in names:
        member = program.get(name, None)
        if member is not None:
            found[name] = member.array_length
    return found


def test_the_limits_are_the_documented_values() -> None:
    assert MAX_OCCLUDERS == 16 and MAX_OCTAVES == 16    # the values the docs state


@pytest.fixture(scope="module")
def seen() -> Counter:
    return Counter()


@pytest.mark.parametrize("scene", bundled_scenes())
def test_uniform_arrays_have_the_python_lengths(ctx, scene: str, seen: Counter) -> None:
    cfg = apply_sets(load_scene(scene), ["render.size=[64, 36]"])
    with hosted(ctx, cfg) as host:
        host.frame(1)                       # noise bindings and lazy programs are made
        lights = host.services.point_lights
        for name, program in programs(host):
            for array, n in array_lengths(program, OCCLUDER_ARRAYS).items():
                assert n == MAX_OCCLUDERS, (scene, name, array, n)
                seen["occluders"] += 1
            for array, n in array_lengths(program, OCTAVE_ARRAYS).items():
                assert n == MAX_OCTAVES, (scene, name, array, n)
                seen["octaves"] += 1
            for array, n in array_lengths(program, LIGHT_ARRAYS).items():
                assert n == lights, (scene, name, array, n)
                seen["lights"] += 1


def test_each_limit_was_read_back_somewhere(seen: Counter) -> None:
    """Runs after the scenes above (file order): every kind of array was found at least once,
    so the agreement checks were not vacuous."""
    if not seen:
        pytest.skip("run with the scene tests above (selected alone, nothing was collected)")
    assert seen["occluders"] > 0 and seen["octaves"] > 0 and seen["lights"] > 0, dict(seen)
