"""The ``noisefx`` command line: the parser assembled from one module per command, and the
one place that turns errors into exit codes.

Exit codes: 0 success, 2 bad input or a missing system requirement (one line on stderr, no
traceback), 1 an internal error (e.g. a shader that fails to compile), 130 interrupted (143 by
SIGTERM), 141 the reader of the output went away (``noisefx bench noise --json | head``: it
ends quietly, as a Unix tool killed by SIGPIPE does). Bare ``noisefx`` prints its help and
exits 0, as bare ``pip`` does.
"""

from __future__ import annotations

import argparse
import os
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
                    "render scenes headless or in a window.",
                    epilog="Without a COMMAND: this help (exit 0, as pip). Exit codes: 0 done, "
                    "2 bad input (one line on stderr), 1 an internal error, 130 Ctrl-C, 143 "
                    "SIGTERM, 141 the reader of the output went away (| head: quietly).")
    parser.add_argument("--version", action="version", version=f"noisefx {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    sub.required = True
    for module in COMMANDS.values():
        module.add_parser(sub)
    return parser


EPIPE_EXIT = 128 + 13      # what a shell reports for a tool ended by SIGPIPE


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line ``argv`` (default: ``sys.argv``); the exit code (module doc)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        try:
            return _main(argv)
        finally:                      # a closed pipe shows here (--help's SystemExit too),
            sys.stdout.flush()        # not in Python's own flush at exit
    except BrokenPipeError:
        _quiet_streams()
        return EPIPE_EXIT


def _quiet_streams() -> None:
    """The reader went away: point stdout and stderr at /dev/null, so Python's own flush at
    exit has nowhere to fail and nothing more is said."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    for stream in (sys.stdout, sys.stderr):
        try:
            os.dup2(devnull, stream.fileno())
        except (OSError, ValueError):   # not a real file (a test's capture)
            pass
    os.close(devnull)


def _main(argv: list[str]) -> int:
    parser = build_parser()
    if not argv:
        parser.print_help()
        return 0
    args = parser.parse_args(argv)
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
