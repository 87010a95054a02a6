"""``noisefx.noise.glsl``: self-contained GLSL, compiled in a bare program (tests/bare_programs:
nothing of noisefx in it) and compared with the float64 twin; the text itself (no include,
version or uniform; names prefixed; guards); several exports in one shader; bad input.

Tolerance: the library's GPU-vs-twin one (tests/test_noise_simplex.py, test_noise_fractal*,
test_noise_flow*, test_noise_perlin), max |GPU - twin| <= TOL = 2e-5 at |x| <= 1000 for the
same float32 points: float32 evaluation with an exact skew, ~1e-6 on values and ~6e-6 on
gradients measured, and the export is the same GLSL (measured here <= 1e-6 on values, <= 1e-5
on gradients). Gradients of the 2D fractal sums: TOL * sum_i |w_i| fade_i f_i (octave i's
gradient error scales with w_i f_i; test_noise_fractal2), turbulence's left out where an
octave's |n_i| < KINK = 1e-4 (there float32 and float64 may take opposite signs of |n|'s kink).
"""

from __future__ import annotations

import re

import moderngl
import numpy as np
import pytest

from noisefx.noise import functions, glsl, glsl_defines, permutation_texture, sample
from noisefx.noise.origin import octave_frequencies
from noisefx.noise.params import MAX_OCTAVES, normalize, octave_shifts
from noisefx.noise.permutation import perm_texture_data
from noisefx.noise.ref_simplex import simplex2
from noisefx.noise.registry import get
from tests.bare_programs import evaluate, vertex_source

TOL = 2e-5
KINK = 1e-4
N = 2048
FUNCTIONS = {f.name: f for f in functions()}
NAMES = list(FUNCTIONS)
# non-default seed and parameters (one set per shader: the exports share their defines)
SEED = 123457
PARAMS = {"weights": [1.0, -0.6, 0.3, 0.2], "lacunarity": 1.87, "octaves": 3.4,
          "time": 37.25, "period": [3, 5, 7]}
TUNED = ["simplex3", "simplex4_grad", "fbm3", "turbulence2_grad", "flow3", "flow_turbulence3",
         "perlin3_periodic", "perlin2_periodic", "curl3"]


def _points(n: int = N, seed: int = 1234) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform(-1000.0, 1000.0, (n, 4)).astype(np.float32)


def _own(name: str, params: dict) -> dict:
    """The entries of ``params`` that ``name`` takes."""
    return {k: v for k, v in params.items() if k in FUNCTIONS[name].params}


def _grad_tol(name: str, params: dict) -> float:
    """TOL, or for 2D fractal gradients TOL * sum_i |w_i| fade_i f_i (module docstring); the
    damped fBm's gradient carries the octaves' Hessians, times w_i f_i^2: 5 TOL * sum_i |w_i|
    fade_i f_i^2 there (tests/test_noise_fractal_damped.py)."""
    if not (name.endswith("_grad") and FUNCTIONS[name].dim == 2
            and "octaves" in FUNCTIONS[name].params):
        return TOL
    p = normalize(get(name), params)
    freqs = octave_frequencies(p.lacunarity, MAX_OCTAVES)
    damped = "damped" in name
    if damped:
        freqs = freqs * freqs
    fades = np.clip(np.float32(p.octaves) - np.arange(MAX_OCTAVES, dtype=np.float32), 0, 1)
    return (5.0 if damped else 1.0) * TOL * float(np.sum(np.abs(p.weights) * fades * freqs))


def _kink_free(name: str, pts: np.ndarray, params: dict, seed: int, hash: int) -> np.ndarray:
    """Points where every active octave of turbulence2_grad has |simplex2(q_i)| >= KINK."""
    ok = np.ones(len(pts), dtype=bool)
    if name != "turbulence2_grad":
        return ok
    p = normalize(get(name), params)
    for i, f in enumerate(octave_frequencies(p.lacunarity, MAX_OCTAVES)):
        if float(i) < p.octaves and p.weights[i] != 0.0:
            q = ((pts * np.float32(f)).astype(np.float32)
                 + octave_shifts(2)[i].astype(np.float32)).astype(np.float64)
            ok &= np.abs(simplex2(q, seed=seed, hash=hash)) >= KINK
    return ok


def _errors(values: dict[str, np.ndarray], pts: np.ndarray, hash: int, seed: int = 0,
            params: dict | None = None) -> dict[str, float]:
    """name -> max error over tolerance (<= 1 passes), against sample(device="cpu")."""
    ratios = {}
    for name, got in values.items():
        own = _own(name, params or {})
        f = FUNCTIONS[name]
        p = pts[:, : f.dim].astype(np.float64)
        twin = sample(name, p, hash=hash, seed=seed, device="cpu", **own)
        assert got.shape == twin.shape and np.all(np.isfinite(got)), name
        if got.ndim == 1:
            ratios[name] = float(np.abs(got - twin).max()) / TOL
            continue
        value = np.abs(got[:, 0] - twin[:, 0]).max() / TOL
        ok = _kink_free(name, p[:, :2], own, seed, hash)
        assert ok.mean() > 0.95, name
        rest = np.abs(got[ok, 1:] - twin[ok, 1:]).max() / _grad_tol(name, own)
        ratios[name] = float(max(value, rest))
    return ratios


