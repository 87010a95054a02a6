"""``noisefx bench noise``: samples per second of every noise function on this renderer.

For each function and hash back-end, on two point sets of W x H points each - a regular grid
(``START`` + ``STEP`` spacing, ~57 points per lattice unit, as noise images sample) and random
points (uniform in ``RANDOM_BOX`` per axis, as particles sample):

* **GPU grid**: the pass that makes the grid points from the pixel position, wall clock around
  ``ctx.finish()``, median of ``repeats`` runs;
* **GPU points**: the sampler's pass over the random points read from a float32 texture
  (transfer excluded), and the transfer it needs (upload + readback + float64 result, per
  million points), measured separately;
* **GPU end-to-end**: ``NoiseSampler.evaluate`` on the random points (float32 (N, dim) in,
  float64 out), uploads and readbacks included, median of ``repeats`` calls - what a Python
  caller gets;
* **numpy twin**: the float64 reference on the first ``twin_points`` random points;
* **peer**: pyfastnoiselite (the optional ``bench`` extra), where it has a comparable function,
  on the same grid points and on the same random points as float32 - single-threaded C, one
  call over all points. Its speed depends on the points (coherent grid points predict its
  branches well: ~2x faster than random ones); ours does not, so both ratios are reported.

GPU timer queries are not used: on llvmpipe they report far less time than the work takes.

:func:`end_to_end_target` measures the issue's Python-path target alone: simplex3 on
``TARGET_POINTS`` random points in ``TARGET_BOX`` per axis with the sampler's default hash,
end-to-end, against the peer on the same points in the same run.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from functools import partial
from typing import Any

import moderngl
import numpy as np

from noisefx.noise import reference
from noisefx.noise.grid import GridSampler, grid_points
from noisefx.noise.params import DEFAULT_HASH
from noisefx.noise.registry import REGISTRY, get
from noisefx.noise.sampler import NoiseSampler

GRID = (2048, 1024)
START = (0.37, -11.3, 5.25, 1.5)      # away from lattice planes, arbitrary
STEP = (0.0173, 0.0191)               # ~57 samples per lattice unit
RANDOM_BOX = (-100.0, 100.0)          # random points: uniform per axis (seeded)
TARGET_POINTS = 4 * 2**20              # end_to_end_target: 4 Mi points
TARGET_BOX = (0.0, 200.0)              # ... uniform in [0, 200) per axis
TARGET_RATIO = 4.0                     # ... end-to-end >= 4x the peer


@dataclass(frozen=True)
class BenchRow:
    name: str
    hash: int
    gpu_grid: float          # samples/s, grid points
    gpu_points: float        # samples/s, pass only, random points
    transfer_ms_per_m: float  # upload + readback per million points, ms
    twin: float              # samples/s
    peer: str                # peer function, "" when none
    peer_rate: float         # samples/s on the grid points (nan when none)
    peer_random_rate: float  # samples/s on the random points (nan when none)
    gpu_end_to_end: float = float("nan")  # samples/s of evaluate on the random points

    @property
    def ratio(self) -> float:
        """GPU grid samples/s over the peer's on the same grid points (nan: no peer)."""
        return self.gpu_grid / self.peer_rate

    @property
    def ratio_points(self) -> float:
        """GPU points samples/s over the peer's on the same random points (nan: no peer)."""
        return self.gpu_points / self.peer_random_rate

    @property
    def ratio_end_to_end(self) -> float:
        """GPU end-to-end samples/s over the peer's on the same random points (nan: no peer)."""
        return self.gpu_end_to_end / self.peer_random_rate


@dataclass(frozen=True)
class BenchReport:
    renderer: str
    grid: tuple[int, int]
    rows: list[BenchRow]

    def as_json(self) -> dict[str, Any]:
        return {"renderer": self.renderer, "grid": list(self.grid),
                "rows": [{**asdict(r), "ratio_gpu_grid_to_peer": r.ratio,
                          "ratio_gpu_points_to_peer": r.ratio_points,
                          "ratio_gpu_end_to_end_to_peer": r.ratio_end_to_end}
                         for r in self.rows]}


