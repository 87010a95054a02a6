"""Writing a sweep's rows: ``NAME.csv``, ``NAME.md`` and ``NAME.png`` (error against time).

Columns, in order: ``case``, the settings keys (in order of first appearance), ``seconds``,
``error``, the sweep's extra columns, ``pareto`` (1 on the front; with the sweep's
``front_by``, on its group's front: one front per noise function). CSV floats are written with
``repr`` (they read back exactly); a missing value or ``nan`` is an empty cell. The Markdown
file opens with one line naming the sweep, the renderer, the date and what was measured.

The plot is log-log, error against time: every row with a reference is a point (coloured by
the sweep's ``group_by`` setting), the Pareto front (each group's) is ringed, joined and
labelled, and so are
the sweep's ``highlight`` rows (a purple star); rows
without a reference (``nan`` error) are vertical lines at their time. Zero errors sit on a floor
a decade below the smallest non-zero one (said in the legend). It is drawn with matplotlib's
Agg canvas (no window, no global backend switch); matplotlib is the optional ``report`` extra,
and without it the PNG is skipped with one note.

Every file is produced in memory first, then written to a temporary file beside its target and
renamed into place: an error or Ctrl-C leaves no half-written file.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from noisefx.analysis.sweep import Row, SweepResult
from noisefx.atomic import write_bytes_atomic

NO_MATPLOTLIB = "matplotlib is not installed (pip install 'noisefx[report]'): no plot"


def columns(result: SweepResult) -> list[str]:
    """The header of the CSV and Markdown tables (see the module docstring)."""
    keys: dict[str, None] = {}
    for row in result.rows:
        keys.update(dict.fromkeys(row.settings))
    return ["case", *keys, "seconds", "error", *result.sweep.columns, "pareto"]


def _cells(result: SweepResult) -> list[dict[str, Any]]:
    front = set(result.front)
    return [{"case": r.label, **r.settings, "seconds": r.seconds, "error": r.error, **r.extra,
             "pareto": int(i in front)} for i, r in enumerate(result.rows)]


def _csv_value(value: Any) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return ""
    return repr(value) if isinstance(value, float) else str(value)


def csv_text(result: SweepResult) -> str:
    """The rows as CSV (see the module docstring)."""
    head = columns(result)
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(head)
    for cells in _cells(result):
        writer.writerow([_csv_value(cells.get(k)) for k in head])
    return buf.getvalue()


def _md_value(value: Any) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "-"
    if isinstance(value, float):
        return f"{value:.3g}"
    return str(value).replace("|", "\\|")


def header_line(result: SweepResult) -> str:
    """One line: sweep, renderer, date, what the time and error are."""
    sweep = result.sweep
    mode = " (--quick)" if result.quick else ""
    sets = f"; --set {' '.join(result.sets)}" if result.sets else ""
    fronts = (f"the Pareto fronts, one per {sweep.front_by}" if sweep.front_by
              else "the Pareto front")
    return (f"`noisefx report {sweep.name}`{mode}: {sweep.doc}. Renderer: {result.renderer or '?'};"
            f" {result.date}; time = {sweep.time_label}; error = {sweep.error_label}{sets}; "
            f"{len(result.rows)} rows, {len(result.front)} on {fronts} (pareto = 1).")


def markdown_text(result: SweepResult) -> str:
    """The header line and a Markdown table of the rows."""
    head = columns(result)
    notes = ["", result.sweep.notes] if result.sweep.notes else []
    lines = [header_line(result), *notes, "", "| " + " | ".join(head) + " |",
             "|" + "---|" * len(head)]
    for cells in _cells(result):
        lines.append("| " + " | ".join(_md_value(cells.get(k)) for k in head) + " |")
    return "\n".join(lines) + "\n"


def _matplotlib() -> tuple[Any, Any] | None:
    """(Figure, FigureCanvasAgg), or None when matplotlib is not installed."""
    try:
        import matplotlib  # noqa: F401  (first: a blocked package fails here, not below)
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError:
        return None
    return Figure, FigureCanvasAgg


def plot_png(result: SweepResult) -> bytes | None:
    """The error-against-time plot as PNG bytes; None without matplotlib."""
    mpl = _matplotlib()
    if mpl is None:
        return None
    figure_cls, canvas_cls = mpl
    fig = figure_cls(figsize=(9, 6.5), dpi=110)
    canvas_cls(fig)
    ax = fig.add_subplot()
    rows = result.rows
    scored = [i for i, r in enumerate(rows)
              if math.isfinite(r.seconds) and r.seconds > 0 and math.isfinite(r.error)]
    positive = [rows[i].error for i in scored if rows[i].error > 0]
    floor = min(positive) / 10 if positive else 1e-12

    def y(r: Row) -> float:
        return r.error if r.error > 0 else floor

    _plot_cases(ax, result, scored, y)
    if any(rows[i].error <= 0 for i in scored):
        ax.axhline(floor, color="0.7", lw=0.8, ls=":", label=f"error 0 drawn at {floor:.1e}")
    _plot_front(ax, result, y)
    _plot_marked(ax, result, scored, y)
    timed = _plot_timed(ax, rows)
    _label_axes(ax, result)
    if scored or timed:
        ax.legend(fontsize=7, loc="best")
    buf = io.BytesIO()
    fig.savefig(buf, format="png", bbox_inches="tight")   # keeps labels past the axes
    return buf.getvalue()


def _plot_cases(ax: Any, result: SweepResult, scored: list[int],
                y: Callable[[Row], float]) -> None:
    """Every scored row, one colour per value of the sweep's ``group_by`` setting."""
    rows, group = result.rows, result.sweep.group_by
    groups = list(dict.fromkeys(str(rows[i].settings.get(group, "")) for i in scored))
    for g in groups:
        members = [rows[i] for i in scored if str(rows[i].settings.get(group, "")) == g]
        ax.scatter([r.seconds for r in members], [y(r) for r in members], s=18, alpha=0.75,
                   label=f"{group} = {g}" if group else "cases")


