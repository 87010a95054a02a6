"""Far origins: true lattice periods, and the float64-split GPU path from |x| = 1e2 to 1e9.

Tests name ``hash`` explicitly: the float64 reference reduces points by a lattice period, which
the default back-end (pcg) does not have.
"""

from __future__ import annotations

import numpy as np
import pytest

from noisefx.analysis.precision import MAGNITUDES, cluster, float64_reference
from noisefx.noise import reference
from noisefx.noise.origin import (
    SKEW_F,
    function_periods,
    lattice_split,
    period_vectors,
    safe_inputs,
    wrap,
)
from noisefx.noise.registry import get

RNG_SEED = 1234
PERIODIC = ["simplex2", "simplex3", "simplex4", "simplex3_grad", "curl3", "perlin3_improved",
            "perlin3_classic", "flow2", "flow3", "flow3_grad"]


@pytest.mark.parametrize("hash", [1, 2])
@pytest.mark.parametrize("name", PERIODIC)
def test_period_vectors_are_true_periods(name: str, hash: int) -> None:
    """twin(x + k.V) == twin(x) to float64 rounding (1e-9: values O(1), |x| <= 3000)."""
    fn = get(name)
    rng = np.random.default_rng(RNG_SEED)
    x = rng.uniform(-40, 40, (3000, fn.dim))
    periods = function_periods(fn, hash)
    k = rng.integers(-3, 4, fn.dim).astype(float)
    params = {"time": 3.5} if "time" in fn.params else {}
    a = reference.evaluate(name, x, hash=hash, **params)
    b = reference.evaluate(name, x + k @ periods, hash=hash, **params)
    assert np.max(np.abs(a - b)) <= 1e-9


@pytest.mark.parametrize("dim", [2, 3, 4])
def test_axis_shift_is_not_a_simplex_period(dim: int) -> None:
    """The trap: shifting x alone by the hash period changes simplex noise by O(1)."""
    rng = np.random.default_rng(RNG_SEED)
    x = rng.uniform(-40, 40, (3000, dim))
    shifted = x.copy()
    shifted[:, 0] += 256.0
    name = f"simplex{dim}"
    a, b = reference.evaluate(name, x, hash=1), reference.evaluate(name, shifted, hash=1)
    assert np.max(np.abs(a - b)) > 0.5


def test_pcg_has_no_period_vectors() -> None:
    with pytest.raises(ValueError, match="no lattice period"):
        period_vectors("simplex", 3, 3)


@pytest.mark.parametrize("lattice", ["simplex", "cube"])
def test_lattice_split_reconstructs_far_points(lattice: str) -> None:
    """cell + remainder == point (exact cell arithmetic; 1e-6 absolute at 1e9 from float64)."""
    rng = np.random.default_rng(RNG_SEED)
    for dim in (2, 3, 4):
        p = rng.uniform(-1e9, 1e9, (200, dim))
        raw = np.floor(p + SKEW_F[dim] * p.sum(1, keepdims=True)) if lattice == "simplex" \
            else np.floor(p)
        cells, rem = lattice_split(p, lattice, hash=3)
        assert np.all(np.abs(rem) < 1.5)
        assert np.array_equal(np.mod(raw.astype(np.int64), 2**32),
                              np.mod(cells.astype(np.int64), 2**32))
        g = (1.0 - 1.0 / np.sqrt(dim + 1.0)) / dim if lattice == "simplex" else 0.0
        back = raw - g * raw.sum(1, keepdims=True) + rem
        assert np.max(np.abs(back - p)) <= 1e-6


@pytest.mark.parametrize("hash", [1, 2])
@pytest.mark.parametrize("name", ["simplex3", "simplex4", "perlin3_improved", "flow2", "curl3",
                                  "simplex3_grad", "fbm3", "turbulence4"])