def peer_function(name: str) -> tuple[str, Callable[[np.ndarray], np.ndarray]] | None:
    """pyfastnoiselite's closest function to ``name``: (label, f(coords (dim, N) float32))."""
    try:
        from pyfastnoiselite.pyfastnoiselite import FastNoiseLite, FractalType, NoiseType
    except ImportError:
        return None
    kinds = {"simplex2": ("OpenSimplex2 2D", NoiseType.NoiseType_OpenSimplex2, False),
             "simplex3": ("OpenSimplex2 3D", NoiseType.NoiseType_OpenSimplex2, False),
             "perlin3_improved": ("Perlin 3D", NoiseType.NoiseType_Perlin, False),
             "perlin3_classic": ("Perlin 3D", NoiseType.NoiseType_Perlin, False),
             "fbm3": ("OpenSimplex2 3D FBm x5", NoiseType.NoiseType_OpenSimplex2, True)}
    if name not in kinds:
        return None
    label, kind, fractal = kinds[name]
    noise = FastNoiseLite(1337)
    noise.noise_type = kind
    noise.frequency = 1.0
    if fractal:
        noise.fractal_type = FractalType.FractalType_FBm
        noise.fractal_octaves = 5
        noise.fractal_lacunarity = 2.0
        noise.fractal_gain = 0.5
    return label, noise.gen_from_coords


def peer_columns(points: np.ndarray) -> np.ndarray:
    """(dim, N) contiguous float32: the layout pyfastnoiselite's gen_from_coords takes."""
    return np.ascontiguousarray(points.T.astype(np.float32))


def _median_rate(n: int, work: Callable[[], object], repeats: int) -> float:
    times = []
    for _ in range(max(1, repeats)):
        t0 = time.perf_counter()
        work()
        times.append(time.perf_counter() - t0)
    return n / statistics.median(times)


def bench(ctx: moderngl.Context, names: Sequence[str] | None = None,
          hashes: Sequence[int] = (1, 2, 3), grid: tuple[int, int] = GRID,
          twin_points: int = 100_000, repeats: int = 5,
          progress: Callable[[str], None] | None = None) -> BenchReport:
    """Measure every (function, back-end); see the module docstring."""
    sampler = NoiseSampler(ctx)
    grids = GridSampler(sampler)
    rows = []
    rng = np.random.default_rng(2026)
    try:
        for name in names or list(REGISTRY):
            fn = get(name)
            points = grid_points(fn.dim, grid, START, STEP)
            randoms = rng.uniform(*RANDOM_BOX, (len(points), fn.dim)).astype(np.float32)
            peer = peer_function(name)
            peer_rate = peer_random = float("nan")
            if peer is not None:
                cols = [peer_columns(pts) for pts in (points, randoms)]
                peer_rate, peer_random = (_median_rate(c.shape[1], partial(peer[1], c), repeats)
                                          for c in cols)
            for h in hashes:
                if progress:
                    progress(f"{name} hash {h}")
                g = grids.time(fn, grid, START, STEP, repeats=repeats, hash=h)["samples_per_s"]
                pts = sampler.time_evaluate(fn, randoms, repeats=repeats, hash=h)
                moved = sampler.time_transfer(randoms, fn.out)
                transfer = moved["seconds"] / moved["samples"]
                e2e = sampler.time_end_to_end(fn, randoms, repeats=repeats, hash=h)
                sub = randoms[:twin_points].astype(np.float64)
                twin = _median_rate(
                    len(sub), lambda f=name, p=sub, h=h: reference.evaluate(f, p, hash=h), 1)
                rows.append(BenchRow(name, h, g, pts["samples_per_s"], transfer * 1e9, twin,
                                     peer[0] if peer else "", peer_rate, peer_random,
                                     e2e["samples_per_s"]))
    finally:
        grids.release()
        sampler.release()
    return BenchReport(str(ctx.info["GL_RENDERER"]), grid, rows)


