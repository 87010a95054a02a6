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
import re
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from noisefx.analysis.plot import (
    Label,
    drawn_text_boxes,
    freeze_layout,
    keep_free,
    new_figure,
    place_labels,
    place_line_labels,
    wrap,
)
from noisefx.analysis.sweep import Row, SweepResult
from noisefx.atomic import write_bytes_atomic
from noisefx.study.harness import Sweep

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
    sets = (f"; --set {' '.join(str(o) for o in result.overrides)}" if result.overrides
            else "")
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


def goals(result: SweepResult) -> list[tuple[Row, bool]]:
    """The rows that state a goal (a ``met`` column that is set) and whether each is met."""
    found = []
    for row in result.rows:
        met = row.extra.get("met", "")
        if met not in ("", None) and not (isinstance(met, float) and math.isnan(met)):
            found.append((row, met in (True, 1, "True", "true", "1")))
    return found


def goals_line(result: SweepResult) -> str:
    """``goals: 4 of 5 met (not met: SSIM asked)``, or ``no goals stated``."""
    found = goals(result)
    if not found:
        return "no goals stated"
    missed = [row.label for row, met in found if not met]
    return (f"goals: {len(found) - len(missed)} of {len(found)} met"
            + (f" (not met: {', '.join(missed)})" if missed else ""))


def summary_lines(result: SweepResult, paths: Sequence[Path]) -> list[str]:
    """What the terminal gets after ``noisefx report NAME``: the run, the goals met or not,
    the files written (the table itself is in NAME.md)."""
    mode = " --quick" if result.quick else ""
    return [f"{result.sweep.name}{mode}: {len(result.rows)} rows, {len(result.front)} on the "
            f"Pareto front, {result.seconds:.1f} s on {result.renderer or '?'}",
            goals_line(result),
            f"wrote {', '.join(str(p) for p in paths)}"]


def size_text(result: SweepResult, sizes: Sequence[tuple[int, int]] = ()) -> str:
    """What the sweep ran at: its own ``size(quick)``, else the scenes' render sizes."""
    if result.sweep.size is not None:
        return result.sweep.size(result.quick)
    return ", ".join(f"{w}x{h}" for w, h in sizes)


def title_text(result: SweepResult, sizes: Sequence[tuple[int, int]] = ()) -> str:
    """The plot's title: sweep, renderer, size, ``--quick`` when it was, date (and the
    ``--set`` overrides), broken between those parts into lines of at most 105 characters."""
    sets = " ".join(str(o) for o in result.overrides)
    parts = [result.sweep.name, result.renderer or "?", size_text(result, sizes),
             "--quick" if result.quick else "", result.date, f"--set {sets}" if sets else ""]
    lines: list[str] = []
    for part in (p for p in parts if p):
        if lines and len(lines[-1]) + 3 + len(part) <= 105:
            lines[-1] += f" - {part}"
        else:
            lines += wrap(part, 105).splitlines()
    return "\n".join(lines)


def plot_figure(result: SweepResult, sizes: Sequence[tuple[int, int]] = ()) -> Any | None:
    """The sweep's figure (matplotlib, Agg canvas), None without matplotlib: error against
    time, or against the sweep's ``plot_x`` setting."""
    if result.sweep.plot_x is not None:
        return _plot_against(result, sizes)
    rows = result.rows
    made = new_figure(*((12, 8.5) if len(rows) > 100 else (9, 6.5)))
    if made is None:
        return None
    fig, ax = made
    scored = [i for i, r in enumerate(rows)
              if math.isfinite(r.seconds) and r.seconds > 0 and math.isfinite(r.error)]
    positive = [rows[i].error for i in scored if rows[i].error > 0]
    floor = min(positive) / 10 if positive else 1e-12

    def y(r: Row) -> float:
        return r.error if r.error > 0 else floor

    _plot_cases(ax, result, scored, y)
    if any(rows[i].error <= 0 for i in scored):
        ax.axhline(floor, color="0.7", lw=0.8, ls=":", label=f"error 0 drawn at {floor:.1e}")
    front = _plot_front(ax, result, y)
    marked = _plot_marked(ax, result, scored, y)
    timed = _plot_timed(ax, rows)
    _label_axes(ax, result, sizes)
    _legend(fig, ax, result)
    renderer = freeze_layout(fig)
    occupied = drawn_text_boxes(fig, renderer)
    keep_free(ax, ((rows[i].seconds, y(rows[i])) for i in scored), occupied)
    place_labels(ax, [*marked, *front], renderer, occupied)
    place_line_labels(ax, timed, renderer, occupied)
    return fig


