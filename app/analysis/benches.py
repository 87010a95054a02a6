"""The benchmarks that belong to no effect: noise speed, noise precision and whole scenes
(``noisefx bench noise | precision | scenes``), declared like an effect's
(:class:`~noisefx.study.harness.Bench`) so the command line lists them the same way.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence

from noisefx.analysis import bench_noise, bench_scene, precision
from noisefx.noise.registry import REGISTRY
from noisefx.noise.sampler import NoiseSampler
from noisefx.scene.loader import load_scene
from noisefx.scene.overrides import apply_sets, with_overrides
from noisefx.study.harness import (
    Bench,
    BenchResult,
    Session,
    SweepError,
    positive_int,
    size_arg,
)


def _names(text: str) -> list[str]:
    return [name for name in text.split(",") if name]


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

def _noise_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--functions", type=_names, metavar="A,B",
                        help=f"subset of: {', '.join(sorted(REGISTRY))}")
    parser.add_argument("--hashes", type=_ints, default=(1, 2, 3), metavar="1,2,3",
                        help="hash back-ends (default all)")
    parser.add_argument("--grid", type=size_arg, default=(2048, 1024), metavar="WxH",
                        help="points per pass as a grid (default 2048x1024)")
    parser.add_argument("--repeats", type=positive_int, default=5, help="runs per median")


def _noise_check(session: Session, args: argparse.Namespace) -> None:
    _check_functions(args.functions)
    if any(h not in (1, 2, 3) for h in args.hashes):
        raise SweepError(f"--hashes takes 1, 2 and 3, got {args.hashes}")


def _noise_run(session: Session, args: argparse.Namespace) -> BenchResult:
    report = bench_noise.bench(session.ctx, args.functions, args.hashes, args.grid,
                               repeats=args.repeats, progress=session.say)
    return BenchResult(bench_noise.table(report), report.as_json())


# -- precision -----------------------------------------------------------------------------------

def _precision_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--functions", type=_names, metavar="A,B",
                        help=f"subset (default: {', '.join(precision.DEFAULT_FUNCTIONS)})")
    parser.add_argument("--hashes", type=_ints, default=(1,), metavar="1,2",
                        help="hash back-ends 1 and/or 2")


def _precision_check(session: Session, args: argparse.Namespace) -> None:
    _check_functions(args.functions)
    for name in args.functions or ():
        if not precision.supported(name):
            raise SweepError(f"{name}: no float64 precision reference (only single noises and "
                             "simplex octave sums)")
    if any(h not in (1, 2, 3) for h in args.hashes):
        raise SweepError(f"--hashes takes 1, 2 and 3, got {args.hashes}")
    if 3 in args.hashes:
        raise SweepError("hash 3 (pcg) has no period to reduce the float64 reference by; "
                         "use --hashes 1,2")


def _precision_run(session: Session, args: argparse.Namespace) -> BenchResult:
    sampler = NoiseSampler(session.ctx)
    try:
        rows = precision.measure(sampler, args.functions or precision.DEFAULT_FUNCTIONS,
                                 args.hashes)
    finally:
        sampler.release()
    text = (f"Renderer: {session.renderer}; max |GPU - float64|, naive / far-origin path; "
            f"per magnitude {precision.POINTS} points within +-{precision.SPREAD:g} lattice "
            "units of a centre of that size.\n\n" + precision.table(rows))
    return BenchResult(text, {"renderer": session.renderer, "rows": [r.__dict__ for r in rows]})


# -- scenes --------------------------------------------------------------------------------------

def _scenes_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scenes", nargs="+", metavar="SCENE",
                        help="scene .toml files or bundled names")
    parser.add_argument("--frames", type=positive_int, default=20, help="timed frames per scene")
    parser.add_argument("--start", type=int, default=0, help="first frame index (default 0)")
    parser.add_argument("--size", type=size_arg, help="override render.size")
    parser.add_argument("--set", dest="sets", action="append", default=[],
                        metavar="SECTION.KEY=V", help="override a key in every scene")


def _configs(args: argparse.Namespace) -> list:
    configs = []
    for name in args.scenes:
        config = with_overrides(load_scene(name), size=args.size)
        configs.append((name, apply_sets(config, args.sets)))
    return configs


def _scenes_check(session: Session, args: argparse.Namespace) -> None:
    _configs(args)      # every scene validated before any is rendered
    if args.start < 0:
        raise SweepError(f"--start must be >= 0, got {args.start}")


def _scenes_run(session: Session, args: argparse.Namespace) -> BenchResult:
    timings = []
    for name, config in _configs(args):
        session.say(name)
        timings.append(bench_scene.bench_scene(session.ctx, name, config, args.frames,
                                               start=args.start))
    return BenchResult(bench_scene.table(timings, session.renderer),
                       {"renderer": session.renderer,
                        "scenes": [t.as_json() for t in timings]})


BENCHES = (
    Bench("noise", help="samples/s of every function and back-end vs pyfastnoiselite and the "
          "numpy twin",
          description="Samples/s of every noise function and hash back-end on the GPU (grid "
          "and point paths), the numpy twin and pyfastnoiselite on the same points.",
          run=_noise_run, arguments=_noise_arguments, check=_noise_check),
    Bench("precision", help="error vs float64 at |x| = 1e2..1e9, naive and far-origin paths",
          description="Max |GPU - float64| for clusters of points at |x| = 1e2 .. 1e9, raw "
          "float32 vs the far-origin path.",
          run=_precision_run, arguments=_precision_arguments, check=_precision_check),
    Bench("scenes", help="ms per frame of whole scenes (median, per pass)",
          description="Render each scene offscreen and print the median frame and per-pass "
          "ms after a warm-up (docs/benchmarks.md's per-scene figures).",
          run=_scenes_run, arguments=_scenes_arguments, check=_scenes_check),
)
