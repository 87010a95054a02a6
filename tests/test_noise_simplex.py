"""Simplex 2D/3D/4D, analytic gradients and curl noise: GPU vs float64 twin, bounds, properties.

Accuracy tolerance (every function x back-end): max |GPU - twin| <= 2e-5 over 1e5 seeded points
with |x| <= 1000, given the *same* float32 input points. The GPU splits each coordinate into an
exact integer and fraction and skews the integer part in 64-bit fixed point
(simplex_common.glsl), so its cell-local offsets carry ~2e-7 of rounding instead of
|x| * 2^-24 ~ 6e-5; times the Lipschitz constant (|grad| <= ~7) that is ~1e-6 for values and
~6e-6 for gradients / curl (measured on llvmpipe: <= 1.1e-6, 5.5e-6 and 9e-6). 2e-5 keeps a
margin for other drivers' transcendental-free but differently-fused float math.
"""

from __future__ import annotations

import numpy as np
import pytest

from noisefx.noise import ref_simplex, reference
from noisefx.noise.bounds import simplex_bound
from noisefx.noise.ref_curl import curl3
from noisefx.noise.ref_hash import GRAD2, GRAD3, GRAD4
from noisefx.noise.ref_simplex import SCALE, SKEW, UNSKEW, simplex_value_grad

TOL = 2e-5
BACKENDS = [1, 2, 3]
VALUES = {"simplex2": 2, "simplex3": 3, "simplex4": 4}
ALL = {**VALUES, "simplex3_grad": 3, "simplex4_grad": 4, "curl3": 3}


def _points(n: int, dim: int, scale: float = 1000.0, seed: int = 1234) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform(-scale, scale, (n, dim)).astype(np.float32).astype(np.float64)


def _unskew(skewed: np.ndarray) -> np.ndarray:
    n = skewed.shape[1]
    return skewed - UNSKEW[n] * skewed.sum(axis=1, keepdims=True)


def _boundary_pairs(dim: int, count: int, eps: float, seed: int = 1234):
    """Point pairs straddling every kind of simplex boundary: u_i = u_j and u_i = 0 (skewed)."""
    rng = np.random.default_rng(seed)
    lo, hi = [], []
    kinds = [(i, j) for i in range(dim) for j in range(i + 1, dim)] + [(i, None)
                                                                      for i in range(dim)]
    for i, j in kinds:
        s = rng.uniform(-20, 20, (count, dim))
        normal = np.zeros(dim)
        if j is None:
            s[:, i] = np.round(s[:, i])
            normal[i] = 1.0
        else:
            s[:, j] = np.floor(s[:, j]) + (s[:, i] - np.floor(s[:, i]))
            normal[i], normal[j] = 1.0, -1.0
        lo.append(_unskew(s - eps * normal))
        hi.append(_unskew(s + eps * normal))
    return np.concatenate(lo), np.concatenate(hi)


# -- GPU vs twin ----------------------------------------------------------------------------

@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("name", list(ALL))
def test_gpu_matches_twin(ctx, sampler, name, backend):
    """max abs error <= 2e-5 at |x| <= 1000 (reason: module docstring)."""
    pts = _points(100_000, ALL[name])
    gpu = sampler.evaluate(name, pts, hash=backend, seed=11)
    twin = reference.evaluate(name, pts, hash=backend, seed=11)
    assert np.abs(gpu - twin).max() <= TOL


@pytest.mark.parametrize("name", ["simplex3_grad", "simplex4_grad"])
def test_gpu_gradient_relative_error_and_finite_differences(ctx, sampler, name):
    """GPU gradient vs twin <= 1e-4 relative to the largest gradient, and vs central differences
    of the twin's *value* (h = 1e-5 in float64: truncation ~h^2 |f'''| ~ 1e-8)."""
    dim = ALL[name]
    pts = _points(20_000, dim, scale=100.0)
    gpu = sampler.evaluate(name, pts, hash=1)
    grad = gpu[:, 1:] if name == "simplex3_grad" else gpu
    value = getattr(ref_simplex, f"simplex{dim}")
    h = 1e-5
    fd = np.column_stack([(value(pts + h * e, hash=1) - value(pts - h * e, hash=1)) / (2 * h)
                          for e in np.eye(dim)])
    twin = reference.evaluate(name, pts, hash=1)
    twin = twin[:, 1:] if name == "simplex3_grad" else twin
    scale = np.abs(twin).max()
    assert np.abs(grad - twin).max() <= 1e-4 * scale
    assert np.abs(grad - fd).max() <= 1e-4 * scale
    assert np.abs(twin - fd).max() <= 1e-6 * scale   # the twin's own analytic gradient


