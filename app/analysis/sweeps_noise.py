"""The noise library's sweeps: ``noise-precision`` and ``noise-speed`` (see their docs below).

The study harness finds them through :data:`noisefx.analysis.studies.OWN_MODULES` (this
module's ``SWEEPS``).
"""

from __future__ import annotations

import inspect
import math
import statistics
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from noisefx.analysis import bench_noise
from noisefx.analysis.bench_noise import RANDOM_BOX, START, STEP, peer_columns, peer_function
from noisefx.analysis.precision import DEFAULT_FUNCTIONS, MAGNITUDES, POINTS, measure
from noisefx.gl.timing import WARMUP_S, time_gpu
from noisefx.noise import reference
from noisefx.noise.grid import GridSampler, grid_points
from noisefx.noise.registry import REGISTRY, get
from noisefx.noise.sampler import NoiseSampler
from noisefx.study.harness import Case, Row, Session, Sweep

MI = 2**20

# -- noise-precision ---------------------------------------------------------------------------

PRECISION_SEED: int = inspect.signature(measure).parameters["seed"].default  # bench's seed
PRECISION_FULL: dict[str, Any] = {"functions": DEFAULT_FUNCTIONS, "hashes": (1, 2),
                                  "magnitudes": MAGNITUDES, "points": POINTS, "repeats": 5}
PRECISION_QUICK: dict[str, Any] = {"functions": ("simplex3", "fbm3"), "hashes": (1,),
                                   "magnitudes": (1e2, 1e5, 1e9), "points": 2000, "repeats": 3}


class _TimedSampler:
    """A :class:`NoiseSampler` stand-in for :func:`measure` that also times each evaluation.

    Each ``evaluate`` call returns the sampler's first result (so the figures are exactly
    ``measure``'s) and then appends the median wall time of ``repeats`` further identical calls
    (each ended by ``ctx.finish()``) to :attr:`seconds`; the first call, which builds the
    program, is not timed.
    """

    def __init__(self, sampler: Any, ctx: Any, repeats: int) -> None:
        self.sampler, self.ctx, self.repeats = sampler, ctx, repeats
        self.seconds: list[float] = []

    def evaluate(self, name: str, points: np.ndarray, **params: Any) -> np.ndarray:

        values = self.sampler.evaluate(name, points, **params)
        times = time_gpu(self.ctx, lambda: self.sampler.evaluate(name, points, **params),
                         repeats=self.repeats, warmup=0)
        self.seconds.append(statistics.median(times))
        return values


def _sampler(session: Session) -> Any:

    return session.cached("sampler", lambda: NoiseSampler(session.ctx), NoiseSampler.release)


def _precision_cases(quick: bool) -> list[Case]:
    s = PRECISION_QUICK if quick else PRECISION_FULL
    return [Case(name, {**s, "function": name}) for name in s["functions"]]


def _run_precision(session: Session, case: Case) -> list[Row]:
    s = case.settings
    # one random stream for the whole run, drawn in bench precision's order (functions, then
    # hashes, then magnitudes): the clusters - and so the figures - are bench precision's
    rng = session.cached("rng", lambda: np.random.default_rng(PRECISION_SEED))
    timed = _TimedSampler(_sampler(session), session.ctx, s["repeats"])
    measured = measure(timed, [s["function"]], s["hashes"], s["magnitudes"], s["points"],
                       seed=rng)   # default_rng(generator) continues that generator
    assert len(timed.seconds) == 2 * len(measured)   # measure: naive, then far-origin per row
    rows = []
    for k, r in enumerate(measured):
        for path, error, seconds in (("naive", r.naive, timed.seconds[2 * k]),
                                     ("far-origin", r.safe, timed.seconds[2 * k + 1])):
            rows.append(Row(f"{r.name} h{r.hash} {r.magnitude:.0e} {path}",
                            {"function": r.name, "hash": r.hash, "magnitude": r.magnitude,
                             "path": path}, seconds, error, {"points": s["points"]}))
    return rows