def _perm_setup(ctx: moderngl.Context, seed: int, made: list):
    def setup(prog: moderngl.Program) -> None:
        tex = permutation_texture(ctx, seed)
        made.append(tex)
        tex.use(0)
        prog["u_noise_perm"].value = 0
    return setup


# -- every function x back-end, in a bare program ----------------------------------------------

@pytest.mark.parametrize("hash", [1, 2, 3])
def test_every_function_compiles_bare_and_matches_the_twin(ctx, hash):
    """All registered functions, one program per back-end (the exports pasted one after the
    other: the guards keep each helper once); back-end 1 reads permutation_texture(ctx, 0)."""
    fns = [FUNCTIONS[n] for n in NAMES]
    text = "\n".join(glsl(n, hash=hash) for n in NAMES)
    made: list = []
    pts = _points()
    try:
        values = evaluate(ctx, vertex_source(text, fns), fns, pts,
                          _perm_setup(ctx, 0, made) if hash == 1 else None)
    finally:
        for tex in made:
            tex.release()
    ratios = _errors(values, pts, hash)
    assert max(ratios.values()) <= 1.0, {k: v for k, v in ratios.items() if v > 1.0}


@pytest.mark.parametrize("hash", [1, 2, 3])
def test_seed_and_parameters_reach_the_export(ctx, hash):
    """A non-default seed, weights, lacunarity, fractional octaves, time and period: the bare
    program matches the twin at those, and those values differ from the defaults' (so an export
    that dropped them would fail)."""
    fns = [FUNCTIONS[n] for n in TUNED]
    text = "\n".join(glsl(n, hash=hash, seed=SEED, **_own(n, PARAMS)) for n in TUNED)
    made: list = []
    pts = _points(1024, seed=99)
    try:
        values = evaluate(ctx, vertex_source(text, fns), fns, pts,
                          _perm_setup(ctx, SEED, made) if hash == 1 else None)
    finally:
        for tex in made:
            tex.release()
    ratios = _errors(values, pts, hash, SEED, PARAMS)
    assert max(ratios.values()) <= 1.0, {k: v for k, v in ratios.items() if v > 1.0}
    defaults = _errors(values, pts, hash)
    assert min(defaults.values()) > 100.0, defaults


def test_time_may_be_the_callers_own_uniform(ctx):
    """time="u_t": the export reads the caller's uniform (declared before it)."""
    fns = [FUNCTIONS["flow3"], FUNCTIONS["flow3_grad"]]
    text = "uniform float u_t;\n" + glsl("flow3", time="u_t") + glsl("flow3_grad", time="u_t")
    assert "#define NOISE_TIME (u_t)" in text
    pts = _points(512)

    def setup(prog: moderngl.Program) -> None:
        prog["u_t"].value = 201.5

    values = evaluate(ctx, vertex_source(text, fns), fns, pts, setup)
    ratios = _errors(values, pts, 3, params={"time": 201.5})
    assert max(ratios.values()) <= 1.0, ratios


# -- the text ----------------------------------------------------------------------------------

def _defined(text: str) -> set[str]:
    """File-scope names by the export's layout (definitions start in column 0; bodies are
    indented or on the definition's line): macros, consts, uniforms, globals, functions."""
    names = set(re.findall(r"^#define\s+(\w+)", text, re.M))
    for line in text.split("\n"):
        decl = re.match(r"^(?:const\s+|uniform\s+)?\w+\s+(\w+)\s*(?:\(|\[|=|;)", line)
        if decl and not line.startswith(("#", " ", "}", "{", "return")):
            names.add(decl.group(1))
    return names


@pytest.mark.parametrize("hash", [2, 3])
@pytest.mark.parametrize("name", NAMES)
def test_text_has_no_include_version_uniform_or_sampler(name, hash):
    text = glsl(name, hash=hash)
    code = re.sub(r"//[^\n]*", "", text)
    for word in ("#include", "#version", "uniform", "sampler", "texelFetch", "layout", "buffer",
                 "u_noise_", "NoiseGradients", "NoiseOctaves"):
        assert word not in code, word
    # only include guards remain of the library's conditionals
    conditionals = re.findall(r"^#\s*(if|ifdef|ifndef|elif|else)\b(.*)$", code, re.M)
    assert conditionals and all(w == "ifndef" and g.strip().endswith("_GLSL")
                                for w, g in conditionals), conditionals
    assert "\\\n" not in code            # no line continuation (GLSL 4.10 has none)


@pytest.mark.parametrize("name", NAMES)
def test_back_end_1_keeps_only_the_permutation_texture(name):
    code = re.sub(r"//[^\n]*", "", glsl(name, hash=1))
    assert re.findall(r"\buniform\s+\w+\s+(\w+)", code) == ["u_noise_perm"]
    assert "NoiseGradients" not in code and "layout" not in code


