"""``noisefx tune SCENE --budget-ms B``: choose each effect's quality knobs for a frame
budget on this renderer and write the scene with them (:mod:`noisefx.analysis.tune`).

Everything checkable is checked before a GL context is made: the scene and its overrides,
the budget, the output file. A budget below the cheapest choice is one line, exit 2, and
nothing is written.
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import time
from pathlib import Path

from noisefx.analysis.studies import tunings
from noisefx.analysis.tune.choose import BudgetError
from noisefx.analysis.tune.run import record, report, sets_text, tune, write_scene
from noisefx.cli.common import (
    UsageError,
    add_backend,
    add_quiet,
    add_scene_options,
    check_output_file,
    display,
    load,
    non_negative,
    number,
    positive,
    say_on,
)
from noisefx.gl.context import create_headless
from noisefx.scene.loader import bundled_scenes

DEFAULT_FRAME = 60
DEFAULT_REPEATS = 5


def default_cache() -> Path:
    """``$XDG_CACHE_HOME/noisefx/tune`` (``~/.cache`` without it)."""
    root = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(root) / "noisefx" / "tune"


def add_parser(sub: argparse._SubParsersAction) -> None:
    scenes = ", ".join(bundled_scenes()) or "none"
    knobs = "; ".join(f"{name}: {t.doc}" for name, t in tunings().items()) or "none"
    p = sub.add_parser(
        "tune", help="choose each effect's quality knobs for a frame budget",
        description="Measure, on this renderer and for this scene, a small table of each "
        f"effect's quality knobs ({knobs}) against milliseconds and image error (RMSE "
        "against the effect's reference render, divided by the worst point's), keep each "
        "effect's Pareto "
        "front, choose one point per effect minimising the summed error within 90 % of the "
        "budget (a multiple-choice knapsack), print the choice and write the scene with it. "
        "Tables are cached per renderer and scene (--cache).")
    p.add_argument("scene", metavar="SCENE", help=f"a scene .toml or a bundled name ({scenes})")
    p.add_argument("--budget-ms", type=number, required=True, metavar="B",
                   help="the frame budget, milliseconds per frame on this renderer")
    p.add_argument("--out", type=Path, metavar="FILE.toml",
                   help="where to write the tuned scene (default out/SCENE.tuned.toml)")
    p.add_argument("--frame", type=non_negative, default=DEFAULT_FRAME, metavar="I",
                   help=f"the frame measured (after the frames before it; default "
                   f"{DEFAULT_FRAME}, so simulations have run)")
    p.add_argument("--repeats", type=positive, default=DEFAULT_REPEATS, metavar="N",
                   help=f"frames timed per point (median; default {DEFAULT_REPEATS})")
    add_scene_options(p, "override render.size (the tables are per size)")
    p.add_argument("--cache", type=Path, default=None, metavar="DIR",
                   help=f"table cache folder (default {default_cache()})")
    p.add_argument("--no-cache", action="store_true", help="measure again, cache nothing")
    p.add_argument("--verify", action="store_true",
                   help="render the tuned scene too and print its measured frame time")
    p.add_argument("--json", action="store_true",
                   help="print the run as JSON (the choice, expected and measured ms, the "
                   "cheapest choice, renderer and command: docs/bench/tune_*.json)")
    add_quiet(p)
    add_backend(p)


def run(args: argparse.Namespace) -> int:
    if not args.budget_ms > 0:
        raise UsageError(f"--budget-ms must be > 0, got {args.budget_ms:g}")
    config = load(args)
    name = Path(args.scene).stem
    out = args.out or Path("out") / f"{name}.tuned.toml"
    check_output_file(out, "--out", ".toml")
    cache = None if args.no_cache else (args.cache or default_cache())
    if cache is not None and cache.exists() and not cache.is_dir():
        raise UsageError(f"--cache {cache} is not a folder")
    gl = create_headless(args.backend)
    try:
        try:
            result = tune(gl.ctx, gl.renderer, name, config, args.budget_ms, args.frame,
                          args.repeats, cache, verify=args.verify,
                          say=say_on(display(args)))
        except BudgetError as exc:
            raise UsageError(str(exc)) from None
        write_scene(result, out)
        if args.json:
            argv = ["noisefx", *getattr(args, "argv", ["tune", args.scene])]
            data = record(result, args.budget_ms)
            print(json.dumps({"bench": "tune", "command": shlex.join(argv),
                              "date": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
                              "backend": gl.backend, "renderer": gl.renderer,
                              "gl_version": gl.version, "cpu_count": os.cpu_count(),
                              "out": str(out), **data}, indent=2))
            return 0
        print(report(result, args.budget_ms))
        print(f"wrote {out} ({' '.join(sets_text(result)) or 'no change'})")
        return 0
    finally:
        gl.release()
