"""``noisefx bench noise``: samples per second of every noise function on this renderer.

For each function and hash back-end, on two point sets of W x H points each - a regular grid
(``START`` + ``STEP`` spacing, ~57 points per lattice unit, as noise images sample) and random
points (uniform in ``RANDOM_BOX`` per axis, as particles sample):

* **GPU grid**: the pass that makes the grid points from the pixel position, wall clock around
  ``ctx.finish()``, median of ``repeats`` runs;
* **GPU points**: the sampler's pass over the random points read from a float32 texture
  (transfer excluded), and the transfer it needs (packing + upload + readback + unpacking, per
  million points), measured separately;
* **numpy twin**: the float64 reference on the first ``twin_points`` random points;
* **peer**: pyfastnoiselite (the optional ``bench`` extra), where it has a comparable function,
  on the same grid points and on the same random points as float32 - single-threaded C, one
  call over all points. Its speed depends on the points (coherent grid points predict its
  branches well: ~2x faster than random ones); ours does not, so both ratios are reported.

GPU timer queries are not used: on llvmpipe they report far less time than the work takes.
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

from app.noise import reference
from app.noise.grid import GridSampler, grid_points
from app.noise.registry import REGISTRY, get
from app.noise.sampler import NoiseSampler

GRID = (2048, 1024)
START = (0.37, -11.3, 5.25, 1.5)      # away from lattice planes, arbitrary
STEP = (0.0173, 0.0191)               # ~57 samples per lattice unit
RANDOM_BOX = (-100.0, 100.0)          # random points: uniform per axis (seeded)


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

    @property
    def ratio(self) -> float:
        """GPU grid samples/s over the peer's on the same grid points (nan: no peer)."""
        return self.gpu_grid / self.peer_rate

    @property
    def ratio_points(self) -> float:
        """GPU points samples/s over the peer's on the same random points (nan: no peer)."""
        return self.gpu_points / self.peer_random_rate


@dataclass(frozen=True)
class BenchReport:
    renderer: str
    grid: tuple[int, int]
    rows: list[BenchRow]

    def as_json(self) -> dict[str, Any]:
        return {"renderer": self.renderer, "grid": list(self.grid),
                "rows": [{**asdict(r), "ratio_gpu_grid_to_peer": r.ratio,
                          "ratio_gpu_points_to_peer": r.ratio_points} for r in self.rows]}


def _peer(name: str) -> tuple[str, Callable[[np.ndarray], np.ndarray]] | None:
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


def _columns(points: np.ndarray) -> np.ndarray:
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
            peer = _peer(name)
            peer_rate = peer_random = float("nan")
            if peer is not None:
                cols = [_columns(pts) for pts in (points, randoms)]
                peer_rate, peer_random = (_median_rate(c.shape[1], partial(peer[1], c), repeats)
                                          for c in cols)
            for h in hashes:
                if progress:
                    progress(f"{name} hash {h}")
                g = grids.time(fn, grid, START, STEP, repeats=repeats, hash=h)["samples_per_s"]
                pts = sampler.time_evaluate(fn, randoms, repeats=repeats, hash=h)
                moved = sampler.time_transfer(randoms, fn.out)
                transfer = moved["seconds"] / moved["samples"]
                sub = randoms[:twin_points].astype(np.float64)
                twin = _median_rate(
                    len(sub), lambda f=name, p=sub, h=h: reference.evaluate(f, p, hash=h), 1)
                rows.append(BenchRow(name, h, g, pts["samples_per_s"], transfer * 1e9, twin,
                                     peer[0] if peer else "", peer_rate, peer_random))
    finally:
        grids.release()
        sampler.release()
    return BenchReport(str(ctx.info["GL_RENDERER"]), grid, rows)


def table(report: BenchReport) -> str:
    """Markdown table of the report, rates in millions of samples per second."""
    w, h = report.grid
    lines = [f"Renderer: {report.renderer}; {w}x{h} = {w * h / 1e6:.1f} M points per pass; "
             "M samples/s (median); grid ratio = GPU grid / peer on the grid points, points "
             "ratio = GPU points / peer on the random points.", "",
             "| function | hash | GPU grid | GPU points | transfer ms/M | numpy twin | peer | "
             "peer grid | peer points | grid ratio | points ratio |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in report.rows:
        peer = (f"{r.peer} | {r.peer_rate / 1e6:.1f} | {r.peer_random_rate / 1e6:.1f} | "
                f"{r.ratio:.1f}x | {r.ratio_points:.1f}x" if r.peer else "- | - | - | - | -")
        lines.append(f"| {r.name} | {r.hash} | {r.gpu_grid / 1e6:.1f} | {r.gpu_points / 1e6:.1f}"
                     f" | {r.transfer_ms_per_m:.1f} | {r.twin / 1e6:.2f} | {peer} |")
    return "\n".join(lines)
