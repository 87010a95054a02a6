"""``noisefx report NAME | --list``: run one sweep, write its CSV, Markdown and plot.

The sweeps are the registered ones (:func:`noisefx.analysis.studies.sweeps`: the noise
library's and every effect's); none is named here. Everything that can be checked is checked
before a GL context is made or anything is written: the sweep name (with a did-you-mean),
``--set`` on a sweep that takes none, an ``--out`` that is a file - one line, exit 2.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from noisefx.analysis.report import markdown_text, write_report
from noisefx.analysis.studies import sweeps
from noisefx.analysis.sweep import Progress, check_sets, get_sweep, run_sweep
from noisefx.cli.common import UsageError, add_backend, say
from noisefx.gl.context import create_headless
from noisefx.passes.study import SweepError

DEFAULT_OUT = Path("out/report")


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Add ``report`` to ``sub`` (a subparsers action of ``noisefx``'s parser)."""
    names = ", ".join(sweeps())
    report = sub.add_parser(
        "report", help="error against run time: run a sweep, write CSV, Markdown and a plot",
        description="Run the sweep NAME (a list of settings, each measured for run time and "
        "error against a reference) and write DIR/NAME.csv, DIR/NAME.md and DIR/NAME.png "
        "(error against time, log-log, the Pareto front marked; needs the optional 'report' "
        "extra, matplotlib - without it the plot is skipped). Each file is written atomically "
        "after the whole sweep ran; the Markdown table is also printed. `noisefx report "
        "--list` names the sweeps.")
    report.add_argument("name", metavar="NAME", nargs="?",
                        help=f"the sweep to run: {names} (see --list)")
    report.add_argument("--list", action="store_true", help="name every sweep with its doc")
    report.add_argument("--quick", action="store_true",
                        help="a reduced sweep that runs in seconds (keeps its key rows)")
    report.add_argument("--out", type=Path, default=DEFAULT_OUT, metavar="DIR",
                        help=f"output folder (default: {DEFAULT_OUT})")
    report.add_argument("--set", dest="sets", action="append", default=[],
                        metavar="SECTION.KEY=VALUE",
                        help="override a setting of a scene-based sweep's base scene "
                        "(repeatable); sweeps that are not scene-based reject it")
    add_backend(report)


def _usage(message: str) -> Exception:
    return UsageError(message)


def run(args: argparse.Namespace) -> int:
    """Carry out ``noisefx report`` for parsed ``args``; returns the exit status."""
    if args.list:
        table = sweeps()
        width = max((len(n) for n in table), default=0)
        for name, sweep in table.items():
            print(f"{name:<{width}}  {sweep.doc}")
        return 0
    if not args.name:
        raise _usage("name a sweep (noisefx report --list shows them)")
    try:
        sweep = get_sweep(args.name)
        check_sets(sweep, args.sets)
    except SweepError as exc:
        raise _usage(str(exc)) from None
    if args.out.exists() and not args.out.is_dir():
        raise _usage(f"--out {args.out} exists and is not a folder")
    gl = None
    if sweep.needs_gl:
        gl = create_headless(args.backend)
    progress = Progress()
    try:
        result = run_sweep(sweep, gl.ctx if gl else None,
                           f"{gl.backend}: {gl.renderer}" if gl else "no GL", args.quick,
                           args.sets, progress, say)
    finally:
        progress.close()
        if gl is not None:
            gl.release()
    paths, notes = write_report(result, args.out)
    print(markdown_text(result), end="")
    for note in notes:
        print(f"noisefx report: {note}", file=sys.stderr)
    print(f"wrote {', '.join(str(p) for p in paths)} ({len(result.rows)} rows, "
          f"{len(result.front)} on the Pareto front; {result.seconds:.1f} s)", file=sys.stderr)
    return 0
