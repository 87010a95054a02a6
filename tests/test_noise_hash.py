"""Hash back-ends: tables, twins (exact integers) and GPU == twin bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

from noisefx.noise import ref_hash
from noisefx.noise.permutation import PERLIN_2002, perm_texture_data, permutation
from noisefx.noise.ref_hash import gradient_block_bytes
from noisefx.noise.registry import NoiseFunction

HASHES = {2: ref_hash.hash2, 3: ref_hash.hash3, 4: ref_hash.hash4}


def _probe(dim: int) -> NoiseFunction:
    """GPU probe: noise_hashN(ivecN(floor(p))) as two exact 16-bit halves, plus the grad index."""
    c = f"ivec{dim}(floor(p))"
    call = (f"uint h = noise_hash{dim}({c}); "
            "r = vec4(float(h & 0xFFFFu), float(h >> 16u), 0.0, 0.0);")
    return NoiseFunction(f"_hash{dim}_probe", dim, 4, "lib/noise/hash.glsl", call,
                         lambda p, **k: p)


def _grad_probe(dim: int) -> NoiseFunction:
    pad = {2: "0.0, 0.0", 3: "0.0", 4: ""}[dim]
    sep = ", " if pad else ""
    call = f"r = vec4(noise_grad{dim}(uint(p.x)){sep}{pad});"
    return NoiseFunction(f"_grad{dim}_probe", dim, 4, "lib/noise/hash.glsl", call,
                         lambda p, **k: p)


def test_perlin_table_is_a_permutation_and_seed_0_selects_it():
    assert sorted(PERLIN_2002.tolist()) == list(range(256))
    assert PERLIN_2002[:4].tolist() == [151, 160, 137, 91]
    assert permutation(0) is PERLIN_2002


def test_seeded_permutations_are_deterministic_and_differ():
    a, b = permutation(1), permutation(2)
    assert sorted(a.tolist()) == list(range(256))
    assert np.array_equal(a, permutation(1))
    assert not np.array_equal(a, b) and not np.array_equal(a, PERLIN_2002)
    with pytest.raises(ValueError):
        permutation(-1)


def test_perm_texture_layout():
    p = permutation(5)
    tex = perm_texture_data(5)
    assert tex.shape == (257, 256) and tex.dtype == np.uint8
    assert np.array_equal(tex[256], p)
    for x, y in [(0, 0), (17, 200), (255, 255), (128, 3)]:
        assert tex[y, x] == p[(p[x] + y) & 255]


def test_backend1_reproduces_perlins_nested_lookup():
    """h3 = p[p[p[X]+Y]+Z] with Perlin's doubled table; h4 adds one more level."""
    rng = np.random.default_rng(1234)
    c = rng.integers(0, 256, (2000, 4))
    p = np.concatenate([PERLIN_2002, PERLIN_2002])
    expect3 = p[p[p[c[:, 0]] + c[:, 1]] + c[:, 2]]
    expect4 = p[p[p[p[c[:, 0]] + c[:, 1]] + c[:, 2]] + c[:, 3]]
    assert np.array_equal(ref_hash.hash3(c[:, :3], 0, 1), expect3)
    assert np.array_equal(ref_hash.hash4(c, 0, 1), expect4)
    assert np.array_equal(ref_hash.hash2(c[:, :2], 0, 1), p[p[c[:, 0]] + c[:, 1]])


def test_grad3_is_perlins_2002_selection():
    def perlin_grad(h, x, y, z):
        u = x if h < 8 else y
        v = y if h < 4 else (x if h in (12, 14) else z)
        return (u if h & 1 == 0 else -u) + (v if h & 2 == 0 else -v)
    x, y, z = 0.3, -0.7, 0.45
    for h in range(16):
        assert ref_hash.GRAD3[h] @ (x, y, z) == pytest.approx(perlin_grad(h, x, y, z))


def test_gradient_sets():
    assert np.allclose(np.linalg.norm(ref_hash.GRAD2, axis=1), 1.0, atol=1e-7)
    g4 = ref_hash.GRAD4
    assert len({tuple(v) for v in g4}) == 32
    assert np.all((g4 == 0).sum(axis=1) == 1) and np.all(np.abs(g4).sum(axis=1) == 3)
    assert len({tuple(v) for v in ref_hash.GRAD3[:12]}) == 12
    block = np.frombuffer(gradient_block_bytes(), dtype=np.float32).reshape(48, 4)
    assert np.array_equal(block[:16, :3], ref_hash.GRAD3) and np.all(block[:16, 3] == 0)
    assert np.array_equal(block[16:], g4)


def test_permute289_is_a_permutation():
    assert sorted(ref_hash.permute289(np.arange(289)).tolist()) == list(range(289))