def plot_png(result: SweepResult, sizes: Sequence[tuple[int, int]] = ()) -> bytes | None:
    """The figure (:func:`plot_figure`) as PNG bytes; None without matplotlib."""
    fig = plot_figure(result, sizes)
    if fig is None:
        return None
    buf = io.BytesIO()
    fig.savefig(buf, format="png")    # the layout keeps every text inside the figure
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


def _goal_text(row: Row, met: bool | None) -> str:
    return row.label if met is None else f"{row.label} ({'met' if met else 'NOT met'})"


def _plot_front(ax: Any, result: SweepResult, y: Callable[[Row], float]) -> list[Label]:
    """The Pareto front: a step line per ``front_by`` value and circled points; their labels
    (placed later)."""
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
    marked = result.sweep.highlight or (lambda _: False)
    met = {id(r) for r, _ in goals(result)}
    return [Label(r.seconds, y(r), r.label) for r in front
            if not (marked(r) or id(r) in met)]    # goals are labelled as goals


def _plot_marked(ax: Any, result: SweepResult, scored: list[int],
                 y: Callable[[Row], float]) -> list[Label]:
    """The goals (highlighted rows and rows that state a goal), starred; their labels."""
    rows = result.rows
    marked = result.sweep.highlight or (lambda _: False)
    met = {id(r): m for r, m in goals(result)}
    labels = []
    for r in (rows[i] for i in scored if marked(rows[i]) or id(rows[i]) in met):
        ax.scatter([r.seconds], [y(r)], s=90, marker="*", color="tab:purple", zorder=3)
        labels.append(Label(r.seconds, y(r), _goal_text(r, met.get(id(r))),
                            {"fontweight": "bold", "color": "tab:purple"}))
    return labels


def _plot_timed(ax: Any, rows: Sequence[Row]) -> list[tuple[float, str]]:
    """Rows timed without a reference error, as vertical lines; (time, label) of each."""
    timed = [r for r in rows if not math.isfinite(r.error)
             and math.isfinite(r.seconds) and r.seconds > 0]
    for r in timed:
        ax.axvline(r.seconds, color="tab:red", lw=0.9, ls="--", alpha=0.7)
    if timed:
        ax.plot([], [], color="tab:red", ls="--", label="no reference (time only)")
    return [(r.seconds, r.label) for r in timed]


def _label_axes(ax: Any, result: SweepResult, sizes: Sequence[tuple[int, int]],
                x_label: str = "") -> None:
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(wrap(x_label or f"time: {result.sweep.time_label}", 110))
    ax.set_ylabel(wrap(f"error: {result.sweep.error_label}", 60))
    ax.set_title(title_text(result, sizes), fontsize=9)
    ax.grid(True, which="both", lw=0.3, alpha=0.5)


def _legend(fig: Any, ax: Any, result: SweepResult, extra: Sequence[tuple[Any, str]] = ()
            ) -> None:
    """The legend under the axes, with a line saying which points are labelled."""
    handles, names = ax.get_legend_handles_labels()
    for handle, name in extra:
        handles.append(handle)
        names.append(name)
    if result.sweep.plot_x is None:
        handles.append(ax.scatter([], [], s=90, marker="*", color="tab:purple"))
        names.append(f"labelled: goals and Pareto points where there is room (every row: "
                     f"{result.sweep.name}.md)")
    fig.legend(handles, names, loc="outside lower center", ncols=3, fontsize=7)


