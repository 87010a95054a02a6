"""NoiseSampler: chunking, lazy GL objects, caching, errors; registry and reference plumbing."""

from __future__ import annotations

import numpy as np
import pytest

from noisefx.gl.shaders import ShaderError, preprocess
from noisefx.noise import reference, registry
from noisefx.noise.bindings import NoiseBindings
from noisefx.noise.params import DEFAULT_HASH, DEFAULT_WEIGHTS, normalize
from noisefx.noise.registry import NoiseFunction, get
from noisefx.noise.sampler import CHUNK_WIDTH, FRAGMENT, NoiseSampler, fragment_source
from noisefx.paths import GLSL_ROOT

OWNED = ["curl3", "fbm3", "fbm4", "simplex2", "simplex3", "simplex3_grad", "simplex4",
         "simplex4_grad", "turbulence3", "turbulence4"]


def test_registry_has_the_simplex_family_with_existing_includes():
    table = registry.registry()
    for name in OWNED:
        fn = table[name]
        assert fn.name == name and name in fn.call
        assert (GLSL_ROOT / fn.include).is_file()
        assert fn.doc and callable(fn.twin)
        assert getattr(reference, name) is fn.twin
    assert registry.REGISTRY is table


@pytest.mark.parametrize("name", sorted(registry.registry()))
def test_unsigned_flag_matches_the_twin(name):
    """``unsigned`` (images show 0..1, precision uses abs-sums) holds exactly where the twin
    never goes negative."""
    fn = get(name)
    pts = np.random.default_rng(9).uniform(-30, 30, (4000, fn.dim))
    values = reference.evaluate(name, pts)
    assert fn.unsigned == bool(np.all(values >= 0.0))


def test_unknown_name_lists_known_ones():
    with pytest.raises(KeyError, match="simplex3"):
        get("simplex5")


def test_fragment_source_pastes_include_and_call():
    text = fragment_source(get("simplex4_grad"))
    assert '#include "lib/noise/simplex4d.glsl"' in text
    assert "    simplex4_grad(p, r);" in text
    assert "    r = simplex3(p);" in fragment_source(get("simplex3"))
    pre = preprocess(FRAGMENT, {**NoiseBindings.GLSL_DEFINES, "NOISE_HASH": 2, "NOISE_DIM": 3,
                                "NOISE_OUT": 1, "NOISE_PACK": 1},
                     read=lambda path: fragment_source(get("simplex3")) if path == FRAGMENT
                     else (GLSL_ROOT / path).read_text())
    assert pre.source.count("#define NOISE_HASH_GLSL") == 1    # hash.glsl pasted once
    assert "lib/noise/hash.glsl" in pre.files


def test_params_defaults_and_validation():
    fn = get("fbm3")
    p = normalize(fn, {})
    assert p.weights[:5] == DEFAULT_WEIGHTS and p.octaves == 5.0 and p.lacunarity == 2.0
    assert normalize(fn, {"weights": [1, 1]}).octaves == 2.0
    assert normalize(fn, {"lacunarity": 1.9}).lacunarity == float(np.float32(1.9))
    with pytest.raises(TypeError, match="accepts"):
        normalize(get("simplex3"), {"time": 1.0})
    with pytest.raises(ValueError):
        normalize(fn, {"hash": 4})
    with pytest.raises(ValueError):
        normalize(fn, {"seed": -1})


def test_reference_checks_shapes():
    with pytest.raises(ValueError, match="shape"):
        reference.evaluate("simplex3", np.zeros((4, 2)))


def test_chunked_evaluation_of_2e6_points(ctx, gl):
    """2.1e6 points in 5 chunks (chunk_rows 200) equal a one-chunk run bit for bit, and the
    twin on a subsample (chunk starts and ends included) within 2e-5."""
    sampler = NoiseSampler(gl.ctx, chunk_rows=200)
    pts = np.random.default_rng(1234).uniform(-100, 100, (2_100_000, 3)).astype(np.float32)
    try:
        got = sampler.evaluate("simplex3", pts, hash=3)
        assert got.shape == (len(pts),) and np.all(np.isfinite(got))
        step = CHUNK_WIDTH * 200
        edges = np.r_[np.arange(0, len(pts), step), np.arange(step - 1, len(pts), step)]
        idx = np.unique(np.r_[np.arange(0, len(pts), 997), edges, len(pts) - 1])
        twin = reference.evaluate("simplex3", pts[idx].astype(np.float64), hash=3)
        assert np.abs(got[idx] - twin).max() <= 2e-5
        other = NoiseSampler(gl.ctx)
        single = other.evaluate("simplex3", pts[idx], hash=3)
        other.release()
        assert np.array_equal(single, got[idx])
    finally:
        sampler.release()


@pytest.mark.parametrize("name", ["simplex2", "simplex3", "fbm4", "curl3", "simplex4_grad"])
def test_packed_texels_keep_point_order(ctx, gl, name):
    """Scalar functions pack 4 points per texel (point-major, dim 2, 3 and 4): counts that are
    not multiples of 4 and every shift of the points within a texel give the same value per
    point (bit for bit), matching the twin; vector functions (one point per texel of a
    dim-component texture) pass the same check."""
    fn = get(name)
    pts = np.random.default_rng(77).uniform(-20, 20, (4099, fn.dim))
    sampler = NoiseSampler(gl.ctx)
    try:
        got = sampler.evaluate(name, pts, hash=3)
        assert got.shape[0] == len(pts)
        twin = reference.evaluate(name, pts.astype(np.float32).astype(np.float64), hash=3)
        assert np.abs(got - twin).max() <= 2e-5
        for shift in (1, 2, 3):
            assert np.array_equal(sampler.evaluate(name, pts[shift:], hash=3), got[shift:])
        assert np.array_equal(sampler.evaluate(name, pts[-1:], hash=3), got[-1:])
    finally:
        sampler.release()


