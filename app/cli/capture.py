"""``noisefx capture SCENE``: frames rendered headless to ``DIR/frame_NNNNN.png``, optionally
also as an animation or video, as a shard of a longer run, supersampled."""

from __future__ import annotations

import argparse
import shutil
import sys
from collections.abc import Callable
from pathlib import Path

from noisefx.capture import CaptureResult, capture, terminate_as_interrupt
from noisefx.capture.encode import FORMATS, check_format, encode_frames
from noisefx.capture.frames import DISK_EVERY
from noisefx.capture.ranges import parse_frames
from noisefx.capture.supersample import MAX_SUPERSAMPLE
from noisefx.capture.video import even_size
from noisefx.cli.common import (
    CaptureProgress,
    UsageError,
    add_backend,
    add_quiet,
    add_scene_options,
    check_output_file,
    check_output_folder,
    display,
    frame_index,
    load,
    nearest_existing,
    positive,
)
from noisefx.scene.loader import bundled_scenes
from noisefx.scene.sections import MAX_SIZE

MAX_FRAMES = 100_000    # frames one capture renders without --yes (55 min at 30 fps)
PNG_SHARE = 0.5         # a frame's PNG, estimated as this share of its raw 8-bit RGB: the
                        # goldens (tests/golden, 256x144) take 2-30 %; half leaves a margin
FORMAT_HELP = {"gif": "an animated GIF (adaptive palette per frame, looping)",
               "webp": "an animated WebP (lossy, quality 80, looping)",
               "mp4": "an H.264 MP4, yuv420p (needs the video extra)",
               "webm": "a VP9 WebM, yuv420p (needs the video extra)"}


def supersample_arg(text: str) -> int:
    try:
        k = int(text)
    except ValueError:
        k = 0
    if not 1 <= k <= MAX_SUPERSAMPLE:
        raise argparse.ArgumentTypeError(f"expected an integer 1..{MAX_SUPERSAMPLE}, got {text!r}")
    return k


def add_parser(sub: argparse._SubParsersAction) -> None:
    scenes = ", ".join(bundled_scenes()) or "none"
    cap = sub.add_parser("capture", help="render frames headless to PNG, GIF, WebP or video",
                         description="Render frames of SCENE headless and write "
                         "DIR/frame_NNNNN.png (atomically); optionally also an animation or "
                         "video of them. A frame depends only on the scene, the seed and its "
                         "index, so frame ranges (--frames A:B) can be rendered as shards on "
                         "different machines and equal one whole run.")
    cap.add_argument("scene", metavar="SCENE", help=f"a scene .toml or a bundled name ({scenes})")
    group = cap.add_mutually_exclusive_group()
    group.add_argument("--frames", type=parse_frames, metavar="N|A:B",
                       help="frames 0..N-1, or A..B-1 (a shard; files keep their index); more "
                       f"than {MAX_FRAMES:,}, or more than the free disk holds, need --yes")
    group.add_argument("--frame", type=frame_index, metavar="I", help="only frame I "
                       "(default 0)")
    add_scene_options(cap, "override render.size")
    cap.add_argument("--out", type=Path, default=Path("out"), metavar="DIR",
                     help="output folder (default: out)")
    cap.add_argument("--state-dir", type=Path, metavar="DIR",
                     help="keep simulation snapshots here (atomic files keyed by scene, seed, "
                     "code and renderer) so later shards and runs start from them instead of "
                     "replaying from frame 0")
    cap.add_argument("--state-every", type=positive, default=DISK_EVERY, metavar="N",
                     help=f"with --state-dir: also keep a snapshot every N steps run (default "
                     f"{DISK_EVERY}), so shards that start in between replay at most N steps")
    cap.add_argument("--supersample", type=supersample_arg, default=1, metavar="K",
                     help=f"render at K times the size and average KxK blocks in linear light "
                     f"(1..{MAX_SUPERSAMPLE}, default 1)")
    for fmt in FORMATS:
        cap.add_argument(f"--{fmt}", type=Path, metavar=f"FILE.{fmt}",
                         help=f"also write the frames as {FORMAT_HELP[fmt]}, at render.fps")
    cap.add_argument("--stats", type=Path, metavar="FILE.json",
                     help="write frame statistics (ms per pass, primitives, counters) per frame")
    add_quiet(cap, " (an interrupt still says which frames are complete)")
    cap.add_argument("--yes", action="store_true",
                     help=f"render --frames past {MAX_FRAMES:,}, or past what the free disk "
                     "holds (estimated at half the raw RGB size per frame)")
    add_backend(cap)