def test_gpu_on_exact_boundaries_and_ties(ctx, sampler):
    """Points exactly on simplex boundaries (x = y = z, integer skewed coordinates): GPU and twin
    may break ties differently; continuity makes the values agree anyway."""
    rng = np.random.default_rng(1234)
    t = rng.uniform(-300, 300, 2000).astype(np.float32).astype(np.float64)
    for name, dim in VALUES.items():
        diag = np.repeat(t[:, None], dim, axis=1)
        ints = np.round(rng.uniform(-300, 300, (2000, dim)))
        for pts in (diag, ints, np.zeros((1, dim))):
            for backend in BACKENDS:
                gpu = sampler.evaluate(name, pts, hash=backend)
                assert np.abs(gpu - reference.evaluate(name, pts, hash=backend)).max() <= TOL


# -- bounds and range -----------------------------------------------------------------------

@pytest.mark.parametrize("dim,grads", [(2, GRAD2), (3, GRAD3), (4, GRAD4)])
def test_normalization_constant_matches_computed_bound(dim, grads):
    """SCALE = 1/B rounded down: recomputing B (another seed) gives 0.9999 <= SCALE*B <= 1."""
    bound, _ = simplex_bound(grads, samples=100_000, seed=7, rounds=200)
    assert 0.9999 <= SCALE[dim] * bound <= 1.0


@pytest.mark.parametrize("name", list(VALUES))
def test_range_bounded_used_and_centred(ctx, sampler, name):
    """1e6 GPU samples: |n| <= 1 (the bound), max |n| >= 0.85 (the range is used), mean ~ 0
    (|mean| <= 5e-3: ~12 standard errors of a std-0.5 field over 1e6 samples)."""
    pts = _points(1_000_000, VALUES[name], seed=99)
    v = sampler.evaluate(name, pts, hash=1)
    assert np.abs(v).max() <= 1.0
    assert np.abs(v).max() >= 0.85
    assert abs(v.mean()) <= 5e-3


# -- properties -----------------------------------------------------------------------------

def test_deterministic(ctx, sampler):
    pts = _points(50_000, 3)
    a = sampler.evaluate("simplex3", pts, hash=3, seed=5)
    b = sampler.evaluate("simplex3", pts, hash=3, seed=5)
    assert np.array_equal(a, b)


@pytest.mark.parametrize("backend", BACKENDS)
def test_seed_changes_the_field(ctx, sampler, backend):
    pts = _points(50_000, 3)
    a = sampler.evaluate("simplex3", pts, hash=backend, seed=0)
    b = sampler.evaluate("simplex3", pts, hash=backend, seed=1)
    assert np.mean(np.abs(a - b) > 1e-3) > 0.9
    assert abs(np.corrcoef(a, b)[0, 1]) < 0.05


@pytest.mark.parametrize("name", list(VALUES))
def test_backends_agree_statistically(ctx, sampler, name):
    """mean within 0.01, std within 3 %, max |n| within 0.05 across back-ends (2e5 samples)."""
    pts = _points(200_000, VALUES[name], seed=3)
    stats = []
    for backend in BACKENDS:
        v = sampler.evaluate(name, pts, hash=backend, seed=4)
        stats.append((v.mean(), v.std(), np.abs(v).max()))
    mean, std, peak = np.array(stats).T
    assert np.all(np.abs(mean) < 0.01)
    assert std.max() / std.min() < 1.03
    assert peak.max() - peak.min() < 0.05


@pytest.mark.parametrize("dim", [2, 3, 4])
def test_isotropy_of_derivative_variance(dim):
    """Variance of the directional derivative along axes and diagonals within 10 % (twin,
    2e5 points). 3D's worst ratio is ~1.083: Perlin's 4 padding gradients all have y != 0."""
    pts = _points(200_000, dim, scale=500.0)
    _, g = simplex_value_grad(pts, 0, 1, dim)
    dirs = [*np.eye(dim), np.ones(dim), np.r_[1.0, -1.0, np.zeros(dim - 2)]]
    if dim >= 3:
        dirs.append(np.r_[1.0, 1.0, -1.0, np.zeros(dim - 3)])
    var = [np.var(g @ (d / np.linalg.norm(d))) for d in dirs]
    assert max(var) / min(var) <= 1.10