def test_gl_objects_are_made_only_when_needed(ctx, gl):
    sampler = NoiseSampler(gl.ctx)
    try:
        pts = np.zeros((10, 3))
        sampler.evaluate("simplex3", pts, hash=2)
        kinds = [name for _, name in sampler.built]
        assert not any(n.startswith(("noise_perm", "NoiseGradients", "NoiseOctaves"))
                       for n in kinds)
        sampler.evaluate("simplex3", pts, hash=1, seed=4)
        sampler.evaluate("simplex3", pts, hash=1, seed=4)       # cached: nothing new
        sampler.evaluate("turbulence3", pts, hash=3)
        kinds = [name for _, name in sampler.built]
        assert kinds.count("noise_perm:seed4") == 1 and kinds.count("NoiseGradients") == 1
        assert kinds.count("noise:simplex3:hash1") == 1 and "NoiseOctaves:1" in kinds
    finally:
        sampler.release()


def test_shader_errors_name_the_file(ctx, gl):
    bad = NoiseFunction("_broken", 3, 1, "lib/noise/simplex3d.glsl", "simplex3(p, 1.0)",
                        lambda p, **k: p)
    sampler = NoiseSampler(gl.ctx)
    with pytest.raises(ShaderError, match=r"sample\.frag"):
        sampler.evaluate(bad, np.zeros((1, 3)))


def test_output_layout_for_vector_functions(ctx, gl):
    sampler = NoiseSampler(gl.ctx)
    try:
        pts = np.random.default_rng(1234).uniform(-5, 5, (100, 3))
        assert sampler.evaluate("curl3", pts).shape == (100, 3)
        assert sampler.evaluate("simplex3_grad", pts).shape == (100, 4)
        assert sampler.evaluate("simplex4_grad", np.zeros((7, 4))).shape == (7, 4)
        with pytest.raises(ValueError, match="shape"):
            sampler.evaluate("simplex3", np.zeros((3, 4)))
    finally:
        sampler.release()


def test_time_evaluate_reports_positive_rates(ctx, gl):
    sampler = NoiseSampler(gl.ctx)
    try:
        result = sampler.time_evaluate("simplex3", np.zeros((CHUNK_WIDTH * 4, 3)), repeats=3)
        assert result["seconds"] > 0 and result["samples_per_s"] > 0
    finally:
        sampler.release()


@pytest.mark.parametrize("name", ["simplex3", "curl3"])
def test_input_layouts_and_result_dtype_give_the_same_values(ctx, sampler, name):
    """float32 C-contiguous points (uploaded without a copy), float64 points, a strided view
    and a Fortran-ordered copy give identical values; dtype=float32 returns the same numbers
    without the float64 copy. Ragged tails (not a whole 2048-point row) included."""
    fn = get(name)
    pts = np.random.default_rng(12).uniform(-50, 50, (2 * CHUNK_WIDTH + 777, fn.dim))
    f32 = pts.astype(np.float32)
    want = sampler.evaluate(name, f32)
    assert want.dtype == np.float64
    twin = reference.evaluate(name, f32.astype(np.float64))
    assert np.abs(want - twin).max() <= 2e-5 * (1 if fn.out == 1 else 10)
    wide = np.zeros((len(pts), fn.dim + 2), dtype=np.float32)
    wide[:, 1: 1 + fn.dim] = f32
    for variant in (f32.astype(np.float64), wide[:, 1: 1 + fn.dim], np.asfortranarray(f32)):
        assert np.array_equal(sampler.evaluate(name, variant), want)
    single = sampler.evaluate(name, f32, dtype=np.float32)
    assert single.dtype == np.float32 and np.array_equal(single.astype(np.float64), want)
    with pytest.raises(ValueError, match="dtype"):
        sampler.evaluate(name, f32, dtype=np.int32)


def test_prepare_is_public_and_leaves_params_alone(ctx, sampler):
    params = {"origin": np.array([1e6, 2e6, 3e6]), "hash": 1}
    prep = sampler.prepare("simplex3", np.array([[1e6 + 0.5, 2e6 - 0.25, 3e6]]), params)
    assert "origin" in params and prep.split is not None and prep.params.hash == 1
    assert np.array_equal(prep.points, [[0.5, -0.25, 0.0]])     # local to the origin
    assert prep.program is sampler.program("simplex3", 1, origin=True)
    assert sampler.prepare("simplex3", np.zeros((1, 3)), {}).params.hash == DEFAULT_HASH


def test_time_end_to_end_reports_positive_rates(ctx, gl):
    sampler = NoiseSampler(gl.ctx)
    try:
        result = sampler.time_end_to_end("simplex3", np.zeros((CHUNK_WIDTH + 5, 3)), repeats=1)
        assert set(result) == {"seconds", "samples", "samples_per_s"}
        assert result["samples"] == CHUNK_WIDTH + 5 and result["samples_per_s"] > 0
    finally:
        sampler.release()
