"""``noisefx capture SCENE``: frames rendered headless to ``DIR/frame_NNNNN.png``."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from noisefx.capture import capture, terminate_as_interrupt
from noisefx.cli.common import (
    ProgressBar,
    UsageError,
    add_backend,
    add_scene_options,
    check_output_file,
    load,
    non_negative,
    positive,
)
from noisefx.scene.loader import bundled_scenes


def add_parser(sub: argparse._SubParsersAction) -> None:
    scenes = ", ".join(bundled_scenes()) or "none"
    cap = sub.add_parser("capture", help="render frames headless to PNG",
                         description="Render frames of SCENE headless and write "
                         "DIR/frame_NNNNN.png (atomically).")
    cap.add_argument("scene", metavar="SCENE", help=f"a scene .toml or a bundled name ({scenes})")
    group = cap.add_mutually_exclusive_group()
    group.add_argument("--frames", type=positive, metavar="N", help="frames 0..N-1")
    group.add_argument("--frame", type=non_negative, metavar="I", help="only frame I "
                       "(default 0)")
    add_scene_options(cap, "override render.size")
    cap.add_argument("--out", type=Path, default=Path("out"), metavar="DIR",
                     help="output folder (default: out)")
    cap.add_argument("--stats", type=Path, metavar="FILE.json",
                     help="write frame statistics (ms per pass, primitives, counters) per frame")
    add_backend(cap)


def run(args: argparse.Namespace) -> int:
    config = load(args)  # validate everything before anything touches the disk
    if args.out.exists() and not args.out.is_dir():
        raise UsageError(f"--out {args.out} exists and is not a folder")
    if args.stats is not None:
        check_output_file(args.stats, "--stats", ".json")
    frames = list(range(args.frames)) if args.frames else [args.frame or 0]
    progress = ProgressBar(len(frames)) if len(frames) > 1 else None
    try:
        with terminate_as_interrupt():
            result = capture(config, frames, args.out, backend=args.backend, progress=progress,
                             stats_path=args.stats)
    finally:
        if progress:
            progress.close()
    w, h = result.size
    per = result.seconds / len(frames)
    print(f"wrote {len(result.paths)} frame(s) {w}x{h} to {args.out} in {result.seconds:.2f} s "
          f"({per * 1000:.1f} ms/frame; {result.backend}: {result.renderer})", file=sys.stderr)
    return 0