@pytest.mark.parametrize("backend,period", [(1, 256), (2, 289)])
def test_periods_per_axis(backend, period):
    rng = np.random.default_rng(1234)
    for dim, fn in HASHES.items():
        c = rng.integers(-5000, 5000, (500, dim))
        for axis in range(dim):
            shifted = c.copy()
            shifted[:, axis] -= 3 * period
            assert np.array_equal(fn(c, 9, backend), fn(shifted, 9, backend))


def test_pcg_matches_scalar_reference():
    """numpy uint32 wrap-around == a plain-int transcription of pcg3d/pcg4d."""
    m = 0xFFFFFFFF

    def pcg3(v):
        v = [(x * 1664525 + 1013904223) & m for x in v]
        for shift in (True, False):
            v[0] = (v[0] + v[1] * v[2]) & m
            v[1] = (v[1] + v[2] * v[0]) & m
            v[2] = (v[2] + v[0] * v[1]) & m
            if shift:
                v = [x ^ (x >> 16) for x in v]
        return v
    rows = [(0, 0, 0), (1, 2, 3), (m, 7, 123456789)]
    assert ref_hash.pcg3d(np.array(rows, dtype=np.uint32)).tolist() == [pcg3(list(r)) for r in rows]
    # negatives wrap mod 2^32
    neg = ref_hash.hash3(np.array([[-1, -2, -3]]), 0, 3)
    assert neg[0] == pcg3([m, m - 1, m - 2])[0]


@pytest.mark.parametrize("backend", [1, 2, 3])
def test_different_seeds_give_different_hashes(backend):
    c = np.random.default_rng(1234).integers(-1000, 1000, (4000, 3))
    a, b = ref_hash.hash3(c, 0, backend), ref_hash.hash3(c, 1, backend)
    assert np.mean(a != b) > 0.9


@pytest.mark.parametrize("backend", [1, 2, 3])
def test_gradient_index_is_uniform(backend):
    """chi^2 of h & 15 over 64^3 lattice points; 15 dof, 99.9 % quantile 37.7 (back-end 2 adds
    its known 1/289 bias on index 0, ~4 at this sample size)."""
    g = np.stack(np.meshgrid(*[np.arange(-32, 32)] * 3, indexing="ij"), -1).reshape(-1, 3)
    counts = np.bincount(ref_hash.hash3(g, 3, backend) & 15, minlength=16)
    expected = len(g) / 16
    assert ((counts - expected) ** 2 / expected).sum() < 45.0


@pytest.mark.parametrize("backend", [1, 2, 3])
@pytest.mark.parametrize("dim", [2, 3, 4])
def test_gpu_hash_equals_twin(ctx, sampler, dim, backend):
    """Exact equality: hashes are integers, including negative and large coordinates."""
    rng = np.random.default_rng(1234)
    c = rng.integers(-(2**20), 2**20, (20000, dim))
    c[:50] = rng.integers(-3, 3, (50, dim))
    got = sampler.evaluate(_probe(dim), c.astype(np.float64) + 0.5, hash=backend, seed=77)
    h = got[:, 0].astype(np.int64) + (got[:, 1].astype(np.int64) << 16)
    assert np.array_equal(h, HASHES[dim](c, 77, backend))


@pytest.mark.parametrize("backend", [1, 2, 3])
def test_gpu_gradient_pickers_equal_tables(ctx, sampler, backend):
    h = np.arange(64, dtype=np.float64)[:, None] + 0.25
    for dim, table in ((2, ref_hash.GRAD2), (3, ref_hash.GRAD3), (4, ref_hash.GRAD4)):
        pts = np.repeat(h, dim, axis=1)
        got = sampler.evaluate(_grad_probe(dim), pts, hash=backend)
        expect = table[np.arange(64) % len(table)]
        assert np.array_equal(got[:, :dim], expect)


@pytest.mark.parametrize("backend", [1, 2, 3])
def test_gpu_grad3_dot_equals_the_table_dot(ctx, sampler, backend):
    """noise_grad3_dot(h, x) == GRAD3[h & 15] . x bit for bit: the computed pick-two-and-flip
    (back-ends 2, 3) adds the same two float32 terms as the dot (the zero term adds exactly 0);
    h up to 2^20 checks that only bits 0-3 pick the gradient."""
    probe = NoiseFunction("_grad3_dot_probe", 4, 1, "lib/noise/hash.glsl",
                          "noise_grad3_dot(uint(p.x), p.yzw)", lambda p, **k: p)
    rng = np.random.default_rng(1234)
    h = np.concatenate([np.arange(256), rng.integers(256, 2**20, 3840)])
    x = rng.uniform(-3.0, 3.0, (len(h), 3)).astype(np.float32)
    got = sampler.evaluate(probe, np.column_stack([h + 0.25, x]), hash=backend)
    terms = ref_hash.GRAD3[h & 15].astype(np.float32) * x   # exact: components are 0 or +-1
    expect = terms.sum(axis=1, dtype=np.float32)           # one of the three terms is 0
    assert np.array_equal(got, expect.astype(np.float64))