def test_far_origin_path_matches_float64_to_1e9(ctx, sampler, name: str, hash: int) -> None:
    """<= 1e-4 at every magnitude up to 1e9 (measured ~2e-6 single-octave, ~6e-6 fractal,
    ~2e-5 curl/gradients): the GPU only ever sees |coordinate| < ~10 plus an exact int cell."""
    fn = get(name)
    rng = np.random.default_rng(RNG_SEED)
    params = {"time": 1000.25} if "time" in fn.params else {}
    for magnitude in MAGNITUDES:
        centre, points = cluster(fn.dim, magnitude, 4000, rng)
        ref = float64_reference(name, points, hash=hash, **params)
        got = sampler.evaluate(name, points, hash=hash, origin=centre, **params)
        scale = np.maximum(1.0, np.abs(ref)) if fn.out > 1 else 1.0  # gradients: relative
        assert np.max(np.abs(got - ref) / scale) <= 1e-4, magnitude


def test_pcg_far_origin_up_to_1e8(ctx, sampler) -> None:
    """pcg has no period: its cell is kept mod 2^32 (the twin clamps at 2^28, so <= 1e8)."""
    rng = np.random.default_rng(RNG_SEED)
    for magnitude in MAGNITUDES[:-1]:
        centre, points = cluster(3, magnitude, 4000, rng)
        ref = reference.evaluate("simplex3", points, hash=3)
        got = sampler.evaluate("simplex3", points, hash=3, origin=centre)
        assert np.max(np.abs(got - ref)) <= 1e-4, magnitude


def test_naive_float32_path_fails_far_out(ctx, sampler) -> None:
    """Why the far-origin path exists: raw float32 at 1e5 is off by > 1e-3 (measured ~3e-2)."""
    rng = np.random.default_rng(RNG_SEED)
    _, points = cluster(3, 1e5, 4000, rng)
    ref = float64_reference("simplex3", points, hash=1)
    assert np.max(np.abs(sampler.evaluate("simplex3", points, hash=1) - ref)) > 1e-3


def test_one_week_of_time_in_4d(ctx, sampler) -> None:
    """t = 604800 s as the 4th coordinate (speed 0.5/s): consecutive 60 fps frames differ and
    match float64 to 1e-4 through the far origin; raw float32 time freezes most of them."""
    rng = np.random.default_rng(RNG_SEED)
    xyz = rng.uniform(-3, 3, (4000, 3))
    frames = []
    for t in (604800.0, 604800.0 + 1 / 60):
        pts = np.column_stack([xyz, np.full(len(xyz), 0.5 * t)])
        origin = np.array([0.0, 0.0, 0.0, 0.5 * t])
        ref = float64_reference("simplex4", pts, hash=1)
        got = sampler.evaluate("simplex4", pts, origin=origin, hash=1)
        assert np.max(np.abs(got - ref)) <= 1e-4
        frames.append((got, sampler.evaluate("simplex4", pts, hash=1)))
    (safe0, naive0), (safe1, naive1) = frames
    assert np.mean(np.abs(safe1 - safe0)) > 1e-3       # the animation still moves
    assert np.mean(naive1 == naive0) > 0.9               # float32 time: frozen frames


def test_flow_noise_time_is_wrapped_on_the_far_path(ctx, sampler) -> None:
    """flow2 at one week: the far-origin path wraps time in float64 (exact, see ref_flow)."""
    rng = np.random.default_rng(RNG_SEED)
    centre, points = cluster(2, 1e7, 2000, rng)
    t0, t1 = 604800.0, 604800.0 + 1 / 60
    a = sampler.evaluate("flow2", points, origin=centre, time=t0, hash=1)
    b = sampler.evaluate("flow2", points, origin=centre, time=t1, hash=1)
    assert np.max(np.abs(a - float64_reference("flow2", points, time=t0, hash=1))) <= 1e-4
    assert np.mean(np.abs(b - a)) > 1e-4


def test_bad_origins_are_refused() -> None:
    fn = get("simplex3")
    with pytest.raises(ValueError, match="3 components"):
        safe_inputs(fn, np.zeros((1, 3)), np.zeros(2), 1)
    with pytest.raises(ValueError, match="finite"):
        safe_inputs(fn, np.zeros((1, 3)), np.array([np.nan, 0, 0]), 1)
    with pytest.raises(ValueError, match="periodic"):
        safe_inputs(get("perlin3_periodic"), np.zeros((1, 3)), np.zeros(3), 1)


def test_wrap_keeps_points_small() -> None:
    periods = period_vectors("simplex", 3, 1)
    w = wrap(np.full((1, 3), 1e12), periods)
    assert np.all(np.abs(w) < 600)
