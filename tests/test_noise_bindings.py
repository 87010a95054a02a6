"""Slots (texture units / uniform bindings by name), NoiseBindings (lazy noise GL state) and
the origin split a render pass uses, checked against the sampler with a render-style program."""

from __future__ import annotations

import numpy as np
import pytest

from noisefx.gl.shaders import preprocess
from noisefx.gl.slots import Slots, SlotsExhaustedError
from noisefx.noise import reference
from noisefx.noise.bindings import OCTAVE_BUFFERS, NoiseBindings, noise_params
from noisefx.noise.origin import origin_split, safe_inputs
from noisefx.noise.ref_fractal import octave_sum
from noisefx.noise.registry import get
from noisefx.noise.sampler import NoiseSampler
from noisefx.paths import GLSL_ROOT

# -- Slots -------------------------------------------------------------------------------------


def test_slots_are_stable_and_unique_per_name() -> None:
    slots = Slots()
    a, b = slots.texture_unit("a"), slots.texture_unit("b")
    assert a != b and slots.texture_unit("a") == a and slots.texture_unit("b") == b
    x, y = slots.uniform_binding("X"), slots.uniform_binding("Y")
    assert x != y and slots.uniform_binding("X") == x
    # texture units and binding points are separate namespaces
    assert slots.uniform_binding("a") == 2 and slots.texture_unit("a") == a
    assert slots.table() == {"texture:a": a, "texture:b": b, "uniform:X": x, "uniform:Y": y,
                             "uniform:a": 2}


def test_slots_exhaustion_is_a_clear_error() -> None:
    slots = Slots(texture_units=3, uniform_bindings=2, reserved_units=(1,))
    assert [slots.texture_unit(n) for n in ("a", "b")] == [0, 2]     # 1 is reserved
    with pytest.raises(SlotsExhaustedError, match=r"'c'.*all 3 taken.*reserved \[1\]"):
        slots.texture_unit("c")
    assert slots.texture_unit("a") == 0          # asking again for a known name still works
    slots.uniform_binding("X")
    slots.uniform_binding("Y")
    with pytest.raises(SlotsExhaustedError, match=r"uniform buffer binding.*'Z'"):
        slots.uniform_binding("Z")
    with pytest.raises(ValueError):
        Slots(texture_units=0)


def test_slots_for_context_read_the_gl_limits(ctx) -> None:
    slots = Slots.for_context(ctx)
    assert slots.max_texture_units == ctx.info["GL_MAX_COMBINED_TEXTURE_IMAGE_UNITS"]
    assert slots.max_uniform_bindings == ctx.info["GL_MAX_UNIFORM_BUFFER_BINDINGS"]
    assert ctx.default_texture_unit in slots.reserved_units   # moderngl writes through it
    units = [slots.texture_unit(f"t{k}") for k in range(ctx.default_texture_unit + 2)]
    assert ctx.default_texture_unit not in units and len(set(units)) == len(units)


# -- NoiseBindings: nothing until needed ---------------------------------------------------------


@pytest.fixture
def owned(ctx):
    """A sampler with its own bindings (fresh accounting), released after the test."""
    made: list[tuple[str, str, object]] = []
    sampler = NoiseSampler(ctx, on_build=lambda kind, name, obj: made.append((kind, name, obj)))
    yield sampler, made
    sampler.release()


def _bind(sampler: NoiseSampler, name: str, **given) -> None:
    fn = get(name)
    p = noise_params(fn, given)
    sampler.bindings.bind(sampler.program(fn, p.hash), fn, p)


def test_bindings_create_nothing_until_a_program_needs_it(ctx, owned) -> None:
    sampler, made = owned
    bindings = sampler.bindings
    assert bindings.built == []
    _bind(sampler, "simplex3", hash=3, seed=5)             # pcg: no texture, no blocks
    _bind(sampler, "simplex4", hash=2)
    assert bindings.built == []
    _bind(sampler, "turbulence3", hash=3)                  # fractal: only the octave block
    assert bindings.built == [("buffer", "NoiseOctaves:1")]
    _bind(sampler, "simplex3", hash=1, seed=5)             # back-end 1: texture + gradients
    assert bindings.built[1:] == [("texture", "noise_perm:seed5"), ("buffer", "NoiseGradients")]
    # every object reached the sampler's accounting and its on_build callback
    assert all(entry in sampler.built for entry in bindings.built)
    assert [(k, n) for k, n, _ in made] == sampler.built
    assert all(obj is not None for _, _, obj in made)


