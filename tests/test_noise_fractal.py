"""Turbulence (abs-sum) and fBm (signed) over the NoiseOctaves block, 3D and 4D.

Accuracy: max |GPU - twin| <= 2e-5 at |x| <= 1000 for the same float32 points. Each octave adds
at most w_i times the simplex error (~1e-6, see test_noise_simplex); the twin rounds every
octave coordinate p * f_i to float32 exactly as the GPU's ``precise`` product does, so even a
non-power-of-two lacunarity with 16 octaves (coordinates ~1e7) stays in tolerance (measured
<= 2.6e-6 with 16 unit weights).
"""

from __future__ import annotations

import numpy as np
import pytest

from noisefx.noise import reference
from noisefx.noise.params import octave_shifts
from noisefx.noise.ref_fractal import octave_sum
from noisefx.noise.ref_simplex import simplex3, simplex4

TOL = 2e-5
FRACTALS = {"turbulence3": 3, "turbulence4": 4, "fbm3": 3, "fbm4": 4}


def _points(n: int, dim: int, scale: float = 1000.0, seed: int = 1234) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform(-scale, scale, (n, dim)).astype(np.float32).astype(np.float64)


@pytest.mark.parametrize("backend", [1, 2, 3])
@pytest.mark.parametrize("name", list(FRACTALS))
def test_gpu_matches_twin_default_octaves(ctx, sampler, name, backend):
    pts = _points(100_000, FRACTALS[name])
    gpu = sampler.evaluate(name, pts, hash=backend, seed=3)
    assert np.abs(gpu - reference.evaluate(name, pts, hash=backend, seed=3)).max() <= TOL


@pytest.mark.parametrize("params", [
    {"lacunarity": 1.87},
    {"lacunarity": 2.0, "weights": [1.0] * 16},
    {"lacunarity": 2.13, "weights": [0.5**i for i in range(16)]},
    {"octaves": 3.4, "weights": [1.0, -0.7, 0.3, 0.2, 0.1]},
    {"octaves": 0.0},
    {"weights": [0.0] * 8},
], ids=["lac1.87", "16x1", "lac2.13-16oct", "frac-neg", "0oct", "zero-w"])
@pytest.mark.parametrize("name", ["turbulence4", "fbm3"])
def test_gpu_matches_twin_octave_settings(ctx, sampler, name, params):
    pts = _points(50_000, FRACTALS[name])
    gpu = sampler.evaluate(name, pts, hash=3, **params)
    twin = reference.evaluate(name, pts, hash=3, **params)
    assert np.all(np.isfinite(gpu))
    assert np.abs(gpu - twin).max() <= TOL


def test_single_octave_is_the_noise_or_its_magnitude():
    pts = _points(5000, 3)
    n = simplex3(pts, hash=3)
    assert np.array_equal(reference.evaluate("fbm3", pts, hash=3, weights=[1.0]), n)
    assert np.array_equal(reference.evaluate("turbulence3", pts, hash=3, weights=[1.0]),
                          np.abs(n))


def test_octave_sum_is_weighted_sum_of_scaled_noise():
    """fbm4 == sum_i w_i simplex4(q_i), q_i = 2^i p + shift_i rounded to float32 (the GPU's
    one rounded sum; 2^i p itself is exact)."""
    pts = _points(5000, 4, scale=100.0)
    w = [1.0, 0.5, 0.25, 0.125]
    shifts = octave_shifts(4).astype(np.float32)
    expect = sum(wi * simplex4((pts.astype(np.float32) * np.float32(2.0**i) + shifts[i])
                               .astype(np.float64), hash=3) for i, wi in enumerate(w))
    assert np.abs(reference.evaluate("fbm4", pts, hash=3, weights=w) - expect).max() <= 1e-12


@pytest.mark.parametrize("name", list(FRACTALS))
def test_continuous_in_the_octave_count(ctx, sampler, name):
    """Sweeping octaves 0..16 in steps of 0.02: each step changes the sum by at most
    0.02 * max |w| (the fading octave's weight times |noise| <= 1) plus float32 noise; in
    particular nothing jumps at integer counts."""
    pts = _points(200, FRACTALS[name], scale=50.0)
    weights = [1.0 / (i + 1) for i in range(16)]
    counts = np.round(np.arange(0.0, 16.0001, 0.02), 2)
    values = np.array([sampler.evaluate(name, pts, hash=2, weights=weights, octaves=c)
                       for c in counts])
    steps = np.abs(np.diff(values, axis=0)).max()
    assert steps <= 0.02 * max(weights) + 1e-5
    # twin: exactly linear in the count inside one octave
    twin = [reference.evaluate(name, pts, weights=weights, octaves=c) for c in (2.0, 2.5, 3.0)]
    assert np.abs(twin[1] - 0.5 * (twin[0] + twin[2])).max() <= 1e-7


@pytest.mark.parametrize("name", list(FRACTALS))
def test_bounds(ctx, sampler, name):
    """turbulence in [0, sum w], fbm in [-sum |w|, sum |w|] (|simplex| <= 1)."""
    pts = _points(100_000, FRACTALS[name], seed=8)
    v = sampler.evaluate(name, pts, hash=1)
    total = 1.0 + 0.5 + 0.25 + 0.125 + 0.0625
    assert np.abs(v).max() <= total
    if name.startswith("turbulence"):
        assert v.min() >= 0.0


@pytest.mark.parametrize("name", list(FRACTALS))
def test_extreme_inputs_and_counts(ctx, sampler, name):
    """0 and 16 octaves, zero weights, +-1e9, +-inf, 0: finite output (and 0 where it must)."""
    dim = FRACTALS[name]
    pts = np.array([np.full(dim, v) for v in (0.0, 1e9, -1e9, np.inf, -np.inf, 3e38, 0.25)])
    for params in ({"octaves": 0.0}, {"weights": [1.0] * 16}, {"weights": [0.0] * 16},
                   {"weights": [1.0] * 16, "lacunarity": 7.5}):
        gpu = sampler.evaluate(name, pts, hash=1, **params)
        assert np.all(np.isfinite(gpu))
        if params.get("octaves") == 0.0 or params.get("weights") == [0.0] * 16:
            assert np.all(gpu == 0.0)


def test_fractional_count_weights_last_octave():
    pts = _points(2000, 3)
    w = [1.0, 0.5, 0.25]
    a = octave_sum(pts, simplex3, weights=w, octaves=2.0)
    b = octave_sum(pts, simplex3, weights=w, octaves=2.3)
    q = ((pts * 4.0).astype(np.float32) + octave_shifts(3)[2].astype(np.float32))
    assert np.abs((b - a) - 0.3 * 0.25 * simplex3(q.astype(np.float64))).max() <= 1e-7


def test_invalid_octave_parameters():
    pts = np.zeros((1, 3))
    with pytest.raises(ValueError):
        reference.evaluate("fbm3", pts, weights=[1.0] * 17)
    with pytest.raises(ValueError):
        reference.evaluate("fbm3", pts, octaves=16.5)
    with pytest.raises(ValueError):
        reference.evaluate("fbm3", pts, lacunarity=0.0)
    with pytest.raises(TypeError):
        reference.evaluate("simplex3", pts, octaves=3)
