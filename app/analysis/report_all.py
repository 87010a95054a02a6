"""``noisefx report all``: every registered sweep, then every declared extreme case, and one
page, ``report.md``, that links them.

Each sweep runs as ``noisefx report NAME`` would (the same cases, the same files:
``NAME.csv``, ``NAME.md``, ``NAME.png``, written as soon as that sweep is done), on one GL
context; a sweep that raises is recorded on the page and the others still run. The extreme
cases follow (:mod:`noisefx.analysis.extremes`: ``extremes.md`` and ``extremes.csv``, and
their table on the page). ``report.md`` opens with what the figures were measured on - the
renderer, the GL version, the CPU cores and their load average before and after, the
resolutions the sweeps rendered at (recorded from the scenes they hosted), the date and the
exact command line - then a table of the sweeps with links to their files, their plots, and
the extreme cases' table.
"""

from __future__ import annotations

import os
import time
import traceback
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from noisefx.analysis.extremes import (
    ExtremesResult,
    run_extremes,
    summary_line,
    table_markdown,
    write_extremes,
)
from noisefx.analysis.report import write_report
from noisefx.analysis.studies import sweeps as registered_sweeps
from noisefx.analysis.sweep import Progress, SweepResult, run_sweep
from noisefx.atomic import write_bytes_atomic
from noisefx.scene.studies import SceneStudies
from noisefx.study.extreme import ExtremeCase
from noisefx.study.harness import Sweep

PAGE = "report.md"


class RecordingScenes(SceneStudies):
    """The scene access studies get, noting the size of every scene it hosts (what a sweep
    rendered at; standalone build contexts and noise passes render no scene)."""

    def __init__(self) -> None:
        self.sizes: list[tuple[int, int]] = []

    def host(self, ctx: Any, config: Any) -> Any:
        size = (int(config.render.size[0]), int(config.render.size[1]))
        if size not in self.sizes:
            self.sizes.append(size)
        return super().host(ctx, config)


@dataclass(frozen=True)
class Machine:
    """What the figures were measured on and how they were asked for."""

    renderer: str
    gl_version: str
    cpus: int
    command: str

    @staticmethod
    def cores() -> int:
        """The CPU cores this process may run on (its affinity), else ``os.cpu_count()``."""
        try:
            return len(os.sched_getaffinity(0))
        except AttributeError:      # not on Linux
            return os.cpu_count() or 1


@dataclass
class SweepEntry:
    """One sweep of the run: its result and files, or the error it raised."""

    sweep: Sweep
    result: SweepResult | None = None
    files: list[Path] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    error: str = ""
    sizes: list[tuple[int, int]] = field(default_factory=list)
    seconds: float = 0.0


@dataclass
class AllResult:
    """Everything ``report all`` ran, with the machine, the load and the dates."""

    machine: Machine
    quick: bool
    entries: list[SweepEntry]
    extremes: ExtremesResult | None
    started: str
    finished: str
    seconds: float
    load_before: tuple[float, float, float]
    load_after: tuple[float, float, float]

    @property
    def problems(self) -> list[str]:
        """One line per sweep that raised and per extreme case that does not hold."""
        lines = [f"sweep {e.sweep.name}: {e.error}" for e in self.entries if e.error]
        if self.extremes is not None:
            lines += [f"extreme case {r.effect}: {r.case.name}: "
                      f"{r.error or '; '.join(r.failures)}" for r in self.extremes.failed]
        return lines


def _load() -> tuple[float, float, float]:
    try:
        return os.getloadavg()
    except OSError:
        return (float("nan"),) * 3


def _error_text(exc: BaseException) -> str:
    last = traceback.extract_tb(exc.__traceback__)[-1]
    return f"{type(exc).__name__}: {exc} ({Path(last.filename).name}:{last.lineno})".replace(
        "\n", " ")


def run_all(ctx: Any, machine: Machine, out: Path, quick: bool = False,
            progress: Progress | None = None, say: Callable[[str], None] = lambda text: None,
            sweeps: Mapping[str, Sweep] | None = None,
            extreme_table: Mapping[str, Sequence[ExtremeCase]] | None = None,
            with_extremes: bool = True) -> AllResult:
    """Run every sweep (``sweeps``: default every registered one) writing its files into
    ``out`` as it finishes, then the extreme cases (``extreme_table``: default every declared
    one; none with ``with_extremes=False``), then write ``out/report.md``."""
    table = registered_sweeps() if sweeps is None else dict(sweeps)
    stages = len(table) + (1 if with_extremes else 0)
    started, load_before, t0 = time.strftime("%Y-%m-%d %H:%M"), _load(), time.perf_counter()
    entries: list[SweepEntry] = []
    for k, sweep in enumerate(table.values(), start=1):
        if progress is not None:
            progress.stage(k, stages, sweep.name)
        entry = SweepEntry(sweep)
        scenes = RecordingScenes()
        start = time.perf_counter()
        try:
            result = run_sweep(sweep, ctx if sweep.needs_gl else None,
                               machine.renderer if sweep.needs_gl else "no GL", quick, (),
                               progress, say, scenes)
            entry.result = result
            entry.files, entry.notes = write_report(result, out, scenes.sizes)
        except Exception as exc:    # on the page; the other sweeps still run
            entry.error = _error_text(exc)
        entry.seconds, entry.sizes = time.perf_counter() - start, scenes.sizes
        entries.append(entry)
    extremes = None
    if with_extremes:
        if progress is not None:
            progress.stage(stages, stages, "extremes")
        extremes = run_extremes(ctx, machine.renderer, quick, progress, say, extreme_table)
        write_extremes(extremes, out)
    result = AllResult(machine, quick, entries, extremes, started,
                       time.strftime("%Y-%m-%d %H:%M"), time.perf_counter() - t0, load_before,
                       _load())
    out.mkdir(parents=True, exist_ok=True)
    write_bytes_atomic(out / PAGE, page_markdown(result).encode())
    return result