PRECISION_SWEEP = Sweep(
    name="noise-precision",
    doc="max |GPU - float64| at |x| = 1e2..1e9, raw float32 vs the far-origin path",
    cases=_precision_cases,
    run=_run_precision,
    time_label="seconds of NoiseSampler.evaluate on one cluster (median)",
    error_label="max |GPU - float64| over the cluster",
    columns=("points",),
    group_by="path",
    front_by="function",
    plot_x=("magnitude", "|x|: coordinate magnitude of the cluster's centre (each axis "
                         "0.5..1 times it)"),
    size=lambda quick: f"{(PRECISION_QUICK if quick else PRECISION_FULL)['points']:,} points "
                       "per cluster",
    notes=("One row per function, hash back-end, magnitude and path: a cluster of `points` "
           "points within +-4 lattice units of a random centre of that magnitude "
           "(noisefx.analysis.precision.measure, the same seed and random stream as `noisefx bench "
           "precision`, so the errors are that command's for the same functions and hashes). "
           "Time: median wall time of `NoiseSampler.evaluate` on the cluster - upload, pass, "
           "readback, and for far-origin the float64 origin split on the CPU - after a first "
           "untimed call that also builds the program. Full: 7 functions x hashes 1,2 x 8 "
           "magnitudes, 20000 points; --quick: simplex3, fbm3 x hash 1 x 1e2, 1e5, 1e9, "
           "2000 points. `pareto` marks each function's own front (one per function: the "
           "functions compute different things, so one front across them would keep only the "
           "cheapest function's rows)."),
)

# -- noise-speed -------------------------------------------------------------------------------

SPEED_FULL: dict[str, Any] = {"functions": None, "hashes": (1, 2, 3), "grid": (2048, 1024),
                              "repeats": 5, "error_points": 65536}
SPEED_QUICK: dict[str, Any] = {"functions": ("simplex3",), "hashes": (1, 2, 3),
                               "grid": (512, 256), "repeats": 3, "error_points": 16384}
TARGET_FUNCTION = "simplex3"
TARGET_POINTS = 4 * MI
TARGET_BOX = (0.0, 200.0)
TARGET_REPEATS = 3
TARGET_SEED = 2026
RANDOM_SEED = 2026
GPU_PATHS = ("gpu-grid", "gpu-points", "end-to-end")


def _speed_cases(quick: bool) -> list[Case]:

    s = SPEED_QUICK if quick else SPEED_FULL
    cases = [Case(f"target {TARGET_FUNCTION} end-to-end {TARGET_POINTS // MI}Mi vs peer",
                  {"path": "target"})]
    for name in s["functions"] or list(REGISTRY):
        fn = REGISTRY[name]
        if peer_function(name) is not None:
            cases += [Case(f"{name} {path}", {**s, "function": name, "path": path})
                      for path in ("peer-grid", "peer-points")]
        cases += [Case(f"{name} h{h} {path}", {**s, "function": name, "hash": h, "path": path})
                  for h in s["hashes"] if h in fn.hashes for path in GPU_PATHS]
    return cases


def _median_seconds(work: Callable[[], object], repeats: int) -> float:
    """Median wall seconds of ``work`` (CPU work: no GL), after one untimed call."""
    work()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        work()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def _max_error(values: np.ndarray, name: str, points: np.ndarray, **params: Any) -> float:
    """max |values - twin| over all components (points as the GPU saw them, in float64)."""

    ref = reference.evaluate(name, np.asarray(points, dtype=np.float64), **params)
    n = len(ref)
    return float(np.max(np.abs(np.asarray(values).reshape(n, -1) - ref.reshape(n, -1))))


def default_hash(sampler: Any) -> int:
    """The back-end ``sampler.evaluate`` uses when no ``hash`` is given (found by comparing
    its simplex3 values with each back-end's twin: they differ by O(1), the match by ~1e-6)."""

    pts = np.random.default_rng(1).uniform(-50, 50, (256, 3)).astype(np.float32)
    got = sampler.evaluate("simplex3", pts)
    for h in get("simplex3").hashes:
        if _max_error(got, "simplex3", pts, hash=h) < 1e-3:
            return h
    raise RuntimeError("the sampler's default hash matches no back-end's twin")


def _points(session: Session, dim: int, n: int) -> np.ndarray:
    """The run's random points: uniform in bench_noise.RANDOM_BOX, float32, seeded per dim."""

    def make() -> np.ndarray:
        rng = np.random.default_rng([RANDOM_SEED, dim])
        return rng.uniform(*RANDOM_BOX, (n, dim)).astype(np.float32)

    return session.cached(f"points:{dim}:{n}", make)


def _speed_row(case: Case, seconds: float, n: int, error: float, error_points: int,
               **extra: Any) -> Row:
    s = case.settings
    settings = {"function": s["function"], "hash": s.get("hash", ""), "path": s["path"]}
    return Row(case.label, settings, seconds / (n / MI), error,
               {"points": n, "total_s": seconds, "msamples_per_s": n / seconds / 1e6,
                "error_points": error_points if math.isfinite(error) else "", **extra})