def outputs(args: argparse.Namespace) -> dict[str, Path]:
    """The animation/video files asked for, by format, each checked (before rendering)."""
    wanted = {fmt: getattr(args, fmt) for fmt in FORMATS if getattr(args, fmt) is not None}
    for fmt, path in wanted.items():
        check_output_file(path, f"--{fmt}", f".{fmt}")
        check_format(fmt)
    return wanted


def _size(n: float) -> str:
    """Bytes in decimal units (kB, MB, GB, TB), as disks are sold."""
    for unit in ("B", "kB", "MB", "GB", "TB"):
        if n < 1000 or unit == "TB":
            return f"{n:,.0f} {unit}" if unit == "B" else f"{n:,.1f} {unit}"
        n /= 1000
    return ""


def check_count(count: int, size: tuple[int, int], out: Path, yes: bool) -> None:
    """Refuse (unless ``yes``) more than :data:`MAX_FRAMES` frames, or frames whose PNGs,
    estimated at :data:`PNG_SHARE` of their raw RGB, would not fit the free disk of ``out``."""
    if yes:
        return
    w, h = size
    each = w * h * 3 * PNG_SHARE
    folder = nearest_existing(out)
    free = shutil.disk_usage(folder).free
    estimate = (f"{count:,} frames of {w}x{h} PNG take about {_size(count * each)} "
                f"({_size(each)} each, half the raw RGB); {_size(free)} free in {folder}")
    if count > MAX_FRAMES:
        raise UsageError(f"--frames: {estimate}; more than {MAX_FRAMES:,} frames need --yes")
    if count * each > free:
        raise UsageError(f"--frames: {estimate}; add --yes to render them anyway")


def check_outputs(args: argparse.Namespace) -> None:
    """--out, --stats and --state-dir can be written (before anything renders)."""
    for option, folder in (("--out", args.out), ("--state-dir", args.state_dir)):
        if folder is None:
            continue
        check_output_folder(folder, option)
    if args.stats is not None:
        check_output_file(args.stats, "--stats", ".json")


def run(args: argparse.Namespace) -> int:
    config = load(args)  # validate everything before anything touches the disk
    check_outputs(args)
    w, h = config.render.size
    k = args.supersample
    if max(w, h) * k > MAX_SIZE:
        raise UsageError(f"--supersample {k} renders {w * k}x{h * k}, above the "
                         f"{MAX_SIZE} pixel limit of render.size")
    videos = outputs(args)
    first = args.frame or 0
    frames = args.frames if args.frames is not None else range(first, first + 1)
    check_count(len(frames), (w, h), args.out, args.yes)
    shown = display(args)
    progress = CaptureProgress(shown, frames, args.out, len(frames) > 1 or frames[0] > 0)
    try:
        with terminate_as_interrupt():
            result = capture(config, frames, args.out, backend=args.backend, progress=progress,
                             stats_path=args.stats, state_dir=args.state_dir, supersample=k,
                             state_every=args.state_every, on_state=shown.warn)
    except KeyboardInterrupt:
        shown.close()
        print(f"  {progress.interrupted()}", file=sys.stderr)      # also when --quiet
        raise
    finally:
        shown.close()
    _summary(args, result, frames, shown.say)
    with terminate_as_interrupt():
        for fmt, path in videos.items():
            if fmt in ("mp4", "webm") and even_size(w, h) != (w, h):
                shown.say(f"  {fmt}: padded {w}x{h} to {even_size(w, h)[0]}x"
                          f"{even_size(w, h)[1]} (yuv420p needs even sizes)")
            encode_frames(result.paths, path, config.render.fps, fmt)
            shown.say(f"  wrote {path} ({len(result.paths)} frames at {config.render.fps:g} fps)")
    return 0


def _summary(args: argparse.Namespace, result: CaptureResult, frames: range,
             say: Callable[[str], None]) -> None:
    """The replay on its own line, then the frames at the ms/frame the bar showed."""
    if result.replay_steps:
        per_step = result.replay_seconds / result.replay_steps
        say(f"replayed {result.replay_steps} step{'s' * (result.replay_steps != 1)} to frame "
            f"{frames[0]} in {result.replay_seconds:.2f} s ({per_step * 1000:.1f} ms/step)")
    w, h = result.size
    per = result.frame_seconds / max(len(result.paths), 1)
    say(f"wrote {len(result.paths)} frame(s) {w}x{h} to {args.out} in "
        f"{result.frame_seconds:.2f} s ({per * 1000:.1f} ms/frame; {result.backend}: "
        f"{result.renderer})")
    if args.state_dir is not None:
        start = f"from the snapshot of step {result.loaded}" if result.loaded is not None \
            else "from step 0"
        say(f"  simulation: {result.steps} step(s) run {start}; {result.saved} snapshot(s) "
            f"written to {args.state_dir}")
