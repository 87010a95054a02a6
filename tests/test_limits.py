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

import re
from collections import Counter
from pathlib import Path
from typing import Any

import moderngl
import pytest

import noisefx.paths
from noisefx.noise.params import MAX_OCTAVES
from noisefx.passes.solids import MAX_OCCLUDERS
from noisefx.scene.loader import bundled_scenes, load_scene
from noisefx.scene.overrides import apply_sets
from tests.frames import hosted

OCCLUDER_ARRAYS = ("u_occluder_shape", "u_occluder_center", "u_occluder_axes",
                   "u_occluder_params", "u_occluder_color")
OCTAVE_ARRAYS = ("u_noise_octave_cell", "u_noise_octave_frac")
LIGHT_ARRAYS = ("u_point_position", "u_point_color")
SHADER_SUFFIXES = {".glsl", ".vert", ".frag", ".tesc", ".tese", ".geom", ".comp"}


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


# -- no fallback values in the GLSL --------------------------------------------------------

_IFNDEF = re.compile(r"^\s*#\s*ifndef\s+(\w+)\s*$")
_DEFINE = re.compile(r"^\s*#\s*define\s+(\w+)\s+(\S.*)$")


def fallbacks(text: str) -> list[tuple[int, str]]:
    """``(line, name)`` of every ``#ifndef X`` directly followed by ``#define X value``: a
    second source for a value Python should pass (an include guard defines no value)."""
    lines = text.splitlines()
    found = []
    for i, line in enumerate(lines[:-1]):
        guard = _IFNDEF.match(line)
        define = _DEFINE.match(lines[i + 1])
        if guard and define and define.group(1) == guard.group(1):
            found.append((i + 1, guard.group(1)))
    return found


def test_no_glsl_file_keeps_a_fallback_value() -> None:
    """Every define a shader reads comes from Python (``#ifndef X`` / ``#error`` in the GLSL):
    ``#ifndef X`` + ``#define X value`` would let the GLSL and Python drift apart."""
    root = Path(noisefx.paths.GLSL_ROOT)
    files = sorted(p for p in root.rglob("*") if p.suffix in SHADER_SUFFIXES)
    assert len(files) > 40
    found = [f"{p.relative_to(root)}:{line} {name}" for p in files
             for line, name in fallbacks(p.read_text(encoding="utf-8"))]
    assert found == []


def test_the_fallback_scan_sees_one() -> None:
    text = "#ifndef GUARD_GLSL\n#define GUARD_GLSL\n#ifndef FOO_MAX\n#define FOO_MAX 8\n#endif\n"
    assert fallbacks(text) == [(3, "FOO_MAX")]