def _run_speed(session: Session, case: Case) -> Row | list[Row]:

    s = case.settings
    if s["path"] == "target":
        return _run_target(session, case)
    name, path, repeats, grid = s["function"], s["path"], s["repeats"], s["grid"]
    fn = get(name)
    n = grid[0] * grid[1]
    k = min(s["error_points"], n)
    sampler = _sampler(session)
    peers: dict[tuple[str, str], float] = session.cached("peer_seconds", dict)
    if path.startswith("peer-"):
        found = peer_function(name)
        if found is None:
            raise RuntimeError(f"{name}: pyfastnoiselite has no peer (listed only where it has)")
        label, peer = found
        pts = (grid_points(fn.dim, grid, START, STEP) if path == "peer-grid"
               else _points(session, fn.dim, n))
        cols = peer_columns(pts)
        seconds = _median_seconds(lambda: peer(cols), repeats)
        peers[(name, path)] = seconds
        return _speed_row(case, seconds, n, math.nan, 0, peer=label)
    h = s["hash"]
    grids = session.cached("grids", lambda: GridSampler(sampler), GridSampler.release)
    if path == "gpu-grid":
        seconds = grids.time(name, grid, START, STEP, repeats=repeats, hash=h)["seconds"]
        rows = math.ceil(k / grid[0])
        values = grids.evaluate(name, (grid[0], rows), START, STEP, hash=h)
        error = _max_error(values, name, grid_points(fn.dim, (grid[0], rows), START, STEP),
                           hash=h)
        k = grid[0] * rows
        peer_seconds = peers.get((name, "peer-grid"))
    else:
        pts = _points(session, fn.dim, n)
        if path == "gpu-points":
            timed = sampler.time_evaluate(name, pts, repeats=repeats, hash=h)
            seconds = timed["seconds"] * n / timed["samples"]   # pass over n points (rounded up)
            values = sampler.evaluate(name, pts[:k], hash=h)
        else:   # end-to-end: numpy in, numpy out
            values = sampler.evaluate(name, pts, hash=h)[:k]
            seconds = statistics.median(time_gpu(
                session.ctx, lambda: sampler.evaluate(name, pts, hash=h), repeats, warmup=0,
                warmup_s=WARMUP_S))
        error = _max_error(values, name, pts[:k], hash=h)
        peer_seconds = peers.get((name, "peer-points"))
    ratio = peer_seconds / seconds if peer_seconds else math.nan
    return _speed_row(case, seconds, n, error, k, peer=_peer_label(name), vs_peer=ratio)


def _peer_label(name: str) -> str:

    peer = peer_function(name)
    return peer[0] if peer else ""


def _measure_target(session: Session, sampler: Any) -> dict[str, Any]:
    """The target's timings: ``noisefx.analysis.bench_noise.end_to_end_target`` where it exists
    (the bench's own measurement: one number for both commands), else the same measurement
    here. Returns points, hash, seconds, peer, peer_seconds, error_points (float32 (k, 3): the
    first points of the same draw), and goal/met when the bench states a goal."""

    measured = getattr(bench_noise, "end_to_end_target", None)
    k = SPEED_QUICK["error_points"] if session.quick else SPEED_FULL["error_points"]
    if measured is not None:
        r = measured(session.ctx, repeats=TARGET_REPEATS)
        n = int(r["points"])
        seed = inspect.signature(measured).parameters.get("seed")
        rng = np.random.default_rng(TARGET_SEED if seed is None else seed.default)
        box = getattr(bench_noise, "TARGET_BOX", TARGET_BOX)
        return {"points": n, "hash": int(r["hash"]), "seconds": n / r["end_to_end"],
                "peer": r["peer"], "peer_seconds": n / r["peer_rate"],
                "error_points": rng.uniform(*box, (k, 3)).astype(np.float32),
                "goal": r.get("target_ratio", math.nan), "met": r.get("met", ""),
                "measured_by": "bench_noise.end_to_end_target"}

    rng = np.random.default_rng(TARGET_SEED)
    top = np.nextafter(np.float32(TARGET_BOX[1]), np.float32(0))   # float32 rounding: stay < 200
    pts = np.minimum(rng.uniform(*TARGET_BOX, (TARGET_POINTS, 3)).astype(np.float32), top)
    peer = peer_function(TARGET_FUNCTION)
    peer_seconds = math.nan
    if peer is not None:
        cols = peer_columns(pts)
        peer_seconds = _median_seconds(lambda: peer[1](cols), TARGET_REPEATS)
    sampler.evaluate(TARGET_FUNCTION, pts)   # warm-up; the default hash: none given
    seconds = statistics.median(time_gpu(
        session.ctx, lambda: sampler.evaluate(TARGET_FUNCTION, pts), TARGET_REPEATS, warmup=0,
        warmup_s=WARMUP_S))
    return {"points": TARGET_POINTS, "hash": default_hash(sampler), "seconds": seconds,
            "peer": peer[0] if peer else "", "peer_seconds": peer_seconds,
            "error_points": pts[:k], "goal": math.nan, "met": "",
            "measured_by": "sweeps_noise"}


