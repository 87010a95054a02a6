"""The ``noisefx`` command line: the parser assembled from one module per command, and the
one place that turns errors into exit codes.

Exit codes: 0 success, 2 bad input or a missing system requirement (one line on stderr, no
traceback), 1 an internal error (e.g. a shader that fails to compile), 130 interrupted (143 by
SIGTERM).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from noisefx import __version__
from noisefx.capture import CaptureError, Terminated
from noisefx.capture.video import VideoUnavailableError
from noisefx.cli import bench, capture, demo, encode, glsl, info, noise, report, soak, tune
from noisefx.cli.common import Parser, UsageError
from noisefx.demo.script import ScriptError
from noisefx.gl.context import ContextError
from noisefx.gl.shaders import ShaderError
from noisefx.scene.state_store import StateError
from noisefx.schema.kinds import SceneError

COMMANDS = {"info": info, "capture": capture, "encode": encode, "demo": demo, "noise": noise,
            "glsl": glsl, "bench": bench, "report": report, "soak": soak, "tune": tune}

__all__ = ["COMMANDS", "UsageError", "build_parser", "main"]


def build_parser() -> argparse.ArgumentParser:
    """The whole parser: every command module adds its own subcommand."""
    parser = Parser(prog="noisefx", description="GPU Perlin/simplex noise effects: "
                    "render scenes headless or in a window.")
    parser.add_argument("--version", action="version", version=f"noisefx {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    sub.required = True
    for module in COMMANDS.values():
        module.add_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    args = build_parser().parse_args(argv)
    args.argv = argv
    try:
        return COMMANDS[args.command].run(args)
    except (SceneError, ContextError, UsageError, CaptureError, StateError,
            VideoUnavailableError, ScriptError) as exc:
        print(f"noisefx {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except ShaderError as exc:
        print(f"noisefx {args.command}: shader error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt as exc:
        why = "terminated (SIGTERM)" if isinstance(exc, Terminated) else "interrupted"
        print(f"noisefx {args.command}: {why}", file=sys.stderr)
        return 143 if isinstance(exc, Terminated) else 130