def _size(size: tuple[int, int]) -> str:
    return f"{size[0]}x{size[1]}"


def _minutes(seconds: float) -> str:
    m, s = divmod(round(seconds), 60)
    return f"{m} min {s:02d} s" if m else f"{s} s"


def _links(entry: SweepEntry) -> str:
    kinds = {".csv": "CSV", ".md": "table", ".png": "plot"}
    return " · ".join(f"[{kinds.get(p.suffix, p.suffix)}]({p.name})" for p in entry.files)


def _cell(text: object) -> str:
    return " ".join(str(text).split()).replace("|", "\\|")


def header_lines(result: AllResult) -> list[str]:
    """The page's opening: title, the command, and the table of what it ran on."""
    m = result.machine
    b, a = result.load_before, result.load_after
    sizes: dict[str, list[str]] = {}
    for e in result.entries:
        for size in e.sizes:
            sizes.setdefault(_size(size), []).append(e.sweep.name)
    resolution = "; ".join(f"{s} ({', '.join(names)})" for s, names in sizes.items()) or "-"
    mode = (" `--quick`: each sweep's reduced cases (kept rows: its goals and targets), and "
            "the extreme cases marked quick." if result.quick else "")
    return [
        "# noisefx report", "",
        f"Every registered sweep (error against run time) and every effect's stiff and extreme "
        f"cases, from one command.{mode}", "",
        "| | |", "|---|---|",
        f"| command | `{_cell(m.command)}` |",
        f"| renderer | {_cell(m.renderer)} |",
        f"| GL version | {_cell(m.gl_version)} |",
        f"| CPU cores | {m.cpus}; load average (1, 5, 15 min) {b[0]:.2f}, {b[1]:.2f}, "
        f"{b[2]:.2f} at the start, {a[0]:.2f}, {a[1]:.2f}, {a[2]:.2f} at the end |",
        f"| resolution | {resolution} (the scenes each sweep rendered; the others render none) |",
        f"| date | {result.started} to {result.finished} ({_minutes(result.seconds)}) |",
        ""]


def sweeps_table(result: AllResult) -> list[str]:
    """One row per sweep: what it measured, rows, points on its front(s), time, files."""
    lines = ["| sweep | what | rows | on the front | rendered at | time | files |",
             "|---|---|---|---|---|---|---|"]
    for e in result.entries:
        s = e.sweep
        if e.result is None:
            rows, front, files = "-", "-", f"**error**: {_cell(e.error)}"
        else:
            rows = str(len(e.result.rows))
            per = f" (one front per {s.front_by})" if s.front_by else ""
            front = f"{len(e.result.front)}{per}"
            files = _links(e) + "".join(f" ({_cell(n)})" for n in e.notes)
        at = ", ".join(_size(x) for x in e.sizes) or "-"
        name = f"[{s.name}]({s.name}.md)" if e.files else s.name
        lines.append(f"| {name} | {_cell(s.doc)} | {rows} | {front} | {at} | "
                     f"{_minutes(e.seconds)} | {files} |")
    return lines


def page_markdown(result: AllResult) -> str:
    """``report.md``: the header, the sweeps with their files and plots, the extreme cases."""
    lines = [*header_lines(result), "## Sweeps", "",
             "Each sweep's files are what `noisefx report NAME` writes: the rows as CSV, the "
             "same as a Markdown table with what each column means, and the plot (log-log: "
             "error against time with the Pareto front ringed, or against the setting the "
             "sweep names - noise-precision: |x|).", "", *sweeps_table(result), ""]
    for e in result.entries:
        plot = next((p for p in e.files if p.suffix == ".png"), None)
        if plot is not None:
            against = e.sweep.plot_x[0] if e.sweep.plot_x else "time"
            lines += [f"### {e.sweep.name}", "", f"![{e.sweep.name}: error against {against}]"
                      f"({plot.name})", ""]
    if result.extremes is not None:
        x = result.extremes
        lines += ["## Stiff and extreme cases", "",
                  f"Declared in each effect's `studies/extremes.py`, run one by one (the tests "
                  f"run the same declarations: `tests/test_extremes.py`); {summary_line(x)}. "
                  "Also in [extremes.md](extremes.md) and [extremes.csv](extremes.csv) (every "
                  "figure).",
                  "", table_markdown(x), ""]
    problems = result.problems
    if problems:
        lines += ["## Problems", "", *[f"- {_cell(p)}" for p in problems], ""]
    return "\n".join(lines)
