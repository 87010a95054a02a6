"""Derivative-damped fBm (fbm2_damped, fbm2_damped_grad, noise_octaves2_damped[_grad]).

``sum_i w_i n_i / (1 + k |d_i|^2)``, ``d_i`` the plain fBm's gradient summed so far (Quilez),
k = 1/8. Its
exact gradient carries the octaves' Hessians times ``w_i f_i^2`` (the derivative of the
damping), so the GPU's float32 gradient error scales with ``sum_i |w_i| fade_i f_i^2``, not
``f_i`` as for fbm2_grad. One octave's float32 Hessian is a sum of terms up to ~400 in size
(99.2 x 48 t^2 (g . x) x x^T) that cancel to |H| <= ~56: ~``HESS_TOL`` = 1e-4 of error, so
``grad_tol = HESS_TOL * sum_i |w_i| fade_i f_i^2`` (3.1e-3 with the default weights; measured
with k = 1/8, hash 3, 5e4 points: <= 8.5e-5 at |x| <= 1000 and <= 10, 7.6e-5 for 2.5 octaves
(tol 5e-4), 1.8e-4 with lacunarity 2.13, 3.4 octaves (tol 1.7e-3); |gradient| up to ~45).
Values: TOL = 2e-5 (measured <= 2e-6).

Far origins: the GPU rounds each octave coordinate local * f_i + frac_i (|.| <= ~93 at f = 16)
to float32, and the damped gradient's own derivative carries w_i f_i^3 times the octaves' third
derivatives: ``FAR_GRAD_TOL`` = 1e-2 (measured <= 1.5e-3 with k = 1/8, 6.4e-3 with k = 1;
fbm2_grad's is 1e-3).
"""

from __future__ import annotations

from functools import partial

import numpy as np
import pytest

from noisefx.noise import reference
from noisefx.noise.origin import octave_frequencies
from noisefx.noise.params import MAX_OCTAVES, normalize
from noisefx.noise.ref_fractal import FRACTAL_PARAMS, damped_sum, noise_octaves2_damped
from noisefx.noise.registry import NoiseFunction, get

TOL = 2e-5
HESS_TOL = 1e-4
FAR_GRAD_TOL = 1e-2
LANDSCAPE = {"weights": [1.0, 0.5, 0.25, 0.14, 0.07, 0.035, 0.02, 0.01, 0.005, 0.0025, 0.0012]}
INCLUDE = "lib/noise/fractal2d.glsl"


def _points(n: int, scale: float = 1000.0, seed: int = 1234) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform(-scale, scale, (n, 2)).astype(np.float32).astype(np.float64)


def _grad_tol(params: dict, count: float = MAX_OCTAVES) -> float:
    """HESS_TOL * sum_i |w_i| fade_i f_i^2 (module docstring)."""
    p = normalize(get("fbm2_damped_grad"), params)
    c = min(np.float32(count), np.float32(p.octaves))
    freqs = octave_frequencies(p.lacunarity, MAX_OCTAVES)
    fades = np.clip(c - np.arange(MAX_OCTAVES, dtype=np.float32), 0.0, 1.0)
    return HESS_TOL * float(np.sum(np.abs(p.weights) * fades * freqs ** 2))


def _check(gpu: np.ndarray, twin: np.ndarray, params: dict, count: float = MAX_OCTAVES) -> None:
    assert np.all(np.isfinite(gpu))
    if gpu.ndim == 1:
        assert np.abs(gpu - twin).max() <= TOL
        return
    assert np.abs(gpu[:, 0] - twin[:, 0]).max() <= TOL
    assert np.abs(gpu[:, 1:] - twin[:, 1:]).max() <= _grad_tol(params, count)


