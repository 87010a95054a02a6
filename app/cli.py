"""The ``noisefx`` command line: the only place that prints for users and sets exit codes.

Exit codes: 0 success, 2 bad input or a missing system requirement (one line on stderr, no
traceback), 1 an internal error (e.g. a shader that fails to compile), 130 interrupted.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Sequence
from pathlib import Path

from app import __version__
from app.gl.context import BACKENDS, ContextError, create_headless, gl_limits
from app.gl.shaders import ShaderError
from app.scene.config import SceneError, bundled_scenes, load_scene, with_overrides

DEFAULT_SCENE = "sky"


class UsageError(Exception):
    """Bad command-line input; reported as one line, exit 2."""


class _Parser(argparse.ArgumentParser):
    """argparse that reports errors as a single line (no usage dump) and exits 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message} (see --help)\n")


def _parse_size(text: str) -> tuple[int, int]:
    parts = text.lower().split("x")
    if len(parts) != 2 or not all(p.strip().isdigit() for p in parts):
        raise argparse.ArgumentTypeError(f"size must be WIDTHxHEIGHT like 256x144, got {text!r}")
    return int(parts[0]), int(parts[1])


def _non_negative(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {value}")
    return value


def _positive(text: str) -> int:
    value = _non_negative(text)
    if value == 0:
        raise argparse.ArgumentTypeError("must be >= 1")
    return value


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="noisefx", description="GPU Perlin/simplex noise effects: "
                     "render scenes headless or in a window.")
    parser.add_argument("--version", action="version", version=f"noisefx {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    scenes = ", ".join(bundled_scenes()) or "none"
    backend_help = ("headless OpenGL: egl, osmesa, or auto (EGL then OSMesa; "
                    "env NOISEFX_BACKEND)")

    info = sub.add_parser("info", help="renderer, GL version and limits",
                          description="Print the backend, renderer, GL version and the limits "
                          "the passes depend on.")
    info.add_argument("--json", action="store_true", help="print JSON")
    info.add_argument("--backend", choices=BACKENDS, default="auto", help=backend_help)

    cap = sub.add_parser("capture", help="render frames headless to PNG",
                         description="Render frames of SCENE headless and write "
                         "DIR/frame_NNNNN.png (atomically).")
    cap.add_argument("scene", metavar="SCENE", help=f"a scene .toml or a bundled name ({scenes})")
    group = cap.add_mutually_exclusive_group()
    group.add_argument("--frames", type=_positive, metavar="N", help="frames 0..N-1")
    group.add_argument("--frame", type=_non_negative, metavar="I", help="only frame I "
                       "(default 0)")
    cap.add_argument("--size", type=_parse_size, metavar="WxH", help="override render.size")
    cap.add_argument("--out", type=Path, default=Path("out"), metavar="DIR",
                     help="output folder (default: out)")
    cap.add_argument("--backend", choices=BACKENDS, default="auto", help=backend_help)

    demo = sub.add_parser("demo", help="interactive window",
                          description="Open SCENE in a window: drag to orbit, scroll to zoom, "
                          "WASD (QE up/down) to fly, F12 screenshot, Esc quits.")
    demo.add_argument("scene", metavar="SCENE", nargs="?", default=DEFAULT_SCENE,
                      help=f"a scene .toml or a bundled name (default {DEFAULT_SCENE})")
    demo.add_argument("--size", type=_parse_size, metavar="WxH", help="window size")
    demo.add_argument("--frame", type=_non_negative, metavar="I",
                      help="freeze scene time at frame I")
    demo.add_argument("--frames", type=_positive, metavar="N",
                      help="quit after N frames (scripted runs)")
    demo.add_argument("--screenshot", type=Path, metavar="PNG",
                      help="with --frames: write the window's last frame here")
    demo.add_argument("--screenshot-dir", type=Path, default=Path("."), metavar="DIR",
                      help="where F12 writes screenshots (default: .)")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return {"info": cmd_info, "capture": cmd_capture, "demo": cmd_demo}[args.command](args)
    except (SceneError, ContextError, UsageError) as exc:
        print(f"noisefx {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except ShaderError as exc:
        print(f"noisefx {args.command}: shader error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"noisefx {args.command}: interrupted", file=sys.stderr)
        return 130


def cmd_info(args: argparse.Namespace) -> int:
    gl = create_headless(args.backend)
    try:
        ctx = gl.ctx
        report = {
            "backend": gl.backend,
            "renderer": gl.renderer,
            "vendor": ctx.info["GL_VENDOR"],
            "gl_version": gl.version,
            "version_code": ctx.version_code,
            "limits": gl_limits(gl),
        }
    finally:
        gl.release()
    if args.json:
        print(json.dumps(report, indent=2))
        return 0
    print(f"backend     {report['backend']}")
    print(f"renderer    {report['renderer']}")
    print(f"vendor      {report['vendor']}")
    print(f"GL version  {report['gl_version']}")
    for name, value in report["limits"].items():
        print(f"{name:<50} {value}")
    return 0


def _load(args: argparse.Namespace):
    config = load_scene(args.scene)
    if getattr(args, "size", None):
        config = with_overrides(config, size=args.size)
    return config


def cmd_capture(args: argparse.Namespace) -> int:
    from app.capture import capture

    config = _load(args)  # validate everything before anything touches the disk
    if args.out.exists() and not args.out.is_dir():
        raise UsageError(f"--out {args.out} exists and is not a folder")
    frames = list(range(args.frames)) if args.frames else [args.frame or 0]
    progress = _ProgressBar(len(frames)) if len(frames) > 1 else None
    result = capture(config, frames, args.out, backend=args.backend, progress=progress)
    if progress:
        progress.close()
    w, h = result.size
    per = result.seconds / len(frames)
    print(f"wrote {len(result.paths)} frame(s) {w}x{h} to {args.out} in {result.seconds:.2f} s "
          f"({per * 1000:.1f} ms/frame; {result.backend}: {result.renderer})", file=sys.stderr)
    return 0


def cmd_demo(args: argparse.Namespace) -> int:
    from app.demo import DemoOptions, run_demo

    config = _load(args)
    if args.screenshot and not args.frames:
        raise UsageError("--screenshot needs --frames N (it writes the last frame)")
    options = DemoOptions(frames=args.frames, fixed_frame=args.frame,
                          screenshot=args.screenshot, screenshot_dir=args.screenshot_dir)
    run_demo(config, options, say=lambda text: print(text, file=sys.stderr))
    return 0


class _ProgressBar:
    """``[#####-----] 5/10 frame_00004.png 12.3 ms/frame`` on stderr, redrawn in place."""

    def __init__(self, total: int, width: int = 30) -> None:
        self.total, self.width, self.start = total, width, time.perf_counter()

    def __call__(self, done: int, total: int, path: Path) -> None:
        filled = round(self.width * done / total)
        per = (time.perf_counter() - self.start) / done * 1000
        bar = "#" * filled + "-" * (self.width - filled)
        sys.stderr.write(f"\r[{bar}] {done}/{total} {path.name} {per:.1f} ms/frame")
        sys.stderr.flush()

    def close(self) -> None:
        sys.stderr.write("\n")
        sys.stderr.flush()