@pytest.mark.parametrize("dim", [2, 3, 4])
def test_continuous_across_simplex_boundaries(dim, monkeypatch):
    """Pairs 2e-9 apart straddling every boundary type differ by <= 1e-7 (Lipschitz ~7 times
    the distance); with the old radius^2 0.6 the same test sees jumps > 1e-4."""
    lo, hi = _boundary_pairs(dim, 3000, 1e-9)
    for backend in BACKENDS:
        jump = np.abs(simplex_value_grad(lo, 0, backend, dim)[0]
                      - simplex_value_grad(hi, 0, backend, dim)[0])
        assert jump.max() <= 1e-7
    monkeypatch.setattr(ref_simplex, "RADIUS2", 0.6)
    jump = np.abs(simplex_value_grad(lo, 0, 1, dim)[0] - simplex_value_grad(hi, 0, 1, dim)[0])
    assert jump.max() > 1e-4


def test_gpu_continuous_across_boundaries(ctx, sampler):
    """GPU pairs 2e-4 apart (skewed) across boundaries near the origin: |jump| <= 2e-3
    (~7 * 2e-4 * sqrt(n) plus float32 noise), for every back-end."""
    for name, dim in VALUES.items():
        lo, hi = _boundary_pairs(dim, 2000, 1e-4)
        for backend in BACKENDS:
            a = sampler.evaluate(name, lo, hash=backend)
            b = sampler.evaluate(name, hi, hash=backend)
            assert np.abs(a - b).max() <= 2e-3


@pytest.mark.parametrize("name", list(ALL))
def test_extreme_inputs_are_finite(ctx, sampler, name):
    """+-1e9, +-3e38, +-inf, 0, exact ties: finite, no hang; clamped (+-2^28) like the twin."""
    dim = ALL[name]
    rows = [np.full(dim, v) for v in (0.0, 1e9, -1e9, 3e38, -3e38, np.inf, -np.inf, 0.5, -7.0)]
    rows.append(np.r_[1e9, np.full(dim - 1, 0.3)])
    rows.append(np.r_[-1e9, np.full(dim - 1, -0.2)])
    pts = np.array(rows)
    for backend in BACKENDS:
        gpu = sampler.evaluate(name, pts, hash=backend)
        assert np.all(np.isfinite(gpu))
        assert np.abs(gpu - reference.evaluate(name, pts, hash=backend)).max() <= TOL


# -- curl -----------------------------------------------------------------------------------

def test_curl_is_divergence_free_and_is_the_curl_of_the_potential():
    """Central differences (h = 1e-5, float64) of the twin: divergence <= 1e-6 of the field's
    derivative scale (truncation ~h^2 |v'''|); the curl equals the finite-difference curl of
    the three shifted simplex3 fields."""
    pts = _points(5000, 3, scale=50.0)
    h = 1e-5
    eye = np.eye(3)
    jac = np.stack([(curl3(pts + h * e, hash=1) - curl3(pts - h * e, hash=1)) / (2 * h)
                    for e in eye], axis=2)
    div = jac[:, 0, 0] + jac[:, 1, 1] + jac[:, 2, 2]
    assert np.abs(div).max() <= 1e-6 * np.abs(jac).max()
    psi = [lambda q: ref_simplex.simplex3(q, hash=1)]
    for shift in ((137, 59, -211), (-83, 191, 47)):
        psi.append(lambda q, s=shift: simplex_value_grad(q, 0, 1, 3, shift=s)[0])
    d = np.array([[(f(pts + h * e) - f(pts - h * e)) / (2 * h) for e in eye] for f in psi])
    fd_curl = np.column_stack([d[2, 1] - d[1, 2], d[0, 2] - d[2, 0], d[1, 0] - d[0, 1]])
    assert np.abs(curl3(pts, hash=1) - fd_curl).max() <= 1e-6 * np.abs(fd_curl).max()


def test_lattice_shift_equals_offset_point():
    """shift s on the lattice == evaluating at p + unskew(s) (what curl3 relies on)."""
    pts = _points(2000, 3, scale=10.0)
    s = np.array([137.0, 59.0, -211.0])
    moved = pts + (s - UNSKEW[3] * s.sum())
    shifted = simplex_value_grad(pts, 0, 3, 3, shift=(137, 59, -211))[0]
    assert np.abs(shifted - ref_simplex.simplex3(moved, hash=3)).max() <= 1e-9
    assert SKEW[3] == pytest.approx(1 / 3)