def test_one_permutation_texture_per_seed(ctx, owned) -> None:
    sampler, _ = owned
    pts = np.random.default_rng(3).uniform(-9, 9, (64, 3))
    a = sampler.evaluate("simplex3", pts, hash=1, seed=1)
    b = sampler.evaluate("simplex3", pts, hash=1, seed=2)
    again = sampler.evaluate("simplex3", pts, hash=1, seed=1)
    textures = [n for k, n in sampler.bindings.built if k == "texture"]
    assert textures == ["noise_perm:seed1", "noise_perm:seed2"]
    assert [n for _, n in sampler.bindings.built].count("NoiseGradients") == 1
    assert np.array_equal(a, again) and not np.allclose(a, b)   # the seed's texture is bound
    for seed, got in ((1, a), (2, b)):
        twin = reference.evaluate("simplex3", pts.astype(np.float32).astype(np.float64),
                                  hash=1, seed=seed)
        assert np.abs(got - twin).max() <= 2e-5


def test_octave_buffers_per_content_then_one_shared(ctx, owned) -> None:
    """Equal contents share a buffer; past OCTAVE_BUFFERS distinct contents one shared buffer
    is rewritten per bind - every evaluation still matches the twin."""
    sampler, _ = owned
    pts = np.random.default_rng(4).uniform(-9, 9, (256, 3))
    f32 = pts.astype(np.float32).astype(np.float64)
    for k in range(OCTAVE_BUFFERS + 3):
        octaves = 1.0 + 0.25 * k
        got = sampler.evaluate("fbm3", pts, octaves=octaves)
        assert np.abs(got - reference.evaluate("fbm3", f32, octaves=octaves)).max() <= 2e-5
    sampler.evaluate("fbm3", pts, octaves=1.0)                # seen before: no new buffer
    names = [n for _, n in sampler.bindings.built]
    assert names == [f"NoiseOctaves:{k + 1}" for k in range(OCTAVE_BUFFERS)] + [
        "NoiseOctaves:shared"]


def test_bind_refuses_a_program_of_another_back_end(ctx, owned) -> None:
    sampler, _ = owned
    fn = get("simplex3")
    with pytest.raises(ValueError, match="another hash back-end"):
        sampler.bindings.bind(sampler.program(fn, 1), fn, noise_params(fn, {"hash": 3}))
    with pytest.raises(ValueError, match="another hash back-end"):
        sampler.bindings.bind(sampler.program(fn, 3), fn, noise_params(fn, {"hash": 1}))


def test_release_drops_the_objects_and_later_binds_remake_them(ctx) -> None:
    bindings = NoiseBindings(ctx)
    tex = bindings.permutation_texture(7)
    assert bindings.permutation_texture(7) is tex
    bindings.release()
    assert bindings.permutation_texture(7) is not tex
    assert [n for _, n in bindings.built] == ["noise_perm:seed7", "noise_perm:seed7"]
    bindings.release()


def test_defines() -> None:
    p = noise_params(get("simplex3"), {"hash": 2})
    limits = dict(NoiseBindings.GLSL_DEFINES)      # NOISE_MAX_OCTAVES: test_the_octave_limit...
    assert NoiseBindings.defines(p) == {**limits, "NOISE_HASH": 2}
    assert NoiseBindings.defines(p, origin=True) == {**limits, "NOISE_HASH": 2, "NOISE_ORIGIN": 1}


# -- origin split ------------------------------------------------------------------------------


def test_safe_inputs_is_origin_split_plus_local_points() -> None:
    rng = np.random.default_rng(5)
    origin = np.array([1.5e6, -2.25e6, 3.1e5])
    pts = origin + rng.uniform(-3, 3, (10, 3))
    for name in ("simplex3", "fbm3"):
        fn = get(name)
        safe = safe_inputs(fn, pts, origin, 1)
        part = origin_split(fn, origin, 1)
        assert np.array_equal(safe.cells, part.cells) and np.array_equal(safe.fracs, part.fracs)
        assert np.array_equal(safe.split.cells, part.cells)
        assert np.array_equal(safe.local, pts - origin)
        assert len(part.cells) == (16 if name == "fbm3" else 1)


