"""The benchmarks that belong to no effect: noise speed, noise precision and whole scenes
(``noisefx bench noise | precision | scenes``), declared like an effect's
(:class:`~noisefx.study.harness.Bench`) so the command line lists them the same way.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from dataclasses import dataclass

from noisefx.analysis import bench_noise, bench_scene, precision
from noisefx.noise.registry import REGISTRY
from noisefx.noise.sampler import NoiseSampler
from noisefx.scene.loader import load_scene
from noisefx.scene.overrides import apply_overrides, with_overrides
from noisefx.schema.override import Override
from noisefx.study.harness import Bench, BenchResult, Session, SweepError
from noisefx.study.options import option, override_arg, positive_int, size_arg


def _names(text: str) -> tuple[str, ...]:
    return tuple(name for name in text.split(",") if name)


def _ints(text: str) -> tuple[int, ...]:
    try:
        return tuple(int(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected integers like 1,2,3, got {text!r}") from None


def _check_functions(names: Sequence[str] | None) -> None:
    for name in names or []:
        if name not in REGISTRY:
            raise SweepError(f"unknown function {name!r}; one of {', '.join(sorted(REGISTRY))}")


# -- noise ---------------------------------------------------------------------------------------

@dataclass(frozen=True)
class NoiseOptions:
    """``noisefx bench noise``'s options."""

    functions: tuple[str, ...] | None = option(
        None, f"subset of: {', '.join(sorted(REGISTRY))}", type=_names, metavar="A,B")
    hashes: tuple[int, ...] = option((1, 2, 3), "hash back-ends (default all)", type=_ints,
                                     metavar="1,2,3")
    grid: tuple[int, int] = option((2048, 1024), "points per pass as a grid (default "
                                   "2048x1024)", type=size_arg, metavar="WxH")
    repeats: int = option(5, "runs per median", type=positive_int)


def _noise_check(session: Session, opts: NoiseOptions) -> None:
    _check_functions(opts.functions)
    if any(h not in (1, 2, 3) for h in opts.hashes):
        raise SweepError(f"--hashes takes 1, 2 and 3, got {opts.hashes}")


def _noise_run(session: Session, opts: NoiseOptions) -> BenchResult:
    report = bench_noise.bench(session.ctx, opts.functions, opts.hashes, opts.grid,
                               repeats=opts.repeats, progress=session.say)
    return BenchResult(bench_noise.table(report), report.as_json())


# -- precision -----------------------------------------------------------------------------------

@dataclass(frozen=True)
class PrecisionOptions:
    """``noisefx bench precision``'s options."""

    functions: tuple[str, ...] | None = option(
        None, f"subset (default: {', '.join(precision.DEFAULT_FUNCTIONS)})", type=_names,
        metavar="A,B")
    hashes: tuple[int, ...] = option((1,), "hash back-ends 1 and/or 2", type=_ints,
                                     metavar="1,2")


def _precision_check(session: Session, opts: PrecisionOptions) -> None:
    _check_functions(opts.functions)
    for name in opts.functions or ():
        if not precision.supported(name):
            raise SweepError(f"{name}: no float64 precision reference (only single noises and "
                             "simplex octave sums)")
    if any(h not in (1, 2, 3) for h in opts.hashes):
        raise SweepError(f"--hashes takes 1, 2 and 3, got {opts.hashes}")
    if 3 in opts.hashes:
        raise SweepError("hash 3 (pcg) has no period to reduce the float64 reference by; "
                         "use --hashes 1,2")


def _precision_run(session: Session, opts: PrecisionOptions) -> BenchResult:
    sampler = NoiseSampler(session.ctx)
    try:
        rows = precision.measure(sampler, opts.functions or precision.DEFAULT_FUNCTIONS,
                                 opts.hashes)
    finally:
        sampler.release()
    text = (f"Renderer: {session.renderer}; max |GPU - float64|, naive / far-origin path; "
            f"per magnitude {precision.POINTS} points within +-{precision.SPREAD:g} lattice "
            "units of a centre of that size.\n\n" + precision.table(rows))
    return BenchResult(text, {"renderer": session.renderer, "rows": [r.__dict__ for r in rows]})


# -- scenes --------------------------------------------------------------------------------------

@dataclass(frozen=True)
class ScenesOptions:
    """``noisefx bench scenes``'s options."""

    scenes: tuple[str, ...] = option((), "scene .toml files or bundled names", nargs="+",
                                     metavar="SCENE", positional=True)
    timed: int = option(20, "frames timed per scene (default 20)", type=positive_int,
                        metavar="N", old_flags=("--frames",))
    start: int = option(0, "first frame index (default 0)", type=int, metavar="I")
    size: tuple[int, int] | None = option(None, "override render.size", type=size_arg,
                                          metavar="WxH")
    sets: tuple[Override, ...] = option([], "override a key in every scene", flags=("--set",),
                                        type=override_arg, action="append",
                                        metavar="SECTION.KEY=V")


def _configs(opts: ScenesOptions) -> list:
    configs = []
    for name in opts.scenes:
        config = with_overrides(load_scene(name), size=opts.size)
        configs.append((name, apply_overrides(config, opts.sets, "--set")))
    return configs


def _scenes_check(session: Session, opts: ScenesOptions) -> None:
    _configs(opts)      # every scene validated before any is rendered
    if opts.start < 0:
        raise SweepError(f"--start must be >= 0, got {opts.start}")


def _scenes_run(session: Session, opts: ScenesOptions) -> BenchResult:
    timings = []
    for name, config in _configs(opts):
        session.say(name)
        timings.append(bench_scene.bench_scene(session.ctx, name, config, opts.timed,
                                               start=opts.start))
    return BenchResult(bench_scene.table(timings, session.renderer),
                       {"renderer": session.renderer,
                        "scenes": [t.as_json() for t in timings]})


BENCHES = (
    Bench("noise", help="samples/s of every function and back-end vs pyfastnoiselite and the "
          "numpy twin",
          description="Samples/s of every noise function and hash back-end on the GPU (grid "
          "and point paths), the numpy twin and pyfastnoiselite on the same points.",
          run=_noise_run, options=NoiseOptions, check=_noise_check),
    Bench("precision", help="error vs float64 at |x| = 1e2..1e9, naive and far-origin paths",
          description="Max |GPU - float64| for clusters of points at |x| = 1e2 .. 1e9, raw "
          "float32 vs the far-origin path.",
          run=_precision_run, options=PrecisionOptions, check=_precision_check),
    Bench("scenes", help="ms per frame of whole scenes (median, per pass)",
          description="Render each scene offscreen and print the median frame and per-pass "
          "ms after a warm-up (docs/benchmarks.md's per-scene figures).",
          run=_scenes_run, options=ScenesOptions, check=_scenes_check),
)
