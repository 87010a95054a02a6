"""2D gradient noise and 2D fractal sums (fractal2d.glsl): GPU vs float64 twin, gradients, LOD.

Accuracy, same float32 points, |x| <= 1000 (module constants):

* values (simplex2, fbm2, turbulence2 and the .x of every _grad): ``TOL`` = 2e-5 as in
  test_noise_simplex / test_noise_fractal: simplex2 is within ~1.1e-6 of its twin (measured) and
  a sum adds at most sum |w_i| <= 2 of those (measured <= 1.2e-6 with the default weights);
* gradients: octave i contributes ``w_i fade_i f_i grad simplex2(p f_i)``, so its error is
  ``|w_i| fade_i f_i`` times simplex2_grad's (measured <= 6.6e-6, budget ``TOL``):
  ``grad_tol = TOL * sum_i |w_i| fade_i f_i`` (1e-4 with the default weights, where
  ``w_i f_i = 1``; measured <= 1.2e-5). With 16 octaves this is a relative bound: f_15 = 2^15;
* turbulence gradients use sign(n_i): where an octave's |n_i| is below the GPU-vs-twin error
  the two may take opposite signs (an O(|w_i f_i grad n_i|) difference, the kink of |n|), so
  points with some active octave's |n_i| < ``KINK`` = 1e-4 (5x the value tolerance) are left
  out of the gradient comparison (their values are still compared): ~0.1 % of the points for
  5 octaves, but 8-13 % for 16 octaves at |x| ~ 1000: there p * f_i (f_i >~ 2^12) is a float32
  integer, and at integer points 2D simplex noise lies on a lattice edge (u.x == u.y), where
  only the edge's two corners contribute, so it is exactly 0 with probability ~(2/16)^2 per
  octave (a float32 limit of many octaves at large |p|; the far-origin path avoids it).

Far origins (``origin=``, clusters within +-4 lattice units of a centre at 1e5 .. 1e7): the
reference is the fractal twin with unrounded float64 octave coordinates at the float64 points.
The GPU rounds the local point (|local| <= 5.7) and each octave coordinate local * f_i + frac_i
(|q| <= ~5.7 f_i + 1) to float32: ~2^-24 |q| each, times |grad n| <= 7.1 for values (the sum
over octaves: ~1e-5, measured <= 6.6e-6; ``TOL``) and times |hessian n| <= ~56 and w_i f_i for
gradients (~3e-4 per octave near f = 16; ``FAR_GRAD_TOL`` = 1e-3, measured <= 3.2e-4).
"""

from __future__ import annotations

from functools import partial

import numpy as np
import pytest

from noisefx.noise import reference
from noisefx.noise.grid import GridSampler
from noisefx.noise.image import ImageRequest, render_noise
from noisefx.noise.origin import octave_frequencies
from noisefx.noise.params import MAX_OCTAVES, NoiseParams, normalize, octave_shifts
from noisefx.noise.ref_fractal import FRACTAL_PARAMS, noise_octaves2, octave_sum
from noisefx.noise.ref_simplex import simplex2, simplex2_grad
from noisefx.noise.registry import NoiseFunction, get
from noisefx.noise.sampler import NoiseSampler

TOL = 2e-5
KINK = 1e-4
FAR_GRAD_TOL = 1e-3
BACKENDS = [1, 2, 3]
VALUES = ["fbm2", "turbulence2"]
GRADS = ["simplex2_grad", "fbm2_grad", "turbulence2_grad"]
VALUE_OF = {"simplex2_grad": "simplex2", "fbm2_grad": "fbm2", "turbulence2_grad": "turbulence2"}
INCLUDE = "lib/noise/fractal2d.glsl"


def _points(n: int, scale: float = 1000.0, seed: int = 1234) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform(-scale, scale, (n, 2)).astype(np.float32).astype(np.float64)


def _params(name: str, params: dict) -> NoiseParams:
    return normalize(get(name), {k: v for k, v in params.items() if k != "origin"})


def _active(p: NoiseParams, count: float = MAX_OCTAVES) -> list[tuple[float, float]]:
    """(frequency, weight * fade) of the octaves the sum evaluates (float32 as on the GPU)."""
    c = min(np.float32(count), np.float32(p.octaves))
    freqs = octave_frequencies(p.lacunarity, MAX_OCTAVES)
    return [(float(freqs[i]), p.weights[i] * float(np.clip(c - np.float32(i), 0.0, 1.0)))
            for i in range(MAX_OCTAVES) if np.float32(i) < c]