def test_bind_checks_the_split_fits(ctx, owned) -> None:
    sampler, _ = owned
    fn, fractal = get("simplex3"), get("fbm3")
    p = noise_params(fn, {})
    prog = sampler.program(fn, p.hash, origin=True)
    with pytest.raises(ValueError, match="does not fit"):
        sampler.bindings.bind(prog, fn, p, origin_split(fractal, np.zeros(3), p.hash))
    q = noise_params(fractal, {"octaves": 6})
    short = origin_split(fractal, np.zeros(3), q.hash, octaves=4)
    with pytest.raises(ValueError, match="does not fit"):
        sampler.bindings.bind(sampler.program(fractal, q.hash, origin=True), fractal, q, short)


# -- a render-style program: same values as the sampler ----------------------------------------

RENDER_FRAG = "test/render_noise.frag"
RENDER_VERT = "noise/sample.vert"
# a pass's fragment shader: the noise at camera-relative local points (here from a uniform
# array, one per pixel of a 16 x 1 target); far origins the way bindings.py describes
RENDER_TEMPLATE = """#version 410 core
#include "INCLUDE"
uniform vec3 u_local[16];
#ifdef NOISE_ORIGIN
uniform ivec4 u_noise_cell_origin;
uniform vec4 u_noise_frac_origin;
#endif
layout(location = 0) out vec4 o_value;
void main()
{
    vec3 p = u_local[int(gl_FragCoord.x)];
#ifdef NOISE_ORIGIN
    noise_cell_offset = u_noise_cell_origin;
    p += u_noise_frac_origin.xyz;
#endif
    o_value = vec4(CALL(p), 0.0, 0.0, 0.0);
}
"""


def _render(ctx, bindings: NoiseBindings, name: str, local: np.ndarray, given: dict,
            origin: np.ndarray | None = None) -> np.ndarray:
    """Compile the pass-style program with bindings.defines, bind with bindings.bind, draw 16
    pixels, read the values back."""
    fn = get(name)
    p = noise_params(fn, given, far=origin is not None)
    text = RENDER_TEMPLATE.replace("INCLUDE", fn.include).replace("CALL", name)

    def read(path: str) -> str:
        return text if path == RENDER_FRAG else (GLSL_ROOT / path).read_text(encoding="utf-8")

    defines = bindings.defines(p, origin=origin is not None)
    prog = ctx.program(vertex_shader=preprocess(RENDER_VERT, defines).source,
                       fragment_shader=preprocess(RENDER_FRAG, defines, read=read).source)
    vao = ctx.vertex_array(prog, [])
    tex = ctx.texture((16, 1), 4, dtype="f4")
    fbo = ctx.framebuffer(color_attachments=[tex])
    try:
        split = None if origin is None else origin_split(fn, origin, p.hash, p.lacunarity)
        bindings.bind(prog, fn, p, split)
        prog["u_local"].write(np.asarray(local, dtype=np.float32).tobytes())
        fbo.use()
        fbo.viewport = (0, 0, 16, 1)
        vao.render(vertices=3)
        values = np.frombuffer(fbo.read(components=4, dtype="f4"), dtype=np.float32)
        return values.reshape(16, 4)[:, 0].astype(np.float64)
    finally:
        ctx.detect_framebuffer(0).use()
        for obj in (fbo, tex, vao, prog):
            obj.release()


@pytest.mark.parametrize("name, given", [
    ("simplex3", {"hash": 1, "seed": 3}),          # permutation texture + gradient block
    ("simplex3", {"hash": 3, "seed": 9}),          # pcg seed uniform
    ("fbm3", {"hash": 2, "octaves": 3.5, "lacunarity": 1.9}),   # octave block
])
def test_render_program_matches_the_sampler(ctx, owned, name: str, given: dict) -> None:
    sampler, _ = owned
    local = np.random.default_rng(6).uniform(-50, 50, (16, 3)).astype(np.float32)
    got = _render(ctx, sampler.bindings, name, local, given)
    want = sampler.evaluate(name, local, **given)
    assert np.abs(got - want).max() <= 1e-6
    assert np.abs(want).max() > 0.05                         # not all (trivially equal) zeros