def table(report: BenchReport) -> str:
    """Markdown table of the report, rates in millions of samples per second."""
    w, h = report.grid
    lines = [f"Renderer: {report.renderer}; {w}x{h} = {w * h / 1e6:.1f} M points per pass; "
             "M samples/s (median); grid ratio = GPU grid / peer on the grid points, points "
             "ratio = GPU points / peer on the random points, end-to-end ratio = GPU "
             "end-to-end (evaluate: transfers and float64 result included) / peer on the "
             "random points.", "",
             "| function | hash | GPU grid | GPU points | transfer ms/M | GPU end-to-end | "
             "numpy twin | peer | peer grid | peer points | grid ratio | points ratio | "
             "end-to-end ratio |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in report.rows:
        peer = (f"{r.peer} | {r.peer_rate / 1e6:.1f} | {r.peer_random_rate / 1e6:.1f} | "
                f"{r.ratio:.1f}x | {r.ratio_points:.1f}x | {r.ratio_end_to_end:.1f}x"
                if r.peer else "- | - | - | - | - | -")
        lines.append(f"| {r.name} | {r.hash} | {r.gpu_grid / 1e6:.1f} | {r.gpu_points / 1e6:.1f}"
                     f" | {r.transfer_ms_per_m:.1f} | {r.gpu_end_to_end / 1e6:.1f}"
                     f" | {r.twin / 1e6:.2f} | {peer} |")
    return "\n".join(lines)


def end_to_end_target(ctx: moderngl.Context, repeats: int = 3, seed: int = 2026
                      ) -> dict[str, Any]:
    """The issue's Python-path target, measured: simplex3 through ``NoiseSampler.evaluate``
    (default hash, float32 (N, 3) points in, float64 out, transfers included) on
    ``TARGET_POINTS`` seeded random points in ``TARGET_BOX`` per axis, against the peer's
    OpenSimplex2 3D ``gen_from_coords`` on the same points (float32 (3, N), prepared before
    timing).

    ``repeats`` rounds, each one end-to-end call (after the sampler's warm-up) then one peer
    call, so both see the same machine; medians. Also reports the GPU pass alone and the
    transfer (first chunk), and end-to-end with float32 results. Keys: renderer, function,
    hash, points, repeats, gpu_pass, transfer_ms_per_m, end_to_end, end_to_end_float32, peer,
    peer_rate, ratio (end_to_end / peer_rate), target_ratio, met; rates in samples/s. Without
    pyfastnoiselite peer is "" and peer_rate, ratio nan.
    """
    name = "simplex3"
    top = np.nextafter(np.float32(TARGET_BOX[1]), np.float32(0))   # float32 rounding: < 200
    points = np.minimum(np.random.default_rng(seed).uniform(*TARGET_BOX, (TARGET_POINTS, 3))
                        .astype(np.float32), top)
    peer = peer_function(name)
    cols = peer_columns(points) if peer is not None else None
    sampler = NoiseSampler(ctx)
    e2e, e2e32, peer_times = [], [], []
    try:
        for _ in range(max(1, repeats)):
            e2e.append(sampler.time_end_to_end(name, points, repeats=1)["seconds"])
            e2e32.append(sampler.time_end_to_end(name, points, repeats=1,
                                                 dtype=np.float32)["seconds"])
            if peer is not None:
                t0 = time.perf_counter()
                peer[1](cols)
                peer_times.append(time.perf_counter() - t0)
        gpu = sampler.time_evaluate(name, points, repeats=max(3, repeats))
        moved = sampler.time_transfer(points, 1, repeats=max(3, repeats))
    finally:
        sampler.release()
    n = float(TARGET_POINTS)
    rate = n / statistics.median(e2e)
    peer_rate = n / statistics.median(peer_times) if peer_times else float("nan")
    ratio = rate / peer_rate
    return {"renderer": str(ctx.info["GL_RENDERER"]), "function": name, "hash": DEFAULT_HASH,
            "points": TARGET_POINTS, "repeats": max(1, repeats),
            "gpu_pass": gpu["samples_per_s"],
            "transfer_ms_per_m": moved["seconds"] / moved["samples"] * 1e9,
            "end_to_end": rate, "end_to_end_float32": n / statistics.median(e2e32),
            "peer": peer[0] if peer else "", "peer_rate": peer_rate, "ratio": ratio,
            "target_ratio": TARGET_RATIO, "met": bool(ratio >= TARGET_RATIO)}
