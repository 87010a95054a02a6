"""Screenshot regression: compare a rendered image with ``tests/golden/<name>.png``.

Per channel absolute difference; a pixel is *off* when any channel differs by more than
``atol``; the test fails when more than ``max_share`` of the pixels are off (RMS and the share
are always printed). On failure actual, expected and a magnified diff go to ``tests/failed/``
(git-ignored). Goldens are rewritten only with ``pytest --update-goldens``; a missing golden
fails. The renderer that produced a golden is stored beside it (``<name>.renderer.txt``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

GOLDEN = Path(__file__).parent / "golden"
FAILED = Path(__file__).parent / "failed"
ATOL = 2            # levels of 255: llvmpipe vs other rasterizers' rounding
MAX_SHARE = 0.002   # 0.2 % of pixels may exceed ATOL (edge pixels of a disc, say)
DIFF_GAIN = 16      # magnification of the diff image


def compare(actual: np.ndarray, expected: np.ndarray, atol: int = ATOL) -> tuple[float, float]:
    """(RMS over all channels, share of pixels with any channel off by more than ``atol``)."""
    diff = np.abs(actual.astype(np.int16) - expected.astype(np.int16))
    rms = float(np.sqrt(np.mean(diff.astype(np.float64) ** 2)))
    share = float(np.mean(np.any(diff > atol, axis=-1)))
    return rms, share


def check_golden(name: str, actual: np.ndarray, renderer: str, update: bool,
                 atol: int = ATOL, max_share: float = MAX_SHARE) -> None:
    """Assert ``actual`` (H, W, 3 uint8) matches golden ``name`` (or rewrite it on update)."""
    path = GOLDEN / f"{name}.png"
    if update:
        GOLDEN.mkdir(exist_ok=True)
        Image.fromarray(actual).save(path)
        (GOLDEN / f"{name}.renderer.txt").write_text(renderer + "\n")
        print(f"golden {name}: rewritten from {renderer} - look at {path} before committing")
        return
    if not path.exists():
        pytest.fail(f"golden {path} missing: render it with `pytest --update-goldens`, "
                    "look at it, commit it")
    expected = np.asarray(Image.open(path).convert("RGB"))
    if expected.shape != actual.shape:
        _write_failure(name, actual, expected)
        pytest.fail(f"golden {name}: size {actual.shape[1]}x{actual.shape[0]} != "
                    f"{expected.shape[1]}x{expected.shape[0]}")
    rms, share = compare(actual, expected, atol)
    print(f"golden {name}: RMS {rms:.3f}, {share * 100:.3f} % of pixels off by > {atol}")
    if share > max_share:
        _write_failure(name, actual, expected)
        made_by = GOLDEN / f"{name}.renderer.txt"
        origin = made_by.read_text().strip() if made_by.exists() else "unknown renderer"
        pytest.fail(f"golden {name}: {share * 100:.3f} % of pixels off by > {atol} "
                    f"(allowed {max_share * 100:.2f} %), RMS {rms:.3f}; golden from {origin}, "
                    f"this run {renderer}; images in {FAILED}")


def _write_failure(name: str, actual: np.ndarray, expected: np.ndarray) -> None:
    FAILED.mkdir(exist_ok=True)
    Image.fromarray(actual).save(FAILED / f"{name}.actual.png")
    Image.fromarray(expected).save(FAILED / f"{name}.expected.png")
    if actual.shape == expected.shape:
        diff = np.abs(actual.astype(np.int16) - expected.astype(np.int16)) * DIFF_GAIN
        Image.fromarray(np.clip(diff, 0, 255).astype(np.uint8)).save(FAILED / f"{name}.diff.png")