@pytest.mark.parametrize("name, given", [
    ("simplex3", {"hash": 1}), ("simplex3", {"hash": 3}),
    ("fbm3", {"hash": 3, "octaves": 5.0}),
])
def test_render_program_far_origin_camera_relative(ctx, owned, name: str, given: dict) -> None:
    """A camera at |x| ~ 1e6: the pass sends (point - camera) as float32 and binds the
    camera's float64 split; the values equal the sampler's far-origin path and the float64
    truth, while raw float32 coordinates there are visibly wrong."""
    sampler, _ = owned
    rng = np.random.default_rng(8)
    camera = np.array([1.234567e6 + 0.3, -9.87654e5 + 0.7, 6.5e5 + 0.1])
    world = camera + rng.uniform(-4, 4, (16, 3))
    local = (world - camera).astype(np.float32)
    got = _render(ctx, sampler.bindings, name, local, given, origin=camera)
    want = sampler.evaluate(name, world, origin=camera, **given)
    assert np.abs(got - want).max() <= 1e-6
    truth = _float64_truth(name, world, given)
    assert np.abs(got - truth).max() <= 1e-4
    naive = _render(ctx, sampler.bindings, name, world.astype(np.float32), given)
    assert np.abs(naive - truth).max() > 1e-3


def _float64_truth(name: str, world: np.ndarray, given: dict) -> np.ndarray:
    """The function at float64 points of |x| ~ 1e6: the twin in float64 (fractal sums with
    float64 octave coordinates; the default fractal twin rounds them to float32)."""
    fn = get(name)
    if "octaves" not in fn.params:
        return reference.evaluate(name, world, **given)
    p = noise_params(fn, given)
    return octave_sum(world, get("simplex3").twin, seed=p.seed, hash=p.hash, weights=p.weights,
                      lacunarity=p.lacunarity, octaves=p.octaves, absolute=fn.unsigned,
                      octave_point=lambda q, f: q * f)


# -- the limits the noise GLSL reads ------------------------------------------------------------


def test_the_octave_limit_is_pythons() -> None:
    """NOISE_MAX_OCTAVES = params.MAX_OCTAVES in every noise program's defines and in every
    pass program's (LIBRARY_DEFINES); the GLSL has no default of its own: without the define
    the loader stops at lib/noise/octaves.glsl's #error (file:line), and no octave file's code
    writes the number."""
    import re

    from noisefx.gl.shaders import ShaderError
    from noisefx.noise.params import MAX_OCTAVES, NoiseParams
    from noisefx.passes.api import LIBRARY_DEFINES

    defines = NoiseBindings.defines(NoiseParams(), origin=True)
    assert defines["NOISE_MAX_OCTAVES"] == MAX_OCTAVES == LIBRARY_DEFINES["NOISE_MAX_OCTAVES"]
    entry = {"m.frag": '#version 410 core\n#include "lib/noise/fractal.glsl"\n'}

    def read(path: str) -> str:
        return entry[path] if path in entry else (GLSL_ROOT / path).read_text(encoding="utf-8")

    without = {k: v for k, v in defines.items() if k != "NOISE_MAX_OCTAVES"}
    with pytest.raises(ShaderError, match="NOISE_MAX_OCTAVES comes from") as err:
        preprocess("m.frag", without, read=read)
    lines = (GLSL_ROOT / "lib/noise/octaves.glsl").read_text().split("\n")
    assert err.value.file == "lib/noise/octaves.glsl"
    assert lines[err.value.line - 1].startswith("#error")
    assert "u_noise_weights[NOISE_MAX_OCTAVES / 4]" in preprocess("m.frag", defines,
                                                                  read=read).source
    for name in ("octaves", "fractal", "fractal2d", "flow_turbulence"):
        text = (GLSL_ROOT / f"lib/noise/{name}.glsl").read_text()
        code = "\n".join(line.split("//")[0] for line in text.split("\n"))
        assert not re.search(rf"\b{MAX_OCTAVES}\b", code), name