def _grad_tol(name: str, params: dict, count: float = MAX_OCTAVES) -> float:
    """TOL times sum_i |w_i| fade_i f_i (see the module docstring); TOL for simplex2_grad."""
    if "octaves" not in get(name).params:
        return TOL
    return TOL * sum(abs(w) * f for f, w in _active(_params(name, params), count))


def _kink_free(pts: np.ndarray, name: str, params: dict, float64: bool = False,
               count: float = MAX_OCTAVES) -> np.ndarray:
    """Mask: every octave that counts has |simplex2(q_i)| >= KINK (only turbulence needs it)."""
    ok = np.ones(len(pts), dtype=bool)
    if not name.startswith("turbulence"):
        return ok
    p = _params(name, params)
    for (f, w), shift in zip(_active(p, count), octave_shifts(2), strict=False):
        if w == 0.0:
            continue
        q = (pts * f + shift if float64 else
             ((pts * f).astype(np.float32) + shift.astype(np.float32)).astype(np.float64))
        ok &= np.abs(simplex2(q, seed=p.seed, hash=p.hash)) >= KINK
    return ok


def _float64_reference(name: str, pts: np.ndarray, **params) -> np.ndarray:
    """The function at float64 points with float64 octave coordinates p * f_i (no rounding)."""
    fn = get(name)
    if "octaves" not in fn.params:
        return reference.evaluate(name, pts, **params)
    p = _params(name, params)
    grad = fn.out == 3
    return octave_sum(pts, simplex2_grad if grad else simplex2, seed=p.seed, hash=p.hash,
                      weights=p.weights, lacunarity=p.lacunarity, octaves=p.octaves,
                      absolute=name.startswith("turbulence"), gradient=grad,
                      octave_point=lambda q, f: q * f)


def _check(name: str, gpu: np.ndarray, twin: np.ndarray, pts: np.ndarray, params: dict,
           grad_tol: float | None = None, float64: bool = False) -> None:
    """Values within TOL everywhere; gradients within their tolerance away from kinks."""
    assert np.all(np.isfinite(gpu))
    if gpu.ndim == 1:
        assert np.abs(gpu - twin).max() <= TOL
        return
    assert np.abs(gpu[:, 0] - twin[:, 0]).max() <= TOL
    ok = _kink_free(pts, name, params, float64)
    assert ok.mean() >= 0.8
    tol = _grad_tol(name, params) if grad_tol is None else grad_tol
    assert np.abs(gpu[ok, 1:] - twin[ok, 1:]).max() <= tol


def _lod(count: str, grad: bool = False, absolute: bool = False) -> NoiseFunction:
    """An unregistered entry calling noise_octaves2[_grad](p, count, absolute) (GLSL text)."""
    call = f"noise_octaves2{'_grad' if grad else ''}(p, {count}, {str(absolute).lower()})"
    try:
        twin = partial(noise_octaves2, count=float(count), absolute=absolute, gradient=grad)
    except ValueError:   # a per-point count: the test evaluates the twin per count itself
        def twin(points: np.ndarray, **params: object) -> np.ndarray:
            raise NotImplementedError(call)
    return NoiseFunction(f"lod[{call}]", 2, 3 if grad else 1, INCLUDE, call, twin,
                         FRACTAL_PARAMS)


# -- GPU vs twin ----------------------------------------------------------------------------

@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("name", VALUES + GRADS)
def test_gpu_matches_twin(ctx, sampler, name, backend):
    """Default weights, |x| <= 1000: values <= TOL, gradients <= grad_tol (module docstring)."""
    pts = _points(100_000)
    gpu = sampler.evaluate(name, pts, hash=backend, seed=11)
    twin = reference.evaluate(name, pts, hash=backend, seed=11)
    _check(name, gpu, twin, pts, {"hash": backend, "seed": 11})


