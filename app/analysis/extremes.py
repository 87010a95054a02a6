"""Running every declared stiff and extreme case and writing them as a table.

The cases are each effect's ``EXTREMES`` (:func:`noisefx.analysis.studies.extremes`,
declared with :mod:`noisefx.passes.extreme`). :func:`run_extremes` runs them one by one, each
in its own :class:`~noisefx.passes.study.Session` (so nothing one case made leaks into the
next), and records what it measured, which checks failed, a raised error instead of a
measurement, and a GL error left behind (``ctx.error`` is read after every case: one fails the
case). ``noisefx report extremes`` writes ``extremes.md`` (case · expected · measured ·
holds) and ``extremes.csv`` (the same, with every figure as JSON); ``noisefx report all``
adds the table to ``report.md``.
"""

from __future__ import annotations

import csv
import io
import json
import math
import time
import traceback
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from noisefx.analysis.studies import extremes
from noisefx.atomic import write_bytes_atomic
from noisefx.passes.extreme import ExtremeCase, Measured
from noisefx.passes.study import Scenes, Session
from noisefx.scene.studies import SceneStudies

NAME = "extremes"        # the files' stem and the report name (`noisefx report extremes`)


@dataclass(frozen=True)
class ExtremeRow:
    """One case as run: its effect, the declaration, what it measured (None when it raised or
    was not run), the checks that failed, the error it raised, wall seconds."""

    effect: str
    case: ExtremeCase
    measured: Measured | None
    failures: tuple[str, ...] = ()
    error: str = ""
    seconds: float = 0.0
    skipped: bool = False        # left out of a --quick run

    @property
    def holds(self) -> bool | None:
        """True or False once run, None when skipped."""
        if self.skipped:
            return None
        return self.measured is not None and not self.error and not self.failures

    @property
    def measured_text(self) -> str:
        """What the report's "measured" column says."""
        if self.skipped:
            return "not run (--quick)"
        if self.error:
            return f"error: {self.error}"
        return self.measured.text if self.measured is not None else ""

    @property
    def holds_text(self) -> str:
        """What the report's "holds" column says: yes, no (and the failed checks), or -."""
        if self.holds is None:
            return "-"
        if self.holds:
            return "yes"
        return "**no**" + (f": {'; '.join(self.failures)}" if self.failures else "")


@dataclass(frozen=True)
class ExtremesResult:
    """Every case of one run and what it ran on."""

    rows: list[ExtremeRow]
    renderer: str
    date: str
    quick: bool
    seconds: float

    @property
    def failed(self) -> list[ExtremeRow]:
        """The rows that ran and do not hold."""
        return [r for r in self.rows if r.holds is False]


def plan(quick: bool, table: Mapping[str, Sequence[ExtremeCase]] | None = None
         ) -> list[tuple[str, ExtremeCase, bool]]:
    """(effect, case, runs) for every declared case, in registry order; ``runs`` is False for a
    case with ``quick=False`` in a quick run."""
    table = extremes() if table is None else table
    return [(effect, case, case.quick or not quick)
            for effect, cases in table.items() for case in cases]


def run_case(case: ExtremeCase, session: Session) -> tuple[Measured | None, list[str], str]:
    """(measured, failed checks, error text) of one case in ``session``; a GL error left on
    ``session.ctx`` is a failed check, an exception (not Ctrl-C) the error text."""
    ctx = session.ctx
    if ctx is not None:
        _ = ctx.error                         # start clean
    try:
        measured = case.run(session)
    except Exception as exc:   # reported in the table: the other cases still run
        last = traceback.extract_tb(exc.__traceback__)[-1]
        where = f" ({Path(last.filename).name}:{last.lineno})"
        return None, [], f"{type(exc).__name__}: {exc}{where}".replace("\n", " ")
    finally:
        session.close()
    failures = case.failures(measured)
    if ctx is not None and ctx.error != "GL_NO_ERROR":
        failures.append("no GL error left behind")
    return measured, failures, ""