def _plot_front(ax: Any, result: SweepResult, y: Callable[[Row], float]) -> None:
    """The Pareto front: a step line per ``front_by`` value, circled and labelled points."""
    front = sorted((result.rows[i] for i in result.front), key=lambda r: r.seconds)
    by = result.sweep.front_by
    for g in dict.fromkeys(str(r.settings.get(by, "")) for r in front):   # one line per front
        line = [r for r in front if str(r.settings.get(by, "")) == g]
        ax.step([r.seconds for r in line], [y(r) for r in line], where="post", color="k",
                lw=1.0, alpha=0.6)
    if front:
        ax.scatter([r.seconds for r in front], [y(r) for r in front], s=70, facecolors="none",
                   edgecolors="k", lw=1.2,
                   label=f"Pareto front per {by}" if by else "Pareto front")
        for k, r in enumerate(front):   # alternate above/below: neighbours often sit close
            ax.annotate(r.label, (r.seconds, y(r)), xytext=(6, 5 if k % 2 == 0 else -11),
                        textcoords="offset points", fontsize=7)


def _plot_marked(ax: Any, result: SweepResult, scored: list[int],
                 y: Callable[[Row], float]) -> None:
    """The sweep's highlighted rows (e.g. the scene's own settings) off the front, starred."""
    rows = result.rows
    marked = result.sweep.highlight or (lambda _: False)
    for r in (rows[i] for i in scored if i not in result.front and marked(rows[i])):
        ax.scatter([r.seconds], [y(r)], s=90, marker="*", color="tab:purple", zorder=3)
        ax.annotate(r.label, (r.seconds, y(r)), xytext=(6, -12), textcoords="offset points",
                    fontsize=7, fontweight="bold", color="tab:purple")


def _plot_timed(ax: Any, rows: Sequence[Row]) -> list[Row]:
    """Rows timed without a reference error, as labelled vertical lines; those rows."""
    timed = [r for r in rows if not math.isfinite(r.error)
             and math.isfinite(r.seconds) and r.seconds > 0]
    for r in timed:
        ax.axvline(r.seconds, color="tab:red", lw=0.9, ls="--", alpha=0.7)
        ax.annotate(r.label, (r.seconds, 0.98), xycoords=("data", "axes fraction"),
                    rotation=90, va="top", ha="right", fontsize=7, color="tab:red")
    if timed:
        ax.plot([], [], color="tab:red", ls="--", label="no reference (time only)")
    return timed


def _label_axes(ax: Any, result: SweepResult) -> None:
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(f"time: {result.sweep.time_label}")
    ax.set_ylabel(f"error: {result.sweep.error_label}")
    ax.set_title(f"{result.sweep.name} - {result.renderer or '?'} - {result.date}", fontsize=9)
    ax.grid(True, which="both", lw=0.3, alpha=0.5)


def write_report(result: SweepResult, out: Path) -> tuple[list[Path], list[str]]:
    """Write ``out/NAME.csv``, ``.md`` and ``.png`` (each atomically; ``out`` is created).

    Returns (paths written, notes for the user - e.g. that the plot was skipped).
    """
    name = result.sweep.name
    files: list[tuple[Path, bytes]] = [
        (out / f"{name}.csv", csv_text(result).encode()),
        (out / f"{name}.md", markdown_text(result).encode())]
    notes: list[str] = []
    png = plot_png(result)
    if png is None:
        notes.append(NO_MATPLOTLIB)
    else:
        files.append((out / f"{name}.png", png))
    out.mkdir(parents=True, exist_ok=True)
    for path, data in files:
        write_bytes_atomic(path, data)
    return [p for p, _ in files], notes


def read_csv(path: Path) -> list[dict[str, str]]:
    """The rows of a written CSV as dicts of strings (tests, later tools)."""
    with path.open(newline="") as handle:
        return list(csv.DictReader(handle))