def _lod(count: float, grad: bool) -> NoiseFunction:
    """An unregistered entry calling noise_octaves2_damped[_grad](p, count) (GLSL text)."""
    call = f"noise_octaves2_damped{'_grad' if grad else ''}(p, {count})"
    twin = partial(noise_octaves2_damped, count=count, gradient=grad)
    return NoiseFunction(f"lod[{call}]", 2, 3 if grad else 1, INCLUDE, call, twin,
                         FRACTAL_PARAMS)


@pytest.mark.parametrize("backend", [1, 2, 3])
@pytest.mark.parametrize("name", ["fbm2_damped", "fbm2_damped_grad"])
def test_gpu_matches_twin(ctx, sampler, name, backend):
    pts = _points(50_000)
    gpu = sampler.evaluate(name, pts, hash=backend, seed=5)
    _check(gpu, reference.evaluate(name, pts, hash=backend, seed=5), {})


@pytest.mark.parametrize("params", [LANDSCAPE, {"lacunarity": 2.13, "octaves": 3.4,
                                                "weights": [1.0, -0.6, 0.3, 0.2, 0.1]}],
                         ids=["landscape", "frac-lac"])
def test_gpu_matches_twin_octave_settings(ctx, sampler, params):
    pts = _points(30_000, scale=100.0)
    for name in ("fbm2_damped", "fbm2_damped_grad"):
        gpu = sampler.evaluate(name, pts, hash=3, **params)
        _check(gpu, reference.evaluate(name, pts, hash=3, **params), params)


@pytest.mark.parametrize("grad", [False, True])
@pytest.mark.parametrize("count", [0.0, 2.5, 3.75, 9.5])
def test_lod_count(ctx, sampler, count, grad):
    """noise_octaves2_damped[_grad](p, count): min(count, the block's 5) octaves, the twin's;
    the value carried bit for bit by the _grad variant's twin."""
    fn = _lod(count, grad)
    pts = _points(20_000, seed=7)
    gpu = sampler.evaluate(fn, pts, hash=2)
    twin = fn.twin(pts, hash=2)
    _check(gpu, twin, {}, count)
    if count == 0.0:
        assert np.all(gpu == 0.0)
    if grad:
        assert np.array_equal(twin[:, 0], noise_octaves2_damped(pts, count, hash=2))


def test_the_gradient_is_the_derivative_of_the_value():
    """Central differences (h = 1e-7) of the twin with float64 octave coordinates, 6 of the
    landscape's octaves (truncation ~h^2 f^3 |third derivative| stays below 1e-6 of the scale
    for f <= 32): the analytic gradient (the damping's derivative included) to 1e-6 of its
    scale."""
    pts = _points(20_000, scale=20.0)
    exact = {"octave_point": lambda q, f: q * f, "weights": LANDSCAPE["weights"][:6]}
    h = 1e-7
    fd = np.column_stack([(damped_sum(pts + h * e, **exact) - damped_sum(pts - h * e, **exact))
                          / (2 * h) for e in np.eye(2)])
    analytic = damped_sum(pts, gradient=True, **exact)
    assert np.abs(analytic[:, 1:] - fd).max() <= 1e-6 * np.abs(analytic[:, 1:]).max()
    # without the damping's derivative (the 2 n s^2 J d term) it would be far off
    plain = reference.evaluate("fbm2_grad", pts, weights=exact["weights"])
    assert np.abs(plain[:, 1:] - fd).max() > 0.5


