"""``noisefx soak SCENE``: many frames headless, and whether memory and GL objects stay flat.

Every ``--every`` frames (and at the end of the warm-up and the last frame) one line on stdout:
the frame, resident memory, the GL objects the scene holds and their bytes, the frames that
left a GL error, the NaN/Inf respawns the simulations count (``nan_respawns``) and the
snapshots held. Then the verdict (:mod:`noisefx.capture.soak`): exit 0 when flat, 1 with a
one-line reason on stderr when not, 2 for bad input. ``--json`` prints one JSON object instead
(samples, verdict, what ran where). Progress goes to stderr (a bar on a terminal, a line every
few seconds in a log; none with ``--quiet``).
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import sys
import time
from typing import Any

from noisefx.capture import terminate_as_interrupt
from noisefx.capture.soak import (
    MIB,
    RSS_TOLERANCE,
    WARMUP_SECONDS,
    WARMUP_SHARE,
    SoakSample,
    check_plan,
    soak,
    table_header,
    table_row,
)
from noisefx.cli.common import UsageError, add_backend, add_quiet, add_scene_options, display, load
from noisefx.cli.common import positive as positive_arg
from noisefx.progress import rate_text
from noisefx.scene.loader import bundled_scenes

DEFAULT_FRAMES = 300
DEFAULT_EVERY = 30
DEFAULT_SIZE = (160, 90)


def add_parser(sub: argparse._SubParsersAction) -> None:
    scenes = ", ".join(bundled_scenes()) or "none"
    p = sub.add_parser("soak", help="render many frames headless; check memory and GL objects "
                       "stay flat",
                       description="Render frames 0..N-1 of SCENE headless (read back, not "
                       "written) and every K frames print the resident memory, the GL objects "
                       "the scene holds and their bytes, GL errors, the NaN respawns the "
                       "simulations count and the snapshots held. After a warm-up "
                       f"({WARMUP_SHARE * 100:g} % of the frames, at least {WARMUP_SECONDS:g} s "
                       "of scene time, while the simulations fill up) the run is flat when "
                       f"resident memory peaks at most {RSS_TOLERANCE / MIB:g} MiB above the "
                       "warm-up's peak, the GL objects and their bytes stay exactly the same "
                       "and no frame left a GL error: exit 0; else exit 1 with the reason.")
    p.add_argument("scene", metavar="SCENE", help=f"a scene .toml or a bundled name ({scenes})")
    p.add_argument("--frames", type=positive_arg, default=DEFAULT_FRAMES, metavar="N",
                   help=f"frames to render (default {DEFAULT_FRAMES})")
    p.add_argument("--every", type=positive_arg, default=DEFAULT_EVERY, metavar="K",
                   help=f"a sample every K frames (default {DEFAULT_EVERY})")
    p.add_argument("--warmup", type=positive_arg, metavar="W",
                   help=f"frames not judged (default: {WARMUP_SHARE * 100:g} %% of N, at least "
                   f"{WARMUP_SECONDS:g} s of scene time); at least 5 frames must follow")
    add_scene_options(p, f"override render.size (default "
                      f"{DEFAULT_SIZE[0]}x{DEFAULT_SIZE[1]})")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    add_quiet(p)
    add_backend(p)


def run(args: argparse.Namespace) -> int:
    if args.size is None:
        args.size = DEFAULT_SIZE
    config = load(args)
    try:
        warmup = check_plan(args.frames, args.every, config.render.fps, args.warmup)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    context: dict[str, Any] = {}
    shown = display(args)

    def on_context(gl: Any) -> None:
        context["gl"] = gl
        if not args.json:
            w, h = config.render.size
            print(f"soak {config.source.stem if config.source else args.scene}: "
                  f"{args.frames} frames {w}x{h}, warm-up {warmup} ({gl.backend}: "
                  f"{gl.renderer})", flush=True)
            print(table_header(), flush=True)

    def on_sample(sample: SoakSample) -> None:
        if args.json:
            return
        print(table_row(sample), flush=True)

    def on_frame(done: int, total: int, seconds: float) -> None:    # the summary's seconds
        shown.show(done / total, rate_text("frames", done, total, seconds, "frame"),
                   done >= total)

    try:
        with terminate_as_interrupt():
            result = soak(config, args.frames, args.every, warmup, args.backend, on_sample,
                          on_frame, on_context)
    finally:
        shown.close()
    verdict = result.verdict
    per = result.seconds / args.frames
    if args.json:
        print(json.dumps(_document(args, config, context["gl"], result), indent=1))
    else:
        print(f"{'flat' if verdict.flat else 'NOT flat'}: {args.frames} frames in "
              f"{result.seconds:.1f} s ({per * 1000:.1f} ms/frame); {verdict.reason}")
    if not verdict.flat:
        print(f"noisefx soak: not flat: {verdict.reason}", file=sys.stderr)
        return 1
    return 0


def _document(args: argparse.Namespace, config: Any, gl: Any, result: Any) -> dict[str, Any]:
    """The ``--json`` object: what ran, where and when, the samples and the verdict."""
    return {"command": shlex.join(["noisefx", *getattr(args, "argv", ["soak", args.scene])]),
            "scene": str(config.source), "date": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
            "backend": gl.backend, "renderer": gl.renderer, "gl_version": gl.version,
            "cpu_count": os.cpu_count(), "size": list(config.render.size),
            "frames": args.frames, "every": args.every, "warmup": result.verdict.warmup,
            "seconds": round(result.seconds, 3),
            "tolerance": {"rss_mib_above_warmup_peak": RSS_TOLERANCE / MIB, "objects": 0,
                          "object_bytes": 0},
            "verdict": result.verdict.as_json(),
            "samples": [s.as_json() for s in result.samples]}
