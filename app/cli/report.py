"""``noisefx report NAME | all | extremes | --list``: run one sweep and write its CSV, Markdown
and plot; or every sweep and the extreme cases with ``report.md`` linking them; or only the
extreme cases.

The sweeps are the registered ones (:func:`noisefx.analysis.studies.sweeps`: the noise
library's and every effect's) and so are the extreme cases
(:func:`noisefx.analysis.studies.extremes`); none is named here. Everything that can be
checked is checked before a GL context is made or anything is written: the sweep name (with a
did-you-mean), ``--set`` on a sweep that takes none (``all`` and ``extremes`` take none), an
``--out`` that is a file - one line, exit 2. ``all`` and ``extremes`` exit 1 when a sweep
raised or a case does not hold (after writing every file).
"""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path

from noisefx.analysis import extremes as extreme_cases
from noisefx.analysis.report import goals_line, summary_lines, write_report
from noisefx.analysis.report_all import PAGE, Machine, RecordingScenes, SweepEntry, run_all
from noisefx.analysis.studies import ALL, EXTREMES, sweeps
from noisefx.analysis.sweep import Progress, check_overrides, get_sweep, run_sweep
from noisefx.cli.common import (
    UsageError,
    add_backend,
    add_quiet,
    check_output_folder,
    display,
    say_on,
)
from noisefx.gl.context import GLContext, create_headless
from noisefx.schema.override import parse_override
from noisefx.study.harness import SweepError