def test_the_slope_so_far_damps_the_high_octaves_in_valleys():
    """Where the plain sum of the first 3 octaves is low (a valley, its lowest quarter) and
    steep (|gradient| above its median), octaves 4 to 11 add far less to the damped fBm than
    to plain fBm (RMS < 0.5x); and everywhere each damped octave adds at most as much as the
    plain one (the damping factor is <= 1)."""
    pts = _points(40_000, scale=50.0, seed=3)
    low = reference.evaluate("fbm2_grad", pts, octaves=3.0, **LANDSCAPE)
    valley = ((low[:, 0] < np.percentile(low[:, 0], 25))
              & (np.hypot(low[:, 1], low[:, 2]) > np.median(np.hypot(low[:, 1], low[:, 2]))))
    assert valley.sum() > 2000
    high = {}
    for name in ("fbm2", "fbm2_damped"):
        high[name] = (reference.evaluate(name, pts, **LANDSCAPE)
                      - reference.evaluate(name, pts, octaves=3.0, **LANDSCAPE))[valley]
    rms = {name: float(np.sqrt(np.mean(v ** 2))) for name, v in high.items()}
    assert rms["fbm2_damped"] < 0.5 * rms["fbm2"], rms
    for i in range(11):
        one = [0.0] * i + [LANDSCAPE["weights"][i]]
        damped_i = (reference.evaluate("fbm2_damped", pts, weights=LANDSCAPE["weights"],
                                       octaves=i + 1.0)
                    - reference.evaluate("fbm2_damped", pts, weights=LANDSCAPE["weights"],
                                         octaves=float(i)))
        plain_i = reference.evaluate("fbm2", pts, weights=one)
        assert np.all(np.abs(damped_i) <= np.abs(plain_i) + 1e-12)


def test_bounds_and_extreme_inputs(ctx, sampler):
    """|sum| <= sum |w| (the damping is <= 1); +-1e9, inf, 0: finite; 0 octaves: 0."""
    pts = _points(50_000, seed=8)
    v = sampler.evaluate("fbm2_damped", pts, hash=1)
    assert np.abs(v).max() <= 1.0 + 0.5 + 0.25 + 0.125 + 0.0625
    odd = np.array([[0.0, 0.0], [1e9, -1e9], [np.inf, -np.inf], [3e38, 0.25]])
    for name in ("fbm2_damped", "fbm2_damped_grad"):
        assert np.all(np.isfinite(sampler.evaluate(name, odd, hash=1)))
        assert np.all(sampler.evaluate(name, odd, hash=1, octaves=0.0) == 0.0)


def test_one_octave_is_simplex2_damped_by_its_own_slope():
    pts = _points(5000, scale=10.0)
    n = reference.evaluate("simplex2_grad", pts, hash=3)
    one = reference.evaluate("fbm2_damped", pts, hash=3, weights=[1.0])
    damping = 1.0 + 0.125 * (n[:, 1] ** 2 + n[:, 2] ** 2)
    assert np.allclose(one, n[:, 0] / damping, rtol=1e-12, atol=0)


@pytest.mark.parametrize("backend", [1, 2, 3])
@pytest.mark.parametrize("name", ["fbm2_damped", "fbm2_damped_grad"])
def test_far_origin_matches_float64(ctx, sampler, name, backend):
    """Clusters (+-4 lattice units) at |x| ~ 1e5 .. 1e7 through origin= (the per-octave split
    with the octaves' shifts): within TOL (values) and FAR_GRAD_TOL (gradients) of the twin
    with float64 octave coordinates at the float64 points; the naive float32 path is off by
    > 0.01 there."""
    rng = np.random.default_rng(77 + backend)
    for magnitude in (1e5, 1e6, 1e7):
        centre = rng.choice([-1.0, 1.0], 2) * magnitude * rng.uniform(0.5, 1.0, 2)
        pts = centre + rng.uniform(-4.0, 4.0, (20_000, 2))
        ref = damped_sum(pts, hash=backend, octave_point=lambda q, f: q * f,
                         gradient=name.endswith("_grad"))
        safe = sampler.evaluate(name, pts, hash=backend, origin=centre)
        if safe.ndim == 1:
            assert np.abs(safe - ref).max() <= TOL
        else:
            assert np.abs(safe[:, 0] - ref[:, 0]).max() <= TOL
            assert np.abs(safe[:, 1:] - ref[:, 1:]).max() <= FAR_GRAD_TOL
        naive = sampler.evaluate(name, pts, hash=backend)
        assert np.abs(naive - ref).max() > 0.01