@pytest.mark.parametrize("backend", BACKENDS)
def test_gradient_variants_carry_the_value_bit_for_bit(ctx, sampler, backend):
    """simplex2_grad(p).x == simplex2(p), fbm2_grad(p).x == fbm2(p), ... (same float32 math;
    a landscape may take the height from either)."""
    pts = _points(50_000, seed=5)
    for name, value in VALUE_OF.items():
        for params in ({}, {"octaves": 3.4, "lacunarity": 1.93}):
            params = params if name != "simplex2_grad" else {}
            a = sampler.evaluate(name, pts, hash=backend, **params)[:, 0]
            b = sampler.evaluate(value, pts, hash=backend, **params)
            assert np.array_equal(a, b)


@pytest.mark.parametrize("params", [
    {"lacunarity": 1.87},
    {"lacunarity": 2.0, "weights": [1.0] * 16},
    {"lacunarity": 2.13, "weights": [0.5**i for i in range(16)]},
    {"octaves": 3.4, "weights": [1.0, -0.7, 0.3, 0.2, 0.1]},
    {"octaves": 0.6},
    {"octaves": 0.0},
    {"weights": [0.0] * 8},
], ids=["lac1.87", "16x1", "lac2.13-16oct", "frac-neg", "frac0.6", "0oct", "zero-w"])
@pytest.mark.parametrize("name", ["fbm2", "turbulence2", "fbm2_grad", "turbulence2_grad"])
def test_gpu_matches_twin_octave_settings(ctx, sampler, name, params):
    """Fractional counts, negative weights, 16 octaves (coordinates ~3e7 at lacunarity 2: the
    twin rounds them to float32 as the GPU does), other lacunarities."""
    pts = _points(50_000)
    gpu = sampler.evaluate(name, pts, hash=3, **params)
    twin = reference.evaluate(name, pts, hash=3, **params)
    _check(name, gpu, twin, pts, {"hash": 3, **params})
    if params.get("octaves") == 0.0 or params.get("weights") == [0.0] * 8:
        assert np.all(gpu == 0.0)


def test_twin_structure():
    """fbm2 == sum_i w_i simplex2(q_i), q_i = 2^i p + shift_i rounded to float32 (the GPU's
    one rounded sum; 2^i p itself is exact); one octave is the noise / its magnitude; the
    fractional last octave adds fract * w * its noise."""
    pts = _points(5000, scale=100.0)
    w = [1.0, 0.5, 0.25, 0.125]
    shifts = octave_shifts(2).astype(np.float32)
    q = [(pts.astype(np.float32) * np.float32(2.0**i) + shifts[i]).astype(np.float64)
         for i in range(4)]
    expect = sum(wi * simplex2_grad(q[i], hash=3) * np.r_[1.0, 2.0**i, 2.0**i]
                 for i, wi in enumerate(w))
    assert np.abs(reference.evaluate("fbm2_grad", pts, hash=3, weights=w) - expect).max() <= 1e-11
    n = simplex2_grad(pts, hash=2)
    one = reference.evaluate("turbulence2_grad", pts, hash=2, weights=[1.0])
    assert np.array_equal(one, n * np.sign(n[:, :1]))
    assert np.array_equal(reference.evaluate("fbm2", pts, hash=2, weights=[1.0]), n[:, 0])
    a = reference.evaluate("fbm2", pts, weights=w, octaves=2.0)
    b = reference.evaluate("fbm2", pts, weights=w, octaves=2.3)
    assert np.abs((b - a) - 0.3 * 0.25 * simplex2(q[2])).max() <= 1e-7


# -- level-of-detail count ------------------------------------------------------------------

@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("grad,absolute", [(False, False), (False, True), (True, False),
                                           (True, True)])
@pytest.mark.parametrize("count", ["2.5", "0.25", "1.0", "3.75", "0.0"])
def test_lod_count_below_the_block_count(ctx, sampler, count, grad, absolute, backend):
    """noise_octaves2[_grad](p, count, abs) with count < u_noise_octaves (5) equals the twin
    with octaves=count, and the GPU fbm2/turbulence2[_grad] with octaves=count bit for bit."""
    fn = _lod(count, grad, absolute)
    pts = _points(40_000, seed=7)
    gpu = sampler.evaluate(fn, pts, hash=backend, seed=2)
    family = ("turbulence2" if absolute else "fbm2") + ("_grad" if grad else "")
    twin = reference.evaluate(family, pts, hash=backend, seed=2, octaves=float(count))
    assert np.array_equal(twin, fn.twin(pts, hash=backend, seed=2))
    params = {"hash": backend, "seed": 2, "octaves": float(count)}
    _check(family, gpu, twin, pts, params)
    same = sampler.evaluate(family, pts, hash=backend, seed=2, octaves=float(count))
    assert np.array_equal(gpu, same)
    if count == "0.0":
        assert np.all(gpu == 0.0)