DEFAULT_OUT = Path("out/report")
ALL_DOC = (f"every sweep above, then the extreme cases; DIR/{PAGE} links each sweep's files")
EXTREMES_DOC = ("every effect's stiff and extreme cases (case, expected, measured, holds): "
                "DIR/extremes.md and .csv")


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Add ``report`` to ``sub`` (a subparsers action of ``noisefx``'s parser)."""
    names = ", ".join(sweeps())
    report = sub.add_parser(
        "report", help="error against run time: run a sweep, write CSV, Markdown and a plot",
        description="Run the sweep NAME (a list of settings, each measured for run time and "
        "error against a reference) and write DIR/NAME.csv, DIR/NAME.md and DIR/NAME.png "
        "(error against time, log-log, the Pareto front marked; needs the optional 'report' "
        "extra, matplotlib - without it the plot is skipped). Each file is written atomically "
        "after the whole sweep ran; the terminal gets a summary (rows, the goals met or not, the "
        "files written; the table is in DIR/NAME.md). `noisefx report all` "
        f"runs every sweep, each writing its files, then the extreme cases, and writes "
        f"DIR/{PAGE}: the renderer, GL version, CPU cores and load, resolutions, date and "
        "command line, a link to each sweep's CSV, table and plot, and the extreme cases' "
        "table (one progress bar across the sweeps). `noisefx report extremes` runs only the "
        "extreme cases. Both exit 1 when a sweep raised or a case does not hold. `noisefx "
        "report --list` names the sweeps.")
    report.add_argument("name", metavar="NAME", nargs="?",
                        help=f"the sweep to run: {names}; or {ALL} or {EXTREMES} (see --list)")
    report.add_argument("--list", action="store_true", help="name every sweep with its doc")
    report.add_argument("--quick", action="store_true",
                        help="a reduced sweep that runs in seconds (keeps its key rows); with "
                        f"{ALL} or {EXTREMES}, also only the extreme cases marked quick")
    report.add_argument("--out", type=Path, default=DEFAULT_OUT, metavar="DIR",
                        help=f"output folder (default: {DEFAULT_OUT})")
    report.add_argument("--set", dest="sets", action="append", default=[],
                        metavar="SECTION.KEY=VALUE",
                        help="override a setting of a scene-based sweep's base scene "
                        "(repeatable); sweeps that are not scene-based reject it")
    add_quiet(report)
    add_backend(report)


def _usage(message: str) -> Exception:
    return UsageError(message)


def run(args: argparse.Namespace) -> int:
    """Carry out ``noisefx report`` for parsed ``args``; returns the exit status."""
    if args.list:
        table = {name: sweep.doc for name, sweep in sweeps().items()}
        table.update({ALL: ALL_DOC, EXTREMES: EXTREMES_DOC})
        width = max(len(n) for n in table)
        for name, doc in table.items():
            print(f"{name:<{width}}  {doc}")
        return 0
    if not args.name:
        raise _usage("name a sweep (noisefx report --list shows them)")
    if args.name in (ALL, EXTREMES):
        return _run_many(args)
    try:
        sweep = get_sweep(args.name)
        overrides = check_overrides(sweep, [parse_override(text) for text in args.sets])
    except SweepError as exc:
        raise _usage(str(exc)) from None
    check_output_folder(args.out, "--out")
    gl = None
    if sweep.needs_gl:
        gl = create_headless(args.backend)
    shown = display(args)
    progress = Progress(shown)
    scenes = RecordingScenes()
    try:
        result = run_sweep(sweep, gl.ctx if gl else None,
                           f"{gl.backend}: {gl.renderer}" if gl else "no GL", args.quick,
                           overrides, progress, say_on(shown), scenes)
    finally:
        progress.close()
        if gl is not None:
            gl.release()
    paths, notes = write_report(result, args.out, scenes.sizes)
    for note in notes:        # e.g. no plot without matplotlib: --quiet silences it too
        shown.say(f"noisefx report: {note}")
    for line in summary_lines(result, paths):     # the table is in NAME.md
        shown.say(line)
    return 0


def _machine(gl: GLContext, args: argparse.Namespace) -> Machine:
    argv = getattr(args, "argv", None) or sys.argv[1:]
    return Machine(f"{gl.backend}: {gl.renderer}", gl.version, Machine.cores(),
                   shlex.join(["noisefx", *argv]))


def _run_many(args: argparse.Namespace) -> int:
    """``report all`` and ``report extremes``."""
    if args.sets:
        raise _usage(f"report {args.name} takes no --set overrides (each sweep has its own "
                     f"scenes), got {args.sets[0]!r}")
    check_output_folder(args.out, "--out")
    gl = create_headless(args.backend)
    shown = display(args)
    progress = Progress(shown)
    try:
        machine = _machine(gl, args)
        if args.name == ALL:
            result = run_all(gl.ctx, machine, args.out, args.quick, progress, say_on(shown))
            problems, seconds = result.problems, result.seconds
            written = [args.out / PAGE]
            summary = [f"{e.sweep.name}: {_entry_line(e)}" for e in result.entries]
            if result.extremes is not None:
                summary.append(f"extremes: {extreme_cases.summary_line(result.extremes)}")
        else:
            found = extreme_cases.run_extremes(gl.ctx, machine.renderer, args.quick,
                                               progress, say_on(shown))
            written = extreme_cases.write_extremes(found, args.out)
            problems = [f"{r.effect}: {r.case.name}: {r.error or '; '.join(r.failures)}"
                        for r in found.failed]
            seconds = found.seconds
            summary = [f"extremes: {extreme_cases.summary_line(found)}"]
    finally:
        progress.close()
        gl.release()
    for line in problems:
        print(f"noisefx report: {line}", file=sys.stderr)
    for line in summary:      # the tables are in the files written
        shown.say(line)
    shown.say(f"wrote {', '.join(str(p) for p in written)} ({seconds:.1f} s"
              f"{f'; {len(problems)} problems' if problems else ''})")
    return 1 if problems else 0


def _entry_line(entry: SweepEntry) -> str:
    """One sweep of ``report all``: its rows and goals, or that it raised."""
    if entry.result is None:
        return f"raised ({entry.error})"
    return f"{len(entry.result.rows)} rows, {goals_line(entry.result)}"