@pytest.mark.parametrize("hash", [1, 3])
@pytest.mark.parametrize("name", NAMES)
def test_defined_names_are_entry_points_or_prefixed(name, hash):
    text = glsl(name, hash=hash, **_own(name, PARAMS))
    defined = _defined(text)
    assert name in defined
    stray = {n for n in defined if n not in FUNCTIONS and not n.startswith(("noise_", "NOISE_"))
             and n != "u_noise_perm"}
    assert not stray, stray
    # the helpers the library does not prefix were renamed, not dropped
    if name == "flow3_grad":
        assert {"noise_flow3_grad_at", "NOISE_FLOW_TAU", "noise_perlin_lerp"} <= defined


def test_the_entry_point_signature_heads_the_text():
    assert "// float simplex4_grad(in vec4 p, out vec4 grad): " in glsl("simplex4_grad")
    assert "// vec3 curl3(in vec3 p): " in glsl("curl3")


def test_defines_hold_the_float32_values_exactly():
    """Every float define reads back as the float32 value the twin uses."""
    defines = glsl_defines(lacunarity=1.87, octaves=3.4, time=1000.1,
                           weights=[1 / 3, 0.1, -0.7, 1e-30])
    p = normalize(get("flow_turbulence3"), {"lacunarity": 1.87, "octaves": 3.4,
                                            "weights": [1 / 3, 0.1, -0.7, 1e-30]})
    assert np.float32(float(defines["NOISE_LACUNARITY"])) == np.float32(p.lacunarity)
    assert np.float32(float(defines["NOISE_OCTAVES"])) == np.float32(p.octaves)
    weights = [float(v) for v in re.findall(r"[-\d.e+]+(?=[,)])",
                                            defines["NOISE_WEIGHTS"].split("](", 1)[1])]
    assert np.array_equal(np.float32(weights), np.float32(p.weights))
    # time wrapped mod 256 s in float64 first: 1000.1 - 3 * 256
    assert np.float32(float(defines["NOISE_TIME"])) == np.float32(1000.1 - 768.0)


# -- several exports in one shader -------------------------------------------------------------

def test_two_exports_with_the_same_defines_share_one_shader(ctx):
    fns = [FUNCTIONS["simplex3"], FUNCTIONS["fbm3"], FUNCTIONS["curl3"]]
    text = glsl("simplex3", seed=5) + glsl("fbm3", seed=5) + glsl("simplex3", seed=5) + \
        glsl("curl3", seed=5)
    pts = _points(256)
    ratios = _errors(evaluate(ctx, vertex_source(text, fns), fns, pts), pts, 3, seed=5)
    assert max(ratios.values()) <= 1.0, ratios


@pytest.mark.parametrize("second", [
    {"name": "simplex3", "seed": 6},                     # another seed
    {"name": "simplex3", "hash": 2, "seed": 5},          # another back-end
    {"name": "fbm3", "seed": 5, "octaves": 4},           # other fractal parameters
])
def test_exports_that_disagree_are_a_compile_error(ctx, second):
    second = dict(second)
    name = second.pop("name")
    text = glsl("fbm3", seed=5) + glsl(name, **second)
    with pytest.raises(moderngl.Error, match="Redefinition of macro"):
        ctx.program(vertex_shader=vertex_source(text, []), varyings=["v_out"])


# -- back-end 1's texture ----------------------------------------------------------------------

def test_permutation_texture_is_back_end_1s_table(ctx):
    tex = permutation_texture(ctx, 42)
    try:
        assert (tex.size, tex.components, tex.dtype) == ((256, 257), 1, "u1")
        assert tex.read() == perm_texture_data(42).tobytes()
    finally:
        tex.release()
    with pytest.raises(ValueError, match=r"seed must be in \[0, 2\*\*32\)"):
        permutation_texture(ctx, -1)


# -- bad input ---------------------------------------------------------------------------------

@pytest.mark.parametrize("call, needle", [
    (lambda: glsl("simplex5"), "known: curl3, fbm2"),
    (lambda: glsl("simplex3", hash=4), "use (1, 2, 3)"),
    (lambda: glsl("simplex3", octaves=3), "accepts hash, seed"),
    (lambda: glsl("fbm3", wieghts=[1]), "accepts hash, lacunarity, octaves, seed, weights"),
    (lambda: glsl("fbm3", octaves=17), "octaves must be in [0, 16]"),
    (lambda: glsl("simplex3", seed=-1), "seed must be in"),
    (lambda: glsl("simplex3", origin=(1e6, 0, 0)), "needs uniforms"),
    (lambda: glsl("flow3", time="u_time; discard"), "GLSL float expression"),
    (lambda: glsl("flow3", time="(u_time"), "GLSL float expression"),
    (lambda: glsl("simplex3", time="u_time"), "accepts hash, seed"),
    (lambda: glsl_defines(colour=1), "accepts hash, lacunarity"),
])
def test_bad_input_is_one_line_naming_what_is_allowed(call, needle):
    with pytest.raises(ValueError) as info:
        call()
    message = str(info.value)
    assert "\n" not in message and needle in message, message
