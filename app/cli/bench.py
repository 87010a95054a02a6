"""``noisefx bench WHAT``: one subcommand per registered benchmark (the noise library's and
every effect's, :func:`noisefx.analysis.studies.benches`), each with its own options plus
``--json`` and ``--backend``; none is named here.

Without ``--json`` the benchmark's table is printed; with it one JSON object: the bench's data
with ``bench``, ``command`` (the exact command line), ``date``, ``renderer``, ``backend``,
``gl_version``, ``cpu_count`` and ``table`` beside it, so a saved result
(``docs/bench/*.json``) says what produced it; and what makes runs comparable: the load average
before and after (``load_before``, ``load_after``: 1, 5, 15 minutes) and ``reference_ms``, the
median ms of the fixed reference pass (:mod:`noisefx.study.reference_pass`) timed after the
bench in the same run, at ``reference_size``.
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import time
from collections.abc import Callable

from noisefx.analysis.studies import benches
from noisefx.cli.common import Parser, UsageError, add_backend, add_quiet, display, say_on
from noisefx.gl.context import create_headless
from noisefx.scene.studies import SceneStudies
from noisefx.study.harness import Bench, Session, SweepError
from noisefx.study.options import add_arguments, options_from
from noisefx.study.reference_pass import REFERENCE_SIZE, load_average, reference_ms


def add_parser(sub: argparse._SubParsersAction) -> None:
    table = benches()
    bench = sub.add_parser("bench", help=f"benchmarks ({', '.join(table)})",
                           description="Measure on this renderer; print a table (--json: JSON).")
    what = bench.add_subparsers(dest="bench", metavar="WHAT", parser_class=Parser)
    what.required = True
    for item in table.values():
        p = what.add_parser(item.name, help=item.help, description=item.description)
        add_arguments(p, item.options)
        p.add_argument("--json", action="store_true", help="print JSON")
        add_quiet(p)
        add_backend(p)


def _session(ctx: object, renderer: str, say: Callable[[str], None]) -> Session:
    return Session(ctx, renderer, quick=False, scenes=SceneStudies(), say=say)


def run(args: argparse.Namespace) -> int:
    item: Bench = benches()[args.bench]
    opts = options_from(item.options, vars(args))    # typed: nothing below sees argparse
    shown = display(args)
    if item.check is not None:
        try:
            item.check(_session(None, "", say_on(shown)), opts)      # before any GL context
        except (SweepError, ValueError) as exc:
            raise UsageError(str(exc).splitlines()[0]) from None
    load_before = load_average()
    gl = create_headless(args.backend)
    try:
        session = _session(gl.ctx, gl.renderer, say_on(shown))
        try:
            result = item.run(session, opts)
        finally:
            session.close()
        if args.json:
            machine = {"load_before": load_before, "load_after": load_average(),
                       "reference_ms": reference_ms(gl.ctx),
                       "reference_size": list(REFERENCE_SIZE)}
            print(json.dumps({**document(item, args, gl, result.data, result.table),
                              **machine}, indent=2))
        else:
            print(result.table)
        return 0
    finally:
        gl.release()


def document(item: Bench, args: argparse.Namespace, gl: object, data: dict, table: str) -> dict:
    """The ``--json`` object: what ran (``args.argv``, the command line as given), where and
    when, the data and the table."""
    argv = ["noisefx", *getattr(args, "argv", ["bench", item.name])]
    return {"bench": item.name, "command": shlex.join(argv),
            "date": time.strftime("%Y-%m-%dT%H:%M:%S%z"), "backend": gl.backend,
            "renderer": gl.renderer, "gl_version": gl.version, "cpu_count": os.cpu_count(),
            **data, "table": table}
