"""``noisefx.gl.resolve``: ``#include "noisefx/..."`` in a user's own source, expanded by the
project's loader; and the text tools behind the exports (``glsl_flatten``, ``glsl_names``).

Tolerance of the compiled checks: TOL = 2e-5, the library's GPU-vs-twin bound at |x| <= 1000
(tests/test_noise_simplex.py); the resolved text is the library itself.
"""

from __future__ import annotations

import moderngl
import numpy as np
import pytest

from noisefx.gl.glsl_flatten import flatten
from noisefx.gl.glsl_names import defined_names
from noisefx.gl.resolve import glsl_path, resolve
from noisefx.gl.shaders import ShaderError
from noisefx.noise import functions, glsl_defines, sample
from noisefx.noise.bindings import NoiseBindings
from noisefx.noise.params import NoiseParams
from tests.bare_programs import evaluate, vertex_source

TOL = 2e-5
LIBRARY = NoiseBindings.defines(NoiseParams(hash=3))   # what every program of the project gets
FUNCTIONS = {f.name: f for f in functions()}
USER = """// the user's own shader, line 1
#include "noisefx/lib/noise/simplex3d.glsl"
#include "noisefx/lib/noise/fractal.glsl"
#ifdef NOT_DEFINED
#include "noisefx/lib/noise/no_such_file.glsl"
#endif
"""


def _points(n: int = 512) -> np.ndarray:
    return np.random.default_rng(11).uniform(-1000, 1000, (n, 4)).astype(np.float32)


def test_glsl_path_holds_the_library():
    assert (glsl_path() / "lib/noise/simplex3d.glsl").is_file()


def test_resolved_user_source_compiles_and_matches_the_twin(ctx):
    """Without uniforms (glsl_defines): the standalone library, seed and octaves as defines."""
    fns = [FUNCTIONS["simplex3"], FUNCTIONS["fbm3"]]
    source = resolve(vertex_source(USER, fns), glsl_defines(seed=9, octaves=3.5))
    assert "#include" not in source and source.startswith("#version 410 core\n")
    assert source.count("#ifndef NOISE_HASH_GLSL") == 1               # each file once
    pts = _points()
    values = evaluate(ctx, source, fns, pts)
    for f in fns:
        own = {"octaves": 3.5} if "octaves" in f.params else {}
        twin = sample(f.name, pts[:, :3].astype(np.float64), seed=9, device="cpu", **own)
        assert np.abs(values[f.name] - twin).max() <= TOL, f.name


def test_resolved_with_uniforms_by_default(ctx):
    """Plain defines: the library as the project compiles it (u_noise_seed and friends)."""
    fns = [FUNCTIONS["simplex3"]]
    source = resolve(vertex_source(USER, fns), NoiseBindings.defines(NoiseParams(hash=2)))
    pts = _points()

    def setup(prog: moderngl.Program) -> None:
        prog["u_noise_seed"].value = 4

    values = evaluate(ctx, source, fns, pts, setup)
    twin = sample("simplex3", pts[:, :3].astype(np.float64), hash=2, seed=4, device="cpu")
    assert np.abs(values["simplex3"] - twin).max() <= TOL


def test_a_source_without_version_comes_back_without_one_and_maps_lines(ctx):
    user = "float broken() { return undefined_thing; }   // line 7 of the source\n"
    source = resolve(USER + user, LIBRARY)
    assert "#version" not in source
    assert source.splitlines()[:4] == ["#define NOISE_HASH 3", "#define NOISE_MAX_COORD "
                                       "268435456.0", "#define NOISE_MAX_OCTAVES 16", "#line 1 0"]
    program = "#version 410 core\n" + source + "\nvoid main() {}\n"
    with pytest.raises(moderngl.Error, match=r"0:7\(\d+\): error: `undefined_thing'"):
        ctx.program(vertex_shader=program)


def test_own_includes_are_left_alone_and_untaken_branches_not_followed():
    source = resolve('#version 430\n#include "mine.glsl"\n' + USER, LIBRARY)
    assert '#include "mine.glsl"' in source
    assert "no_such_file" in source and '#include "noisefx' not in source
    assert source.splitlines()[-1].startswith("// noisefx.gl.resolve: #line source numbers: "
                                              "0 <source>, 1 lib/noise/simplex3d.glsl")


@pytest.mark.parametrize("source, needle", [
    ('#version 410\n#include "noisefx/lib/noise/nope.glsl"\n', "shader file not found"),
    ('#version 410\n#include "noisefx/../app/x.glsl"\n', "must stay inside"),
    ('#version 410\n#if FOO\n#include "noisefx/lib/noise/hash.glsl"\n#endif\n',
     "cannot evaluate"),
    ('void f() {}\n#version 410\n', "<source>:2: #version must be the first line"),
    ('#version 410\n#include "noisefx/lib/noise/fractal.glsl"\n', "NOISE_HASH comes from"),
    ('#version 410\n#define NOISE_HASH 3\n#include "noisefx/lib/noise/fractal.glsl"\n',
     "NOISE_MAX_COORD comes from noisefx.noise.params.MAX_COORD"),
])
def test_resolve_errors_name_the_file_and_line(source, needle):
    with pytest.raises(ShaderError, match=needle):
        resolve(source)


# -- the text tools ----------------------------------------------------------------------------

FLAT = """// a header
#ifndef X_GLSL
#define X_GLSL
#if A == 1
float one() { return 1.0; }   // a comment
#elif A == 2
uniform float gone;
#else
#error "A must be 1 or 2"
#endif
#ifdef B
#define LONG(x) \\
    (x + 1)
#endif
#line 20001 2
#endif
"""


def test_flatten_keeps_guards_and_drops_what_the_defines_decide():
    text = flatten(FLAT, {"A": 1, "B": 1})
    assert text == ("#ifndef X_GLSL\n#define X_GLSL\nfloat one() { return 1.0; }\n"
                    "#define LONG(x) (x + 1)\n#endif\n")
    assert "uniform" in flatten(FLAT, {"A": 2})
    with pytest.raises(ShaderError, match="A must be 1 or 2"):
        flatten(FLAT, {"A": 3})
    with pytest.raises(ShaderError, match="do not decide"):
        flatten(FLAT, {})


def test_defined_names_sees_every_kind():
    text = """#define M 1
const vec2 K[2] = vec2[2](vec2(1.0), vec2(2.0));
uniform usampler2D u_tex;
layout(std140) uniform Block { vec4 member; };
ivec4 g_a, g_b = ivec4(0);
float f(in float x) { float local = x; return local; }
float f(in vec2 x);
"""
    assert defined_names(text) == {"M": "macro", "K": "const", "u_tex": "uniform",
                                   "Block": "block", "g_a": "global", "g_b": "global",
                                   "f": "function"}