def run_extremes(ctx: Any, renderer: str, quick: bool = False,
                 progress: Callable[[int, int, str], None] | None = None,
                 say: Callable[[str], None] = lambda text: None,
                 table: Mapping[str, Sequence[ExtremeCase]] | None = None,
                 scenes: Scenes | None = None) -> ExtremesResult:
    """Run every declared case (``table``: default every registered effect's), each in a fresh
    session on ``ctx``; ``progress(i, n, "effect: case")`` as each starts."""
    todo = plan(quick, table)
    start = time.perf_counter()
    rows: list[ExtremeRow] = []
    for i, (effect, case, runs) in enumerate(todo, start=1):
        if not runs:
            rows.append(ExtremeRow(effect, case, None, skipped=True))
            continue
        if progress:
            progress(i, len(todo), f"{effect}: {case.name}")
        session = Session(ctx, renderer, quick, (), scenes or SceneStudies(), say)
        t0 = time.perf_counter()
        measured, failures, error = run_case(case, session)
        rows.append(ExtremeRow(effect, case, measured, tuple(failures), error,
                               time.perf_counter() - t0))
    return ExtremesResult(rows, renderer, time.strftime("%Y-%m-%d %H:%M"), quick,
                          time.perf_counter() - start)


def _cell(text: object) -> str:
    return " ".join(str(text).split()).replace("|", "\\|")


def table_markdown(result: ExtremesResult) -> str:
    """The table: effect · case · expected · measured · holds · s."""
    lines = ["| effect | case | expected | measured | holds | s |", "|---|---|---|---|---|---|"]
    for r in result.rows:
        seconds = "-" if r.skipped else f"{r.seconds:.1f}"
        lines.append(f"| {r.effect} | {_cell(r.case.name)} | {_cell(r.case.expected)} | "
                     f"{_cell(r.measured_text)} | {_cell(r.holds_text)} | {seconds} |")
    return "\n".join(lines)


def summary_line(result: ExtremesResult) -> str:
    """How many cases ran, held and failed, and how long they took."""
    ran = [r for r in result.rows if not r.skipped]
    skipped = len(result.rows) - len(ran)
    left = f", {skipped} left out by --quick" if skipped else ""
    return (f"{len(ran)} cases run, {len(ran) - len(result.failed)} hold, "
            f"{len(result.failed)} do not{left}; {result.seconds:.1f} s")


def markdown_text(result: ExtremesResult) -> str:
    """``extremes.md``: one header line (renderer, date, the summary) and the table."""
    mode = " --quick" if result.quick else ""
    return (f"`noisefx report {NAME}{mode}`: every effect's stiff and extreme cases "
            f"(declared in `app/effects/<name>/studies/extremes.py`). Renderer: {result.renderer}; "
            f"{result.date}; {summary_line(result)}.\n\n{table_markdown(result)}\n")


def _json_value(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return repr(value)
    if isinstance(value, Mapping):
        return {str(k): _json_value(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_json_value(v) for v in value]
    if isinstance(value, bool | int | float | str) or value is None:
        return value
    try:
        return float(value)       # numpy scalars
    except (TypeError, ValueError):
        return str(value)


def csv_text(result: ExtremesResult) -> str:
    """``extremes.csv``: effect, case, expected, measured, holds (1, 0 or empty), failed
    (the failed checks, ``; ``-separated), seconds, value (the figures as JSON)."""
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(["effect", "case", "expected", "measured", "holds", "failed", "seconds",
                     "value"])
    for r in result.rows:
        holds = "" if r.holds is None else int(r.holds)
        value = json.dumps(_json_value(dict(r.measured.value)), sort_keys=True) \
            if r.measured is not None else ""
        writer.writerow([r.effect, r.case.name, r.case.expected, r.measured_text, holds,
                         "; ".join(r.failures), "" if r.skipped else repr(r.seconds), value])
    return buf.getvalue()


def write_extremes(result: ExtremesResult, out: Path) -> list[Path]:
    """Write ``out/extremes.md`` and ``out/extremes.csv`` atomically; returns the paths."""
    out.mkdir(parents=True, exist_ok=True)
    files = [(out / f"{NAME}.md", markdown_text(result)), (out / f"{NAME}.csv", csv_text(result))]
    for path, text in files:
        write_bytes_atomic(path, text.encode())
    return [p for p, _ in files]