def _plot_against(result: SweepResult, sizes: Sequence[tuple[int, int]]) -> Any | None:
    """The error against the sweep's ``plot_x`` setting: one line per ``front_by`` value
    (colour) and ``group_by`` value (line style) through the largest error at each x (over
    the other settings, e.g. hashes), every row a small marker."""
    key, x_label = result.sweep.plot_x or ("", "")
    made = new_figure(9, 6.5)
    if made is None:
        return None
    fig, ax = made
    colour_by, style_by = result.sweep.front_by, result.sweep.group_by
    rows = [r for r in result.rows if math.isfinite(r.error) and _number(r.settings.get(key))]
    positive = [r.error for r in rows if r.error > 0]
    floor = min(positive) / 10 if positive else 1e-12
    colours = list(dict.fromkeys(str(r.settings.get(colour_by, "")) for r in rows))
    styles = list(dict.fromkeys(str(r.settings.get(style_by, "")) for r in rows))
    for c, colour in enumerate(colours):
        for s, style in enumerate(styles):
            line = [r for r in rows if str(r.settings.get(colour_by, "")) == colour
                    and str(r.settings.get(style_by, "")) == style]
            xs = sorted({float(r.settings[key]) for r in line})
            worst = [max(max(r.error, floor) for r in line if float(r.settings[key]) == x)
                     for x in xs]
            kw = {"color": f"C{c % 10}", "ls": LINE_STYLES[s % len(LINE_STYLES)]}
            ax.plot(xs, worst, lw=1.2, **kw)
            ax.scatter([float(r.settings[key]) for r in line],
                       [max(r.error, floor) for r in line], s=10, color=kw["color"])
    extra = [(ax.plot([], [], color=f"C{c % 10}")[0], f"{colour_by} = {name}")
             for c, name in enumerate(colours)]
    extra += [(ax.plot([], [], color="0.3", ls=LINE_STYLES[s % len(LINE_STYLES)])[0],
               f"{style_by} = {name}") for s, name in enumerate(styles)]
    _label_axes(ax, result, sizes, x_label)
    over = _varying(rows, {key, colour_by, style_by})
    if over:
        ax.set_title(title_text(result, sizes) + f"\nlines: the largest error over {over}",
                     fontsize=9)
    if floor and any(r.error <= 0 for r in rows):
        ax.axhline(floor, color="0.7", lw=0.8, ls=":", label=f"error 0 drawn at {floor:.1e}")
    _legend(fig, ax, result, extra)
    freeze_layout(fig)
    return fig


LINE_STYLES = ("-", "--", ":", "-.")


def _number(value: Any) -> bool:
    try:
        return math.isfinite(float(value)) and float(value) > 0
    except (TypeError, ValueError):
        return False


def _varying(rows: Sequence[Row], known: set[str | None]) -> str:
    """The settings (other than ``known``) that take several values across ``rows``."""
    keys = [k for k in dict.fromkeys(k for r in rows for k in r.settings) if k not in known]
    return ", ".join(f"{k} {', '.join(dict.fromkeys(str(r.settings.get(k)) for r in rows))}"
                     for k in keys if len({str(r.settings.get(k)) for r in rows}) > 1)


def write_report(result: SweepResult, out: Path, sizes: Sequence[tuple[int, int]] = ()
                 ) -> tuple[list[Path], list[str]]:
    """Write ``out/NAME.csv``, ``.md`` and ``.png`` (each atomically; ``out`` is created);
    ``sizes``: the render sizes of the scenes the sweep hosted (for the plot's title).

    Returns (paths written, notes for the user - e.g. that the plot was skipped).
    """
    name = result.sweep.name
    files: list[tuple[Path, bytes]] = [
        (out / f"{name}.csv", csv_text(result).encode()),
        (out / f"{name}.md", markdown_text(result).encode())]
    notes: list[str] = []
    png = plot_png(result, sizes)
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



def _parsed(text: str) -> Any:
    """A CSV cell back as a value: int, float, bool or the text ("" stays "")."""
    if text in ("True", "False"):
        return text == "True"
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def read_result(sweep: Sweep, folder: Path) -> SweepResult:
    """``folder/NAME.csv`` and the header of ``NAME.md`` as a :class:`SweepResult` again (to
    redraw a plot from a written report without measuring: renderer, date and ``--quick``
    from the header; an empty error or time is ``nan``)."""
    header = (folder / f"{sweep.name}.md").read_text().splitlines()[0]
    found = re.search(r"Renderer: (.*?); (\d{4}-\d\d-\d\d \d\d:\d\d); time = ", header)
    renderer, date = found.groups() if found else ("?", "?")
    rows = []
    for cells in read_csv(folder / f"{sweep.name}.csv"):
        names = list(cells)
        settings = names[1:names.index("seconds")]
        number = {k: float(cells[k]) if cells[k] else math.nan for k in ("seconds", "error")}
        rows.append(Row(cells["case"], {k: _parsed(cells[k]) for k in settings},
                        number["seconds"], number["error"],
                        {k: _parsed(cells[k]) for k in sweep.columns if k in cells}))
    return SweepResult(sweep, rows, renderer, date, " (--quick)" in header.split(":")[0], (),
                       math.nan)
