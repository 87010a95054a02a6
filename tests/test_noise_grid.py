"""Grid sampling (points made on the GPU) and noise images."""

from __future__ import annotations

import numpy as np
import pytest

from noisefx.noise import reference
from noisefx.noise.grid import GridSampler, grid_points
from noisefx.noise.image import ImageRequest, NoiseImageError, encode, render_noise
from noisefx.noise.registry import REGISTRY
from noisefx.noise.sampler import NoiseSampler

START, STEP, SIZE = (0.3, -5.1, 2.2, 0.7), (0.071, 0.093), (48, 20)


@pytest.fixture(scope="module")
def grids(gl):
    sampler = NoiseSampler(gl.ctx)
    g = GridSampler(sampler)
    yield g
    g.release()
    sampler.release()


@pytest.mark.parametrize("name", sorted(REGISTRY))
def test_grid_equals_point_sampler_bit_for_bit(ctx, grids, name: str) -> None:
    """Same float32 points (grid_points mirrors the GPU's rounding) -> identical values."""
    fn = REGISTRY[name]
    got = grids.evaluate(name, SIZE, START, STEP, hash=2)
    pts = grid_points(fn.dim, SIZE, START, STEP)
    want = grids.sampler.evaluate(name, pts, hash=2).reshape(got.shape)
    assert np.array_equal(got, want)


@pytest.mark.parametrize("name", ["simplex3", "turbulence3", "simplex3_grad"])
@pytest.mark.parametrize("width", [1, 5, 47])
def test_grid_widths_not_a_multiple_of_four(ctx, grids, name: str, width: int) -> None:
    """Scalar functions fill 4 columns per texel: ragged widths crop the last texel and keep
    every column in place (against the point sampler bit for bit and the twin)."""
    fn = REGISTRY[name]
    got = grids.evaluate(name, (width, 3), START, STEP, hash=3)
    pts = grid_points(fn.dim, (width, 3), START, STEP)
    want = grids.sampler.evaluate(name, pts, hash=3).reshape(got.shape)
    assert got.shape[:2] == (3, width) and np.array_equal(got, want)
    twin = reference.evaluate(name, pts, hash=3).reshape(got.shape)
    assert np.abs(got - twin).max() <= 2e-5 * (1 if fn.out == 1 else 10)


def test_grid_far_origin(ctx, grids) -> None:
    """The far-origin path on a grid: start ~1e8 away, local steps stay exact (<= 1e-4).
    Back-end 1: the float64 reference reduces the points by its lattice period."""
    from noisefx.analysis.precision import float64_reference

    start = (1.2e8 + 0.3, -3.4e8 + 0.1, 5.5e7)
    got = grids.evaluate("simplex3", SIZE, start, STEP, origin=np.array(start), hash=1)
    local = grid_points(3, SIZE, (0.0, 0.0, 0.0), STEP)
    ref = float64_reference("simplex3", local + np.array(start), hash=1).reshape(got.shape)
    assert np.max(np.abs(got - ref)) <= 1e-4


def test_tiled_image_has_no_seam(ctx, grids) -> None:
    """--tile: the wrap-around step (last column -> first) is no larger than steps inside."""
    img = render_noise(grids, ImageRequest("perlin3_improved", (64, 64), scale=4.0, tile=True))
    inner = np.max(np.abs(np.diff(img, axis=1)))
    seam = np.max(np.abs(img[:, 0] - img[:, -1]))
    assert seam <= 1.05 * inner
    untiled = render_noise(grids, ImageRequest("simplex3", (64, 64), scale=4.0))
    assert np.max(np.abs(untiled[:, 0] - untiled[:, -1])) > 2 * np.max(
        np.abs(np.diff(untiled, axis=1)))  # the check can fail: ordinary noise does not tile


def test_image_ranges_and_encoding(ctx, grids) -> None:
    signed = render_noise(grids, ImageRequest("simplex2", (32, 32)))
    assert 0.0 <= signed.min() < 0.3 and 0.7 < signed.max() <= 1.0
    curl = render_noise(grids, ImageRequest("curl3", (16, 16)))
    assert curl.shape == (16, 16, 3) and 0.0 <= curl.min() and curl.max() <= 1.0
    stretched = render_noise(grids, ImageRequest("turbulence3", (32, 32), normalize=True))
    assert stretched.min() == 0.0 and stretched.max() == 1.0
    assert encode(np.array([0.0, 0.5, 1.0]), 8).tolist() == [0, 128, 255]
    assert encode(np.array([0.0, 1.0]), 16).dtype == np.uint16


def test_bad_image_requests(ctx, grids) -> None:
    with pytest.raises(NoiseImageError, match="periodic"):
        render_noise(grids, ImageRequest("simplex3", (8, 8), tile=True))
    with pytest.raises(NoiseImageError, match="integer"):
        render_noise(grids, ImageRequest("perlin3_improved", (8, 8), scale=2.5, tile=True))
    with pytest.raises(NoiseImageError, match="unknown noise"):
        render_noise(grids, ImageRequest("simplex5", (8, 8)))