@pytest.mark.parametrize("grad", [False, True])
def test_lod_count_above_the_block_count_is_capped(ctx, sampler, grad):
    """count 9.5 with u_noise_octaves 3.4: the block's count wins (min)."""
    fn = _lod("9.5", grad)
    pts = _points(20_000, seed=8)
    params = {"hash": 2, "octaves": 3.4, "weights": [1.0, 0.6, 0.3, 0.2, 0.1, 0.05]}
    gpu = sampler.evaluate(fn, pts, **params)
    twin = reference.evaluate("fbm2_grad" if grad else "fbm2", pts, **params)
    _check("fbm2_grad" if grad else "fbm2", gpu, twin, pts, params)


@pytest.mark.parametrize("grad", [False, True])
def test_lod_count_varying_per_point(ctx, sampler, grad):
    """A per-point count (as a landscape's per-vertex LOD: neighbouring points stop their loops
    at different octaves): count = 0.25 * floor(p.y) in [-1, 8.75] against the twin evaluated
    per count (negative counts give 0)."""
    fn = _lod("0.25 * floor(p.y)", grad)
    rng = np.random.default_rng(9)
    pts = np.column_stack([rng.uniform(-50, 50, 60_000), rng.uniform(-4, 36, 60_000)])
    pts = pts.astype(np.float32).astype(np.float64)
    params = {"hash": 3, "weights": [0.9**i for i in range(12)]}
    gpu = sampler.evaluate(fn, pts, **params)
    floors = np.floor(pts[:, 1])
    for k in np.unique(floors):
        rows = floors == k
        count = 0.25 * k
        twin = noise_octaves2(pts[rows], count, gradient=grad, **params)
        if count <= 0.0:
            assert np.all(gpu[rows] == 0.0)
            continue
        if not grad:
            assert np.abs(gpu[rows] - twin).max() <= TOL
            continue
        assert np.abs(gpu[rows, 0] - twin[:, 0]).max() <= TOL
        tol = _grad_tol("fbm2_grad", params, count)
        assert np.abs(gpu[rows, 1:] - twin[:, 1:]).max() <= tol


# -- analytic gradient ----------------------------------------------------------------------

@pytest.mark.parametrize("params", [{}, {"octaves": 3.4, "weights": [1.0, -0.7, 0.3, 0.2, 0.1],
                                          "lacunarity": 2.17}], ids=["default", "frac-lac"])
@pytest.mark.parametrize("name", GRADS)
def test_gradient_is_the_derivative_of_the_value(ctx, sampler, name, params):
    """Central differences (h = 1e-5) of the float64 twin's value, with float64 octave
    coordinates (the default twin rounds them to float32, whose steps would swamp h):
    truncation ~h^2 f^3 |n'''| ~ 1e-6 of the gradient scale for f <= 16. The twin's analytic
    gradient agrees to 1e-6, the GPU's to 3e-4 of the largest gradient (it rounds each octave
    coordinate p f_i + shift_i, |.| <= ~1.6e3, to float32: ~2^-24 of it times |hessian n| f_i
    <= ~56 x 16; measured 1.3e-4); turbulence away from
    the kinks of |n| (|n_i| >= 1e-3: h f |grad n| ~ 1e-3 is how far a difference can reach)."""
    params = params if name != "simplex2_grad" else {}
    pts = _points(20_000, scale=100.0)
    value = VALUE_OF[name]
    h = 1e-5
    fd = np.column_stack([
        (_float64_reference(value, pts + h * e, hash=1, **params)
         - _float64_reference(value, pts - h * e, hash=1, **params)) / (2 * h)
        for e in np.eye(2)])
    analytic = _float64_reference(name, pts, hash=1, **params)
    assert np.array_equal(analytic[:, 0], _float64_reference(value, pts, hash=1, **params))
    ok = np.ones(len(pts), dtype=bool)
    if name.startswith("turbulence"):
        for (f, _), shift in zip(_active(_params(name, params)), octave_shifts(2),
                                 strict=False):
            ok &= np.abs(simplex2(pts * f + shift, hash=1)) >= 1e-3
    assert ok.mean() >= 0.95
    scale = np.abs(analytic[:, 1:]).max()
    assert np.abs(analytic[ok, 1:] - fd[ok]).max() <= 1e-6 * scale
    gpu = sampler.evaluate(name, pts, hash=1, **params)
    assert np.abs(gpu[ok, 1:] - fd[ok]).max() <= 3e-4 * scale


