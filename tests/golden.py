"""Screenshot regression: compare a rendered image with ``tests/golden/<name>.png``.

Built to see compact features of a few pixels (the sky golden's sun disc is 42 of 36 864
pixels) while tolerating what another conforming GL implementation changes. ``d = |actual -
expected|`` per channel, in levels of 255; a pixel is *off* when any channel has ``d > atol``.
The images match when all five rules hold (defaults, :class:`Tolerance`):

* ``atol = 2``: rounding noise of 1-2 levels is ignored, on every pixel if need be. Drivers'
  ``pow``/``exp2``/``log2`` differ by a few ulp, which moves a value across an 8-bit rounding
  boundary (after sRGB encode and tone map) by a level or two, not more.
* ``max_off = 8``: at most 8 off pixels in the whole image, an absolute count. A share would
  grow with the image while a feature does not: the old rule (0.2 % of pixels) allowed 73 at
  256x144 and passed with the whole sun disc removed.
* ``max_cluster = 4``: the largest 8-connected group of off pixels has at most 4 pixels (a 2x2),
  room for the odd edge pixel or two that sits within rounding distance of a coverage or
  ``smoothstep`` edge; a 3x3 feature changed, added, removed or moved is one cluster of 9.
* ``max_diff = 24`` levels (~10 %) for every channel of every pixel, isolated or not: a single
  wrong pixel (a NaN, a lost highlight) fails. Rounding stays far below it: moving the sky's sun
  by 0.05 px changes its most sensitive edge pixel by 21 levels, and float32 rounding of the view
  ray (~6e-8 rad, with 6.5e-3 rad per pixel) moves it by ~1e-5 px.
* ``max_bias = 0.75``: the mean signed difference of each channel stays within 0.75 level.
  Without it a uniform shift of 1 or 2 levels everywhere (an exposure, gamma or offset change)
  passes every rule above. GL lets a conforming driver round float -> unorm8 to either
  neighbour ("nearest preferred"), which can shift the mean by up to 0.5 level; 0.25 on top of
  that for noise (zero-mean rounding noise averages to ~0.01 level over 36 864 pixels).

Measured on the sky golden (llvmpipe 15, 256- and 128-bit vectors, EGL and OSMesa: all bit for
bit alike): sun moved by 0.05 px -> 1 px off (21 levels), passes; 0.1 px -> 4 off, cluster 2, 44
levels, fails; 3 px -> 1917 off (glow included), 78 levels; disc removed -> 42 off, cluster 42,
75 levels; exposure x1.01 -> 0 off, bias 0.64, passes; x1.02 -> 28 off, bias 1.26, fails.
``tests/test_golden_harness.py`` keeps the disc and 3 px mutations as tests. No second GL 4
driver was at hand, so the driver margins above are reasoned from ulp bounds and the GL
spec, not measured.

RMS, the off count, the largest cluster (with its box), the largest difference (with its pixel)
and the bias are always printed. On failure actual, expected and a magnified diff go to
``tests/failed/`` (git-ignored). Goldens are rewritten only with ``pytest --update-goldens``; a
missing golden fails. The renderer that produced a golden is stored beside it
(``<name>.renderer.txt``). :func:`compare` is the pure comparison (no GL, no files).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

GOLDEN = Path(__file__).parent / "golden"
FAILED = Path(__file__).parent / "failed"
DIFF_GAIN = 16      # magnification of the diff image


@dataclass(frozen=True)
class Tolerance:
    """What :func:`compare` lets through; the module docstring gives the reasons."""

    atol: int = 2             # levels of 255 a channel may differ without the pixel being off
    max_off: int = 8          # off pixels allowed in the whole image (absolute, not a share)
    max_cluster: int = 4      # largest 8-connected group of off pixels allowed
    max_diff: int = 24        # largest per-channel difference allowed anywhere, levels
    max_bias: float = 0.75    # largest |mean signed difference| of a channel, levels


DEFAULT = Tolerance()


@dataclass(frozen=True)
class Comparison:
    """The numbers :func:`compare` measured, and whether they are within ``tolerance``."""

    tolerance: Tolerance
    rms: float                                  # over all channels, levels
    off: int                                    # pixels with any channel off by > atol
    largest_cluster: int                        # pixels in the largest 8-connected off group
    cluster_box: tuple[int, int, int, int] | None   # its (x0, y0, x1, y1), inclusive
    max_diff: int                               # largest per-channel difference, levels
    max_diff_at: tuple[int, int]                # (x, y) of one pixel with that difference
    bias: tuple[float, ...] = field(default=())  # mean signed difference per channel, levels

    def failures(self) -> list[str]:
        """One line per violated rule (empty when the images match)."""
        t, out = self.tolerance, []
        if self.off > t.max_off:
            out.append(f"{self.off} pixels off by > {t.atol} (allowed {t.max_off})")
        if self.largest_cluster > t.max_cluster:
            out.append(f"a cluster of {self.largest_cluster} off pixels at x, y "
                       f"{self.cluster_box} (allowed {t.max_cluster})")
        if self.max_diff > t.max_diff:
            out.append(f"a difference of {self.max_diff} levels at x, y {self.max_diff_at} "
                       f"(allowed {t.max_diff})")
        worst_bias = max((abs(b) for b in self.bias), default=0.0)
        if worst_bias > t.max_bias:
            out.append(f"mean shift {worst_bias:.3f} levels in a channel (allowed {t.max_bias})")
        return out

    @property
    def ok(self) -> bool:
        """True when every rule holds."""
        return not self.failures()

    def summary(self) -> str:
        """The measured numbers on one line."""
        bias = ", ".join(f"{b:+.3f}" for b in self.bias)
        return (f"RMS {self.rms:.3f}, {self.off} px off by > {self.tolerance.atol}, largest "
                f"cluster {self.largest_cluster} px, max diff {self.max_diff} at "
                f"{self.max_diff_at}, bias [{bias}]")


def compare(actual: np.ndarray, expected: np.ndarray, tolerance: Tolerance = DEFAULT
            ) -> Comparison:
    """Measure ``actual`` against ``expected`` (same-shape (H, W, C) or (H, W) uint8 arrays)."""
    if actual.shape != expected.shape:
        raise ValueError(f"shapes differ: {actual.shape} != {expected.shape}")
    signed = actual.astype(np.int16) - expected.astype(np.int16)
    if signed.ndim == 2:
        signed = signed[..., None]
    diff = np.abs(signed)
    per_pixel = diff.max(axis=-1)
    mask = per_pixel > tolerance.atol
    size, box = largest_cluster(mask)
    y, x = np.unravel_index(int(np.argmax(per_pixel)), per_pixel.shape)
    return Comparison(
        tolerance=tolerance,
        rms=float(np.sqrt(np.mean(diff.astype(np.float64) ** 2))),
        off=int(mask.sum()),
        largest_cluster=size,
        cluster_box=box,
        max_diff=int(per_pixel.max(initial=0)),
        max_diff_at=(int(x), int(y)),
        bias=tuple(float(m) for m in signed.reshape(-1, signed.shape[-1]).mean(axis=0)))


def largest_cluster(mask: np.ndarray) -> tuple[int, tuple[int, int, int, int] | None]:
    """Size and inclusive box (x0, y0, x1, y1) of the largest 8-connected group of True in a
    2-D mask ((0, None) when there is none).

    Union-find over horizontal runs: a run joins each run in the row above that it overlaps or
    touches diagonally. Work grows with the number of runs, not pixels (no scipy needed).
    """
    runs: list[tuple[int, int, int]] = []        # (y, x0, x1) inclusive, row-major order
    row_start: list[int] = []                    # index in runs of each row's first run
    for y, row in enumerate(np.asarray(mask, dtype=bool)):
        row_start.append(len(runs))
        edges = np.flatnonzero(np.diff(np.concatenate(([0], row.view(np.int8), [0]))))
        runs.extend((y, int(a), int(b) - 1) for a, b in zip(edges[::2], edges[1::2],
                                                             strict=True))
    row_start.append(len(runs))
    if not runs:
        return 0, None
    parent = list(range(len(runs)))

    def root(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for y in range(1, len(row_start) - 1):
        above = row_start[y - 1]
        for i in range(row_start[y], row_start[y + 1]):
            _, x0, x1 = runs[i]
            while above < row_start[y] and runs[above][2] < x0 - 1:
                above += 1                       # runs above that end left of this one
            j = above
            while j < row_start[y] and runs[j][1] <= x1 + 1:
                parent[root(i)] = root(j)
                j += 1
    sizes: dict[int, list[int]] = {}             # root -> [size, x0, y0, x1, y1]
    for i, (y, x0, x1) in enumerate(runs):
        s = sizes.setdefault(root(i), [0, x0, y, x1, y])
        s[0] += x1 - x0 + 1
        s[1], s[2], s[3], s[4] = min(s[1], x0), min(s[2], y), max(s[3], x1), max(s[4], y)
    size, *box = max(sizes.values())
    return size, (box[0], box[1], box[2], box[3])


def check_golden(name: str, actual: np.ndarray, renderer: str, update: bool,
                 tolerance: Tolerance = DEFAULT) -> Comparison | None:
    """Assert ``actual`` (H, W, 3 uint8) matches golden ``name`` (or rewrite it on update).

    Returns the :class:`Comparison` when it passed (None after a rewrite).
    """
    path = GOLDEN / f"{name}.png"
    if update:
        GOLDEN.mkdir(exist_ok=True)
        Image.fromarray(actual).save(path)
        (GOLDEN / f"{name}.renderer.txt").write_text(renderer + "\n")
        print(f"golden {name}: rewritten from {renderer} - look at {path} before committing")
        return None
    if not path.exists():
        pytest.fail(f"golden {path} missing: render it with `pytest --update-goldens`, "
                    "look at it, commit it")
    expected = np.asarray(Image.open(path).convert("RGB"))
    if expected.shape != actual.shape:
        _write_failure(name, actual, expected)
        pytest.fail(f"golden {name}: size {actual.shape[1]}x{actual.shape[0]} != "
                    f"{expected.shape[1]}x{expected.shape[0]}")
    result = compare(actual, expected, tolerance)
    print(f"golden {name}: {result.summary()}")
    if not result.ok:
        _write_failure(name, actual, expected)
        made_by = GOLDEN / f"{name}.renderer.txt"
        origin = made_by.read_text().strip() if made_by.exists() else "unknown renderer"
        pytest.fail(f"golden {name}: " + "; ".join(result.failures())
                    + f"; {result.summary()}; golden from {origin}, this run {renderer}; "
                    f"images in {FAILED}")
    return result


def _write_failure(name: str, actual: np.ndarray, expected: np.ndarray) -> None:
    FAILED.mkdir(exist_ok=True)
    Image.fromarray(actual).save(FAILED / f"{name}.actual.png")
    Image.fromarray(expected).save(FAILED / f"{name}.expected.png")
    if actual.shape == expected.shape:
        diff = np.abs(actual.astype(np.int16) - expected.astype(np.int16)) * DIFF_GAIN
        Image.fromarray(np.clip(diff, 0, 255).astype(np.uint8)).save(FAILED / f"{name}.diff.png")
