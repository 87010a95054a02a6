"""The golden rules: compare a rendered 8-bit image with the one it should equal (no GL, no files).

Built to see compact features of a few pixels (the sky golden's sun disc is 42 of 36 864
pixels) while tolerating rounding. ``d = |actual - expected|`` per channel, in levels of 255; a
pixel is *off* when any channel has ``d > atol``. The images match when all five rules hold
(defaults, :data:`DEFAULT`):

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
The project's ``tests/test_golden_harness.py`` keeps the disc and 3 px mutations as tests.

**Another renderer** (:data:`CROSS_DRIVER`). :data:`DEFAULT` is for a golden made by the same
renderer (the same ``GL_RENDERER`` string), which in practice renders bit for bit alike. A
golden made on another driver or GPU differs by more than rounding, for reasons the GL and GLSL
specifications allow; no second GL 4 driver was at hand, so these margins are reasoned from the
specifications, not measured:

* ``atol = 4``: the 2 levels above, plus 1 because two drivers may round float -> unorm8 in
  opposite directions (each "nearest preferred", either neighbour allowed), plus 1 for
  dithering (``GL_DITHER`` is on by default and its pattern is the driver's own).
* ``max_off = 64``: pixels whose centre lies within the vertex snapping of an edge take the
  other side of it. GL asks only for ``GL_SUBPIXEL_BITS`` >= 4 (a 1/16 px grid, so edges move by
  up to 1/32 px), which flips about 1 pixel per 32 px of hard edge; 64 is ~2000 px of silhouette
  at 256x144 (0.17 % of the pixels). Still absolute: a feature's size does not grow with the
  image. Larger images with long hard edges may need their own :class:`Tolerance`.
* ``max_cluster = 8``: those flips along a shallow edge are runs (1/32 px over a slope of 1/256
  is 8 px); 8 is the largest allowance under which a 3x3 feature changed, added, removed or
  moved (one cluster of 9) still fails.
* ``max_diff = 255`` (the rule off): a pixel flipped across an edge, a depth tie, a ray-march
  hit threshold or a NaN (whose handling GLSL leaves undefined) takes its neighbour's colour,
  which differs by the edge's whole contrast, so no bound below 255 is sound. Features are left
  to the count and cluster rules; a single wrong pixel passes across drivers.
* ``max_bias = 1.25``: two drivers rounding unorm8 in opposite directions are up to 1 level
  apart on average (twice the 0.5 above), plus the same 0.25 for noise.

:func:`compare` measures; :class:`Comparison` holds the figures (RMS, the off count, the
largest cluster and its box, the largest difference and its pixel, the bias per channel) and
says which rules failed.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field, fields

import numpy as np

__all__ = ["CROSS_DRIVER", "DEFAULT", "Comparison", "Tolerance", "check_image", "compare",
           "largest_cluster"]


@dataclass(frozen=True)
class Tolerance:
    """What :func:`compare` lets through, in levels of 255 and pixels (the module docstring
    gives the reason for each default). Every value must be a number >= 0; ``ValueError``
    otherwise."""

    atol: int = 2             # levels a channel may differ without the pixel being off
    max_off: int = 8          # off pixels allowed in the whole image (absolute, not a share)
    max_cluster: int = 4      # largest 8-connected group of off pixels allowed
    max_diff: int = 24        # largest per-channel difference allowed anywhere, levels
    max_bias: float = 0.75    # largest |mean signed difference| of a channel, levels

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if (isinstance(value, bool) or not isinstance(value, numbers.Real)
                    or not math.isfinite(value) or value < 0):
                raise ValueError(f"Tolerance.{f.name} must be a finite number >= 0, "
                                 f"got {value!r}")


DEFAULT = Tolerance()
"""The rules for a golden made by the same renderer (module docstring: the reasons)."""

CROSS_DRIVER = Tolerance(atol=4, max_off=64, max_cluster=8, max_diff=255, max_bias=1.25)
"""The margins for a golden made by another renderer (module docstring: the reasons)."""


@dataclass(frozen=True)
class Comparison:
    """The figures :func:`compare` measured, and whether they are within ``tolerance``.

    ``note`` is what a caller adds to :meth:`summary` (e.g. that the golden was made by another
    renderer and which margins were used)."""

    tolerance: Tolerance
    rms: float                                  # over all channels, levels
    off: int                                    # pixels with any channel off by > atol
    largest_cluster: int                        # pixels in the largest 8-connected off group
    cluster_box: tuple[int, int, int, int] | None   # its (x0, y0, x1, y1), inclusive
    max_diff: int                               # largest per-channel difference, levels
    max_diff_at: tuple[int, int]                # (x, y) of one pixel with that difference
    bias: tuple[float, ...] = field(default=())  # mean signed difference per channel, levels
    note: str = ""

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
        """The measured figures on one line (and the note, when there is one)."""
        bias = ", ".join(f"{b:+.3f}" for b in self.bias)
        box = "" if self.cluster_box is None else f" at {self.cluster_box}"
        line = (f"RMS {self.rms:.3f}, {self.off} px off by > {self.tolerance.atol}, largest "
                f"cluster {self.largest_cluster} px{box}, max diff {self.max_diff} at "
                f"{self.max_diff_at}, bias [{bias}]")
        return f"{line}; {self.note}" if self.note else line


def check_image(image: object, what: str = "image") -> np.ndarray:
    """``image`` itself when it is a non-empty (H, W) or (H, W, C) uint8 numpy array; otherwise
    ``ValueError`` naming ``what`` and what it got, on one line."""
    if not isinstance(image, np.ndarray):
        raise ValueError(f"{what}: expected a (H, W) or (H, W, C) uint8 numpy array, "
                         f"got {type(image).__name__}")
    if image.dtype != np.uint8 or image.ndim not in (2, 3) or 0 in image.shape:
        raise ValueError(f"{what}: expected a non-empty (H, W) or (H, W, C) uint8 array, got "
                         f"{image.dtype} {image.shape}")
    return image


def compare(actual: np.ndarray, expected: np.ndarray, tolerance: Tolerance | None = None
            ) -> Comparison:
    """Measure ``actual`` against ``expected``: same-shape (H, W) or (H, W, C) uint8 arrays,
    ``ValueError`` (one line) otherwise. ``tolerance`` defaults to :data:`DEFAULT`."""
    check_image(actual, "actual")
    check_image(expected, "expected")
    if actual.shape != expected.shape:
        raise ValueError(f"shapes differ: actual {actual.shape} != expected {expected.shape}")
    tolerance = DEFAULT if tolerance is None else tolerance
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
    2-D mask ((0, None) when there is none; ``ValueError`` when ``mask`` is not 2-D).

    Union-find over horizontal runs: a run joins each run in the row above that it overlaps or
    touches diagonally. Work grows with the number of runs, not pixels (no scipy needed).
    """
    mask = np.asarray(mask, dtype=bool)
    if mask.ndim != 2:
        raise ValueError(f"largest_cluster: expected a 2-D mask, got shape {mask.shape}")
    runs: list[tuple[int, int, int]] = []        # (y, x0, x1) inclusive, row-major order
    row_start: list[int] = []                    # index in runs of each row's first run
    for y, row in enumerate(mask):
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