def _run_target(session: Session, case: Case) -> list[Row]:
    """The issue's target: NoiseSampler.evaluate end-to-end on 4 Mi uniform random points in
    [0, 200)^3 with the sampler's default hash, median of 3, vs pyfastnoiselite's OpenSimplex2
    3D on the same points in the same run (its input columns prepared once, untimed); the
    error on the first ``error_points`` of those points against the float64 twin."""
    sampler = _sampler(session)
    t = _measure_target(session, sampler)
    n, h, sub = t["points"], t["hash"], t["error_points"]
    error = _max_error(sampler.evaluate(TARGET_FUNCTION, sub, hash=h), TARGET_FUNCTION, sub,
                       hash=h)
    settings = {"function": TARGET_FUNCTION, "hash": h, "path": "target"}
    common = {"points": n, "peer": t["peer"], "measured_by": t["measured_by"]}
    rows = [Row(f"TARGET {TARGET_FUNCTION} h{h} end-to-end {n // MI}Mi", settings,
                t["seconds"] / (n / MI), error,
                {**common, "total_s": t["seconds"], "msamples_per_s": n / t["seconds"] / 1e6,
                 "error_points": len(sub), "peer_total_s": t["peer_seconds"],
                 "vs_peer": t["peer_seconds"] / t["seconds"], "goal": t["goal"],
                 "met": t["met"]})]
    if t["peer"]:
        rows.append(Row(f"target peer {t['peer']} {n // MI}Mi",
                        {**settings, "hash": "", "path": "target-peer"},
                        t["peer_seconds"] / (n / MI), math.nan,
                        {**common, "total_s": t["peer_seconds"],
                         "msamples_per_s": n / t["peer_seconds"] / 1e6, "error_points": ""}))
    return rows


SPEED_COLUMNS: Sequence[str] = ("points", "total_s", "msamples_per_s", "error_points", "peer",
                                "peer_total_s", "vs_peer", "goal", "met", "measured_by")

SPEED_SWEEP = Sweep(
    name="noise-speed",
    doc="noise functions x hash back-ends: GPU pass, end-to-end and pyfastnoiselite, "
        "with the 4 Mi-point end-to-end target",
    cases=_speed_cases,
    run=_run_speed,
    time_label="seconds per 2^20 points (median)",
    error_label="max |GPU - float64 twin| on a subset",
    columns=tuple(SPEED_COLUMNS),
    group_by="path",
    front_by="function",     # one front per function: across them it hides the hash choice
    highlight=lambda row: row.settings.get("path") == "target",
    size=lambda quick: (f"grid {'x'.join(map(str, (SPEED_QUICK if quick else SPEED_FULL)['grid']))}"
                        f", target {TARGET_POINTS // MI} Mi points"),
    notes=("Paths: `gpu-grid` the pass that makes grid points from the pixel position "
           "(~57 points per lattice unit); `gpu-points` the sampler's pass over random points "
           "uniform in [-100, 100] per axis read from a texture (transfer excluded); "
           "`end-to-end` `NoiseSampler.evaluate` on those points, numpy in, numpy out "
           "(packing, upload, pass, readback); `peer-grid`/`peer-points` pyfastnoiselite "
           "(single-threaded C, the `bench` extra) on the same points as float32 - a different "
           "function, so no error; `target` the issue's target: `NoiseSampler.evaluate` on "
           "4 Mi uniform random points in [0, 200)^3 with the sampler's default hash, median "
           "of 3, vs pyfastnoiselite OpenSimplex2 3D on the same points in the same run "
           "(`target-peer`), measured by `noisefx.analysis.bench_noise.end_to_end_target` where it "
           "exists (`measured_by`; `goal`/`met`: its stated ratio), else here. GPU times: wall "
           "clock around "
           "`ctx.finish()` after a 0.25 s warm-up, peer times after one untimed call; `total_s` "
           "is the median for all `points`, `seconds` the same per 2^20 points; `vs_peer` = "
           "the peer's time / this time on the same points (> 1: faster than the peer). "
           "Error: max abs difference against the float64 twin on the first `error_points` "
           "points. Full: every function x hashes 1-3 on 2048x1024 points, median of 5; "
           "--quick: simplex3 on 512x256 points, median of 3, and the target unchanged."),
)

SWEEPS = (PRECISION_SWEEP, SPEED_SWEEP)