# -- far origins ----------------------------------------------------------------------------

FAR = ["simplex2_grad", "fbm2", "turbulence2", "fbm2_grad", "turbulence2_grad"]


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("name", [*FAR, "lod-2.5-grad"])
def test_far_origin_matches_float64(ctx, sampler, name, backend):
    """Clusters (+-4 lattice units) at |x| ~ 1e5, 1e6, 1e7 through origin=: within TOL
    (values) and FAR_GRAD_TOL (gradients) of the float64 reference (module docstring); the
    naive float32 path is off by > 0.01 there (what the far path is for)."""
    rng = np.random.default_rng(2026 + backend)
    fn = _lod("2.5", grad=True) if name.startswith("lod") else name
    family = "fbm2_grad" if name.startswith("lod") else name
    params = {"octaves": 2.5} if name.startswith("lod") else {}
    for magnitude in (1e5, 1e6, 1e7):
        centre = rng.choice([-1.0, 1.0], 2) * magnitude * rng.uniform(0.5, 1.0, 2)
        pts = centre + rng.uniform(-4.0, 4.0, (20_000, 2))
        ref = _float64_reference(family, pts, hash=backend, **params)
        safe = sampler.evaluate(fn, pts, hash=backend, origin=centre)
        _check(family, safe, ref, pts, {"hash": backend, **params}, FAR_GRAD_TOL, float64=True)
        naive = sampler.evaluate(fn, pts, hash=backend)
        assert np.abs(naive - ref).max() > 0.01


# -- range, extremes, images ----------------------------------------------------------------

def test_bounds(ctx, sampler):
    """turbulence2 in [0, sum w], fbm2 in [-sum w, sum w] (|simplex2| <= 1); |grad simplex2|
    <= 8 (no computed bound: measured max 7.34 over these 2e5 points)."""
    pts = _points(200_000, seed=8)
    total = 1.0 + 0.5 + 0.25 + 0.125 + 0.0625
    turb = sampler.evaluate("turbulence2", pts, hash=1)
    assert turb.min() >= 0.0 and turb.max() <= total
    assert np.abs(sampler.evaluate("fbm2", pts, hash=1)).max() <= total
    g = sampler.evaluate("simplex2_grad", pts, hash=1)
    assert np.abs(g[:, 0]).max() <= 1.0 and np.linalg.norm(g[:, 1:], axis=1).max() <= 8.0


@pytest.mark.parametrize("name", VALUES + GRADS)
def test_extreme_inputs_are_finite(ctx, sampler, name):
    """0, +-1e9, +-3e38, +-inf: finite (inputs clamped to +-2^28 like the twin's)."""
    pts = np.array([np.full(2, v) for v in (0.0, 1e9, -1e9, 3e38, -3e38, np.inf, -np.inf, 0.25)]
                   + [[1e9, 0.3], [-0.2, -1e9]])
    for params in ({}, {"weights": [1.0] * 16, "lacunarity": 7.5}):
        params = params if name != "simplex2_grad" else {}
        for backend in BACKENDS:
            assert np.all(np.isfinite(sampler.evaluate(name, pts, hash=backend, **params)))
    assert np.abs(sampler.evaluate(name, pts[:1], hash=1)
                  - reference.evaluate(name, pts[:1], hash=1)).max() <= TOL


def test_gradient_images_are_rgb(ctx, gl):
    """`noisefx noise fbm2_grad` (render_noise): an RGB image in [0, 1] like curl3's."""
    own = NoiseSampler(gl.ctx)
    grids = GridSampler(own)
    try:
        for name in GRADS:
            img = render_noise(grids, ImageRequest(name, (24, 16), params={"hash": 2}))
            assert img.shape == (16, 24, 3) and 0.0 <= img.min() and img.max() <= 1.0
            assert img.std() > 0.05
        grey = render_noise(grids, ImageRequest("turbulence2", (24, 16)))
        assert grey.shape == (16, 24) and grey.min() >= 0.0
    finally:
        grids.release()
        own.release()
