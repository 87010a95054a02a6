"""Flow noise (rotating gradients, Perlin & Neyret 2001): twin, GPU, time wrapping, bounds; its
turbulence flow_turbulence3 (the fire's flow variant).

Tolerances and why:
* GPU vs twin <= 2e-5: float32 evaluation on float32-exact points (see test_noise_perlin.py),
  plus the angle: the GPU gets float32 ``wrap_time(t)`` (< 256 s, step <= 1.5e-5 s, so at most
  7.6e-6 s off the double the twin uses), and |dn/dt| <= FLOW_MAX_RATE = 1.25 rad/s bounds that
  part by 9.5e-6; the angle itself is formed from exact integer turns plus a small fraction
  (flow_turns), then llvmpipe's sin/cos (measured total: 8e-7 .. 1.3e-6).
* Twin time periodicity <= FLOW_MAX_RATE * ulp(t + 256 k): the shifted time rounds once in
  float64 (e.g. 6e-10 at t = 3e6 s); the wrap itself (fmod) is exact.
* Lipschitz bounds from ref_flow (derived there, recomputed here) - exact for the float64 twin.
* flow_turbulence3 GPU vs twin <= TURB_TOL = 2e-5 on float32-exact points, as the simplex sums
  (test_noise_fractal.py): the twin rounds every octave coordinate p * f_i to float32 as the
  GPU's ``precise`` product does and gets the same float32 time, so what remains is each
  octave's float32 flow3 error (measured 0.8e-6 .. 1.3e-6 above) times w_i: measured
  <= 1.3e-6 with the five default weights, <= 2.3e-6 with 16 unit weights (sums up to ~5).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_noise_perlin import cell_sup, dx_sup_terms, random_points, value_sup_terms

from noisefx.noise import ref_flow, ref_hash, ref_perlin
from noisefx.noise.params import octave_shifts
from tests.numbers import f32

GPU_TOL = 2e-5
TURB_TOL = 2e-5
BACKENDS = (1, 2, 3)
FUNCS = ("flow2", "flow3")
DIM = {"flow2": 2, "flow3": 3}
LIPSCHITZ = {"flow2": ref_flow.FLOW2_LIPSCHITZ, "flow3": ref_flow.FLOW3_LIPSCHITZ}
WEEK = 604800.0


def twin(name: str, points: np.ndarray, **kw: object) -> np.ndarray:
    return getattr(ref_flow, name)(points, **kw)


def test_scales_and_lipschitz_constants_are_derived() -> None:
    # Any direction is reachable by a rotating gradient: bound = sup sum_i w_i |g| |d_i|.
    # rel 1e-6 for the exact closed forms, 2e-5 for the constants stated with 5 digits.
    b2 = cell_sup(lambda x: value_sup_terms(x, True, length=1.0), 2)
    b3 = cell_sup(lambda x: value_sup_terms(x, True, length=math.sqrt(2.0)), 3)
    assert b2 * ref_flow.FLOW2_SCALE == pytest.approx(1.0, rel=1e-6)
    assert b3 * ref_flow.FLOW3_SCALE == pytest.approx(1.0, rel=1e-6)
    l2 = cell_sup(lambda x: dx_sup_terms(x, True, length=1.0), 2) * ref_flow.FLOW2_SCALE
    l3 = cell_sup(lambda x: dx_sup_terms(x, True, length=math.sqrt(2.0)), 3) * ref_flow.FLOW3_SCALE
    assert l2 == pytest.approx(ref_flow.FLOW2_LIPSCHITZ, rel=2e-5)
    assert l3 == pytest.approx(ref_flow.FLOW3_LIPSCHITZ, rel=2e-5)
    assert ref_flow.FLOW_MAX_RATE == pytest.approx(2 * math.pi * 51 / 256, rel=1e-15)


# -- GPU vs twin ---------------------------------------------------------------------------------

@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("name", FUNCS)
def test_gpu_matches_twin_1e5_points(ctx, sampler, name: str, backend: int) -> None:
    pts = random_points(100_000, DIM[name], 1000.0)
    worst = 0.0
    for t in (1.75, 200.123):
        gpu = sampler.evaluate(name, pts, hash=backend, time=t)
        ref = twin(name, pts, hash=backend, time=t)
        worst = max(worst, float(np.abs(gpu - ref).max()))
    print(f"{name} hash {backend}: max abs error {worst:.3g}")
    assert worst <= GPU_TOL


@pytest.mark.parametrize("backend", BACKENDS)
def test_one_week_of_run_time_stays_exact_and_frames_still_move(ctx, sampler, backend: int) -> None:
    # The trap the wrap avoids: raw float32 seconds cannot tell two 60 fps frames apart.
    assert np.float32(WEEK + 1.0 / 60.0) == np.float32(WEEK)
    for name in FUNCS:
        pts = random_points(20_000, DIM[name], 100.0, seed=3)
        frames = []
        for t in (WEEK, WEEK + 1.0 / 60.0):
            gpu = sampler.evaluate(name, pts, hash=backend, time=ref_flow.wrap_time(t))
            ref = twin(name, pts, hash=backend, time=t)       # the twin wraps in double itself
            assert np.abs(gpu - ref).max() <= GPU_TOL, (name, t)
            frames.append(gpu)
        step = np.abs(frames[1] - frames[0])
        # moving: rates >= 0.39 rad/s turn gradients by >= 6.5e-3 rad per frame
        assert step.max() > 1e-3 and step.mean() > 1e-4, name
        # and no faster than the fastest rate allows
        assert step.max() <= ref_flow.FLOW_MAX_RATE / 60.0 + 2 * GPU_TOL, name


def test_wrap_time() -> None:
    assert ref_flow.wrap_time(WEEK) == 128.0                  # 604800 = 2362 * 256 + 128
    assert ref_flow.wrap_time(-1.0) == 255.0
    assert 0.0 <= ref_flow.wrap_time(-1e-20) < 256.0
    assert ref_flow.wrap_time(256.0) == 0.0
    assert ref_flow.wrap_time(1e300) < 256.0
    t = WEEK + 1.0 / 60.0
    assert ref_flow.wrap_time(t) == pytest.approx(128.0 + 1.0 / 60.0, abs=1e-9)


def test_twin_is_periodic_in_time_with_the_common_rate_period() -> None:
    pts = random_points(20_000, 3, 50.0)
    for name in FUNCS:
        p = pts[:, : DIM[name]]
        for t in (1.75, 100.5, WEEK + 1.0 / 60.0):
            base = twin(name, p, time=t)
            assert np.array_equal(base, twin(name, p, time=ref_flow.wrap_time(t)))
            for k in (1, 3, -5, 10_000):
                later = t + k * ref_flow.FLOW_PERIOD
                shifted = twin(name, p, time=later)
                # t + 256 k rounds once in float64: at most half an ulp of it, times the rate
                tol = ref_flow.FLOW_MAX_RATE * float(np.spacing(abs(later))) + 1e-13
                assert np.abs(shifted - base).max() <= tol, (name, t, k)
            # half the period is not a period (odd rates turn by half a turn)
            assert np.abs(twin(name, p, time=t + 128.0) - base).max() > 0.1


# -- structure: time 0, lattice points, rotation -------------------------------------------------

def test_time_zero_is_scaled_improved_perlin(ctx, sampler) -> None:
    pts = random_points(50_000, 3, 300.0)
    for backend in BACKENDS:
        p3 = ref_perlin.perlin3_improved(pts, hash=backend)
        f3 = ref_flow.flow3(pts, hash=backend, time=0.0)
        assert np.abs(f3 - ref_flow.FLOW3_SCALE * p3).max() <= 1e-15
        p2 = ref_perlin.perlin2_periodic(pts[:, :2], hash=backend, period=0)
        f2 = ref_flow.flow2(pts[:, :2], hash=backend, time=0.0)
        assert np.abs(f2 - ref_flow.FLOW2_SCALE * p2).max() <= 1e-15
        gpu = sampler.evaluate("flow3", pts, hash=backend, time=0.0)
        assert np.abs(gpu - ref_flow.FLOW3_SCALE * p3).max() <= GPU_TOL


@pytest.mark.parametrize("backend", BACKENDS)
def test_exactly_zero_at_lattice_points_at_any_time(ctx, sampler, backend: int) -> None:
    rng = np.random.default_rng(1234)
    for name in FUNCS:
        ints = rng.integers(-5000, 5000, (4096, DIM[name])).astype(np.float64)
        for t in (0.0, 3.3, WEEK):
            assert np.all(twin(name, ints, hash=backend, time=t) == 0.0)
            gpu = sampler.evaluate(name, ints, hash=backend, time=ref_flow.wrap_time(t))
            assert np.all(gpu == 0.0), (name, t)


def test_rates_planes_and_gradient_lengths() -> None:
    h = np.arange(256)
    rates = ref_flow.flow_rate(h)
    expected = sorted([m for k in range(8) for m in (16 + 5 * k, -(16 + 5 * k))])
    assert sorted(set(rates.tolist())) == expected
    # back-end 1: each of the 16 rates on 16 hashes, each (gradient, rate) pair exactly once
    assert np.all(np.unique(rates, return_counts=True)[1] == 16)
    assert len(set(zip((h & 15).tolist(), rates.tolist(), strict=True))) == 256
    hashes = np.random.default_rng(1234).integers(0, 2**32, 4096)
    for t in (0.0, 0.3, 77.7, 255.9):
        turns = ref_flow.flow_turns(hashes, t)
        assert np.all((turns >= 0.0) & (turns < 1.0))
        g3 = ref_flow.flow_grad3(hashes, t)
        assert np.allclose(np.linalg.norm(g3, axis=1), math.sqrt(2.0), atol=1e-14, rtol=0)
        g2 = ref_flow.flow_grad2(hashes, t)
        assert np.allclose(np.linalg.norm(g2, axis=1), 1.0, atol=1e-7, rtol=0)  # float32 table
    # a quarter turn later every gradient is perpendicular to its start (full-circle rotation)
    few = hashes[:64]
    g0 = ref_hash.grad3(few)
    quarter = np.array([ref_flow.flow_grad3(np.array([hh]), 64.0 / abs(int(m)))[0]
                        for hh, m in zip(few, ref_flow.flow_rate(few), strict=True)])
    assert np.abs(np.sum(quarter * g0, axis=1)).max() <= 1e-12
    # all four rotation planes are used
    k = ((h.astype(np.uint64) * np.uint64(ref_flow.PLANE_MULTIPLIER)) & np.uint64(0xFFFFFFFF)) >> 30
    assert set(k.tolist()) == {0, 1, 2, 3}


# -- bounds, continuity --------------------------------------------------------------------------

def test_values_stay_within_one(ctx, sampler) -> None:
    for name in FUNCS:
        pts = random_points(100_000, DIM[name], 300.0, seed=8)
        for t in (0.0, 10.0, 123.4):
            ref = twin(name, pts, time=t)
            assert np.abs(ref).max() <= 1.0
        gpu = sampler.evaluate(name, pts, time=123.4)
        print(f"{name}: max |n| {np.abs(ref).max():.4f}")
        assert np.abs(gpu).max() <= 1.0 + GPU_TOL


def test_lipschitz_continuity_in_space_and_time() -> None:
    rng = np.random.default_rng(1234)
    for name in FUNCS:
        dim = DIM[name]
        x = rng.uniform(-40.0, 40.0, (30_000, dim))
        h = rng.uniform(-1.0, 1.0, (30_000, dim)) * rng.choice([1e-4, 1e-2, 0.5], (30_000, 1))
        for t in (0.0, 5.5):
            diff = np.abs(twin(name, x + h, time=t) - twin(name, x, time=t))
            assert np.all(diff <= LIPSCHITZ[name] * np.abs(h).sum(axis=1) + 1e-12), name
        for dt in (1e-3, 1.0 / 60.0, 0.5):
            diff = np.abs(twin(name, x, time=7.0 + dt) - twin(name, x, time=7.0))
            assert np.all(diff <= ref_flow.FLOW_MAX_RATE * dt + 1e-12), name


# -- determinism, seeds, back-ends, extremes -----------------------------------------------------

def test_gpu_is_deterministic_and_seeds_change_the_field(ctx, sampler) -> None:
    pts = random_points(50_000, 3, 200.0)
    for backend in BACKENDS:
        for name in FUNCS:
            p = pts[:, : DIM[name]]
            a = sampler.evaluate(name, p, hash=backend, time=2.5)
            assert np.array_equal(a, sampler.evaluate(name, p, hash=backend, time=2.5))
            # back-end 2 seeds translate the lattice (see test_noise_perlin.py): a far seed
            b = sampler.evaluate(name, p, hash=backend, time=2.5, seed=123_456_789)
            assert abs(np.corrcoef(a, b)[0, 1]) < 0.1 and np.abs(a - b).mean() > 0.1


def test_backends_agree_statistically() -> None:
    pts = random_points(100_000, 3, 1000.0, seed=5)
    for name in FUNCS:
        stats = [(v.mean(), v.std()) for v in
                 (twin(name, pts[:, : DIM[name]], hash=b, time=42.0) for b in BACKENDS)]
        print(name, [(f"{m:+.4f}", f"{sd:.4f}") for m, sd in stats])
        for mean, std in stats:
            assert abs(mean) < 0.01
            assert abs(std / stats[0][1] - 1.0) < 0.05


@pytest.mark.parametrize("backend", BACKENDS)
def test_extreme_inputs_huge_negative_and_edge_times(ctx, sampler, backend: int) -> None:
    rows = [(1e9, 0.3, 0.7), (-1e9, 0.25, -0.5), (3e9, 0.5, 0.5), (1e20, 0.1, 0.2),
            (-1e30, 1e30, 0.5), (0.0, 0.0, 0.0), (-1.0, -2.0, -3.0), (-0.5, -0.25, -1e-7)]
    for name in FUNCS:
        pts = f32(np.array(rows)[:, : DIM[name]])
        for t in (0.0, float(np.float32(255.99998)), -3.25, 1e12):
            sent = float(np.float32(ref_flow.wrap_time(t)))   # what the GPU can be told
            ref = twin(name, pts, hash=backend, time=sent)
            gpu = sampler.evaluate(name, pts, hash=backend, time=sent)
            assert np.all(np.isfinite(ref)) and np.all(np.isfinite(gpu))
            assert np.abs(gpu - ref).max() <= GPU_TOL, (name, t)


# -- flow_turbulence3: the octave sum of |flow3| ------------------------------------------------

TURBULENCE_SETTINGS = [
    {"time": 1.75},
    {"time": 200.123, "lacunarity": 2.13, "weights": [0.5**i for i in range(16)]},
    {"time": 3.0, "octaves": 3.4, "weights": [1.0, -0.7, 0.3, 0.2, 0.1]},
    {"time": 77.7, "weights": [1.0] * 16},
    {"time": 9.0, "octaves": 0.0},
]


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("params", TURBULENCE_SETTINGS,
                         ids=["default", "lac2.13-16oct", "frac-neg", "16x1", "0oct"])
def test_flow_turbulence3_gpu_matches_twin(ctx, sampler, backend: int, params: dict) -> None:
    from noisefx.noise import reference

    pts = random_points(8_000, 3, 1000.0)       # x 15 cases: ~1e5 points over many cells
    gpu = sampler.evaluate("flow_turbulence3", pts, hash=backend, **params)
    ref = reference.evaluate("flow_turbulence3", pts, hash=backend, **params)
    print(f"hash {backend} {params}: max |GPU - twin| {np.abs(gpu - ref).max():.3g}")
    assert np.all(np.isfinite(gpu))
    if min(params.get("weights", [0.0])) >= 0.0:      # an abs-sum: >= 0 unless a weight is not
        assert np.all(gpu >= 0.0)
    assert np.abs(gpu - ref).max() <= TURB_TOL


def test_flow_turbulence3_is_the_weighted_sum_of_flow3_magnitudes() -> None:
    """One weight: |flow3| exactly; lacunarity 2 with float32 points: sum_i w_i |flow3(q_i)|,
    q_i = 2^i p + shift_i rounded to float32 (the octave's shift, the GPU's one rounded sum),
    at the one time, to float64 rounding of the sum (1e-12)."""
    pts = random_points(5000, 3, 100.0)
    one = ref_flow.flow_turbulence3(pts, hash=2, time=5.5, weights=[1.0])
    assert np.array_equal(one, np.abs(ref_flow.flow3(pts, hash=2, time=5.5)))
    w = [1.0, 0.5, 0.25, 0.125]
    shifts = octave_shifts(3).astype(np.float32)
    q = [(pts.astype(np.float32) * np.float32(2.0**i) + shifts[i]).astype(np.float64)
         for i in range(4)]
    expect = sum(wi * np.abs(ref_flow.flow3(q[i], hash=2, time=5.5))
                 for i, wi in enumerate(w))
    got = ref_flow.flow_turbulence3(pts, hash=2, time=5.5, weights=w)
    assert np.abs(got - expect).max() <= 1e-12


def test_flow_turbulence3_takes_one_time_per_point() -> None:
    """Per-point times (the fire's twin at several frames at once) give each point the value
    of its own time, bit for bit."""
    pts = random_points(3000, 3, 50.0)
    times = np.repeat([0.25, 17.5, 200.0], 1000)
    got = ref_flow.flow_turbulence3(pts, hash=3, time=times)
    for t in (0.25, 17.5, 200.0):
        at = times == t
        assert np.array_equal(got[at], ref_flow.flow_turbulence3(pts[at], hash=3, time=t))


@pytest.mark.parametrize("backend, period", [(1, 256.0), (2, 289.0)])
def test_flow_turbulence3_far_origin_is_the_local_field(ctx, sampler, backend: int,
                                                        period: float) -> None:
    """The far-origin path per octave on the cube lattice: an origin of whole lattice periods
    (|o| ~ 1e6, lacunarity 2 keeps every octave's origin a whole number of periods) gives the
    field at the local points, within TURB_TOL of the twin there."""
    from noisefx.noise import reference

    origin = np.array([1000.0, -3000.0, 77.0]) * period
    local = random_points(20_000, 3, 100.0)
    gpu = sampler.evaluate("flow_turbulence3", local + origin, origin=origin, hash=backend,
                                time=5.5)
    ref = reference.evaluate("flow_turbulence3", local, hash=backend, time=5.5)
    assert np.abs(gpu - ref).max() <= TURB_TOL
