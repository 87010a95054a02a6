"""The fire sweep's image metrics on synthetic arrays with known answers, and ``noisefx report
fire --quick`` (at 160x90, so it runs in seconds) writing the expected rows and columns."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from noisefx.passes.metrics import (
    K1,
    K2,
    LUMA,
    gaussian_window,
    luma,
    psnr,
    rmse,
    ssim,
    ssim_map,
)
from tests.scenes import run_cli


def texture(seed: int = 3, shape: tuple[int, int] = (48, 64)) -> np.ndarray:
    """A smooth random 8-bit-range image (noise blurred by a box, so a 1-px shift is small)."""
    rng = np.random.default_rng(seed)
    x = rng.uniform(0.0, 255.0, size=(shape[0] + 4, shape[1] + 4))
    k = 5
    blurred = sum(x[i:i + shape[0], j:j + shape[1]] for i in range(k) for j in range(k))
    return blurred / (k * k)


# -- RMSE and PSNR -----------------------------------------------------------------------------

def test_rmse_of_a_constant_offset_is_the_offset() -> None:
    a = texture()
    assert rmse(a, a) == 0.0
    assert rmse(a + 2.5, a) == pytest.approx(2.5, rel=1e-12)
    assert rmse(a, a - 2.5) == pytest.approx(2.5, rel=1e-12)


def test_rmse_over_a_mask_counts_only_its_pixels_and_every_channel() -> None:
    a = np.zeros((10, 20, 3))
    b = a.copy()
    b[:, :5] = 4.0                                   # a quarter of the pixels differ by 4
    mask = np.zeros((10, 20), dtype=bool)
    mask[:, :5] = True
    assert rmse(b, a, mask) == pytest.approx(4.0, rel=1e-12)
    assert rmse(b, a, ~mask) == 0.0
    assert rmse(b, a) == pytest.approx(4.0 * math.sqrt(0.25), rel=1e-12)
    assert math.isnan(rmse(b, a, np.zeros((10, 20), dtype=bool)))


def test_psnr_closed_forms() -> None:
    assert psnr(1.0, 0.01) == pytest.approx(40.0, abs=1e-12)
    assert psnr(255.0, 255.0) == 0.0
    assert psnr(2.0, 0.02) == pytest.approx(40.0, abs=1e-12)   # only the ratio counts
    assert psnr(1.0, 0.0) == math.inf


def test_mismatched_shapes_are_refused() -> None:
    with pytest.raises(ValueError, match="shape"):
        rmse(np.zeros((4, 4)), np.zeros((4, 5)))
    with pytest.raises(ValueError, match="mask"):
        rmse(np.zeros((4, 4, 3)), np.zeros((4, 4, 3)), np.ones((4, 5), dtype=bool))


# -- SSIM --------------------------------------------------------------------------------------

def test_gaussian_window_is_normalised_and_symmetric() -> None:
    g = gaussian_window()
    assert len(g) == 11 and g.sum() == pytest.approx(1.0, abs=1e-15)
    assert np.array_equal(g, g[::-1]) and g.argmax() == 5
    assert g[6] / g[5] == pytest.approx(math.exp(-1.0 / (2 * 1.5 ** 2)), rel=1e-12)


def test_ssim_of_an_image_with_itself_is_exactly_one() -> None:
    a = texture()
    assert ssim(a, a) == 1.0
    assert np.all(ssim_map(a, a) == 1.0)


def test_ssim_map_has_the_valid_window_positions_only() -> None:
    assert ssim_map(texture(), texture(4)).shape == (48 - 10, 64 - 10)
    with pytest.raises(ValueError, match="window"):
        ssim_map(np.zeros((10, 30)), np.zeros((10, 30)))
    with pytest.raises(ValueError, match="single-channel"):
        ssim_map(np.zeros((20, 20, 3)), np.zeros((20, 20, 3)))


def test_ssim_of_constant_images_is_the_luminance_term() -> None:
    # no structure: the contrast/structure term is C2 / C2 = 1, the luminance term remains
    a, b, c1 = 100.0, 140.0, (K1 * 255.0) ** 2
    got = ssim(np.full((20, 20), a), np.full((20, 20), b))
    assert got == pytest.approx((2 * a * b + c1) / (a * a + b * b + c1), rel=1e-12)


def test_ssim_at_one_pixel_matches_the_two_dimensional_window() -> None:
    # the separable filter against the definition with the 11x11 window written out
    a, b = texture(1), texture(2)
    g = gaussian_window()
    w = np.outer(g, g)
    r, c = 7, 20                                    # map position -> window at rows r..r+10
    x, y = a[r:r + 11, c:c + 11], b[r:r + 11, c:c + 11]
    mx, my = (w * x).sum(), (w * y).sum()
    sxx = (w * (x - mx) ** 2).sum()
    syy = (w * (y - my) ** 2).sum()
    sxy = (w * (x - mx) * (y - my)).sum()
    c1, c2 = (K1 * 255.0) ** 2, (K2 * 255.0) ** 2
    want = (2 * mx * my + c1) * (2 * sxy + c2) / ((mx * mx + my * my + c1) * (sxx + syy + c2))
    assert ssim_map(a, b)[r, c] == pytest.approx(want, rel=1e-9)


def test_ssim_falls_with_more_noise_and_larger_shifts() -> None:
    a = texture()
    rng = np.random.default_rng(5)
    noise = rng.standard_normal(a.shape)
    light, heavy = ssim(a, a + 2.0 * noise), ssim(a, a + 8.0 * noise)
    assert 1.0 > light > heavy > 0.0
    one, three = ssim(a, np.roll(a, 1, axis=1)), ssim(a, np.roll(a, 3, axis=1))
    assert 1.0 > one > three
    assert ssim(a, a + 8.0 * noise) == pytest.approx(ssim(a + 8.0 * noise, a), rel=1e-12)


def test_ssim_over_a_mask_sees_only_its_window_centres() -> None:
    a = texture()
    b = a.copy()
    b[:, 40:] += 30.0 * np.random.default_rng(6).standard_normal((48, 24))
    left = np.zeros(a.shape, dtype=bool)
    left[:, :25] = True                  # centres <= 24: windows reach column 29 at most
    assert ssim(a, b, mask=left) == 1.0
    assert ssim(a, b, mask=~left) < ssim(a, b) < 1.0
    assert math.isnan(ssim(a, b, mask=np.zeros(a.shape, dtype=bool)))


def test_luma_weights() -> None:
    px = np.array([[[255.0, 0.0, 0.0], [0.0, 255.0, 0.0], [0.0, 0.0, 255.0], [10, 10, 10]]])
    assert luma(px)[0] == pytest.approx([255 * LUMA[0], 255 * LUMA[1], 255 * LUMA[2],
                                         10 * sum(LUMA)], rel=1e-12)


# -- the sweep ---------------------------------------------------------------------------------

def test_fire_sweep_is_registered_and_takes_sets() -> None:
    from noisefx.analysis.sweep import get_sweep

    sweep = get_sweep("fire")
    assert sweep.takes_sets and sweep.needs_gl
    labels = [c.label for c in sweep.cases(True)]
    assert labels[0] == "reference" and "steps 32 jitter" in labels
    assert {"GOAL rmse", "GOAL adaptive", "GOAL brightness", "frozen check"} <= set(labels)
    assert len(sweep.cases(False)) > len(sweep.cases(True))


def test_fire_report_quick_writes_the_rows_and_columns(tmp_path: Path) -> None:
    from noisefx.analysis.report import read_csv
    from noisefx.effects.fire.studies.sweep import COLUMNS, _cases

    result = run_cli("report", "fire", "--quick", "--set", "render.size=[160, 90]",
                     "--out", str(tmp_path), timeout=300)
    assert result.returncode == 0, result.stderr
    assert {p.name for p in tmp_path.iterdir()} >= {"fire.csv", "fire.md"}
    rows = read_csv(tmp_path / "fire.csv")
    assert [r["case"] for r in rows] == [c.label for c in _cases(True)]
    assert set(COLUMNS) | {"case", "kind", "steps", "jitter", "seconds", "error",
                           "pareto"} <= set(rows[0])
    by = {r["case"]: r for r in rows}
    assert float(by["reference"]["error"]) == 0.0 and by["reference"]["psnr_db"] == "inf"
    assert int(by["reference"]["mask_px"]) > 0 and float(by["reference"]["peak"]) > 0
    for label in ("steps 16 jitter", "steps 32 jitter"):
        assert 0.0 < float(by[label]["error"]) == float(by[label]["rmse_pct"])
        assert float(by[label]["ms"]) > 0
    assert by["frozen check"]["met"] == "True"          # time frozen: identical frames
    assert float(by["frozen 16"]["ssim"]) == 1.0
    assert 0.0 < float(by["flicker 16"]["ssim"]) < 1.0   # the jitter does change per frame
    for goal in ("GOAL rmse", "GOAL brightness"):
        assert by[goal]["met"] in ("True", "False") and by[goal]["goal"]
    if "occluder 16 adaptive no jitter" in by:
        assert int(by["occluder reference"]["mask_px"]) > 0
        assert float(by["occluder 16 adaptive no jitter"]["factor"]) > 0
    assert "| GOAL rmse |" in (tmp_path / "fire.md").read_text()
