"""``noisefx encode DIR OUT``: an animation or video from frames already on disk, e.g. the
frames several capture shards wrote into one folder."""

from __future__ import annotations

import argparse
import re
from pathlib import Path

from noisefx.capture import terminate_as_interrupt
from noisefx.capture.encode import FORMATS, check_format, encode_frames
from noisefx.capture.ranges import parse_frames
from noisefx.cli.common import UsageError, add_quiet, check_output_file, display, number, say_on

_FRAME = re.compile(r"frame_(\d{5,})\.png")


def add_parser(sub: argparse._SubParsersAction) -> None:
    enc = sub.add_parser("encode", help="frames on disk to GIF, WebP, MP4 or WebM",
                         description="Encode DIR/frame_NNNNN.png (as `capture` and its shards "
                         "write them) into OUT, whose suffix picks the format: "
                         f"{', '.join('.' + f for f in FORMATS)} (.mp4/.webm need the video "
                         "extra). The frames must be consecutive.")
    enc.add_argument("frames_dir", type=Path, metavar="DIR", help="folder of frame_NNNNN.png")
    enc.add_argument("out", type=Path, metavar="OUT", help="the file to write")
    enc.add_argument("--fps", type=number, default=30.0, metavar="F",
                     help="frames per second (default 30; use the scene's render.fps)")
    enc.add_argument("--frames", type=parse_frames, metavar="N|A:B",
                     help="only these frames (default: all in DIR)")
    add_quiet(enc)


def frame_files(folder: Path, wanted: range | None) -> list[Path]:
    """The frame files of ``folder`` in index order, checked to be consecutive."""
    if not folder.is_dir():
        raise UsageError(f"{folder} is not a folder of frames")
    found = {int(m[1]): p for p in folder.iterdir() if (m := _FRAME.fullmatch(p.name))}
    if wanted is not None:
        missing = [i for i in wanted if i not in found]
        if missing:
            raise UsageError(f"{folder} lacks frame {missing[0]} of {wanted.start}:{wanted.stop}"
                             f" ({len(missing)} missing)")
        return [found[i] for i in wanted]
    if not found:
        raise UsageError(f"{folder} holds no frame_NNNNN.png")
    indices = sorted(found)
    gaps = [i for i in range(indices[0], indices[-1] + 1) if i not in found]
    if gaps:
        raise UsageError(f"{folder}: frame {gaps[0]} is missing between {indices[0]} and "
                         f"{indices[-1]} (did a shard fail?)")
    return [found[i] for i in indices]


def run(args: argparse.Namespace) -> int:
    fmt = args.out.suffix.lower().lstrip(".")
    if fmt not in FORMATS:
        raise UsageError(f"OUT must end in {', '.join('.' + f for f in FORMATS)}, got "
                         f"{args.out}")
    if not 0 < args.fps <= 1000:
        raise UsageError(f"--fps must be in (0, 1000], got {args.fps:g}")
    check_output_file(args.out, "OUT", f".{fmt}")
    check_format(fmt)
    paths = frame_files(args.frames_dir, args.frames)
    with terminate_as_interrupt():
        encode_frames(paths, args.out, args.fps, fmt)
    say_on(display(args))(f"wrote {args.out} ({len(paths)} frames at {args.fps:g} fps)")
    return 0
