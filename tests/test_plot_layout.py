"""Every report's figure is readable: no two drawn texts overlap and none leaves the figure.

The texts are read from matplotlib as they are drawn (each ``Text.draw`` records its window
extent - the text's, without an annotation's leader line - so tick labels out of view, empty
and hidden texts do not count), for each sweep's
figure drawn from the report written in docs/report (the full sweeps' rows, read back) and from
small synthetic sweeps made to crowd: many Pareto points in a small area, long labels, goals,
lines without a reference a few pixels apart, a long axis label.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from noisefx.analysis import report
from noisefx.analysis.sweep import SweepResult, get_sweep
from noisefx.study.harness import Case, Row, Sweep
from tests.extras import need_extra

need_extra("report")

DOCS = Path(__file__).resolve().parents[1] / "docs" / "report"
SWEEPS = ("fire", "landscape", "particles", "noise-speed", "noise-precision")


def drawn_texts(fig: Any, monkeypatch: pytest.MonkeyPatch) -> list[tuple[str, Any]]:
    """(text, window extent in pixels) of every text drawing ``fig`` draws."""
    from matplotlib.text import Text

    seen: list[tuple[str, Any]] = []
    draw = Text.draw

    def recording(self: Any, renderer: Any) -> None:
        if self.get_visible() and self.get_text().strip():
            # the text's own extent (an annotation's get_window_extent adds its leader line)
            seen.append((self.get_text(), Text.get_window_extent(self, renderer).frozen()))
        draw(self, renderer)

    with monkeypatch.context() as patch:
        patch.setattr(Text, "draw", recording)
        fig.canvas.draw()
    return seen


def layout_problems(fig: Any, monkeypatch: pytest.MonkeyPatch) -> list[str]:
    """One line per pair of overlapping texts and per text (partly) outside the figure."""
    texts = drawn_texts(fig, monkeypatch)
    width, height = fig.bbox.width, fig.bbox.height
    problems = [f"outside the {width:.0f}x{height:.0f} figure: {t!r} at {b.extents}"
                for t, b in texts
                if b.x0 < -0.5 or b.y0 < -0.5 or b.x1 > width + 0.5 or b.y1 > height + 0.5]
    for k, (a, box_a) in enumerate(texts):
        for b, box_b in texts[k + 1:]:
            if box_a.padded(-0.5).overlaps(box_b.padded(-0.5)):
                problems.append(f"overlap: {a!r} and {b!r}")
    return problems


def _saved(name: str) -> SweepResult:
    return report.read_result(get_sweep(name), DOCS)


@pytest.mark.parametrize("name", SWEEPS)
def test_each_report_figure_has_no_overlapping_text(name: str,
                                                    monkeypatch: pytest.MonkeyPatch) -> None:
    sizes = [(640, 360)] if name in ("fire", "landscape") else []
    fig = report.plot_figure(_saved(name), sizes)
    assert layout_problems(fig, monkeypatch) == []


def _crowded_run(rows: list[Row]) -> Callable[[Any, Case], list[Row]]:
    return lambda session, case: rows


def _crowded(n: int, long_labels: bool) -> SweepResult:
    """``n`` points all on one front within a factor 1.5 in time, a goal among them, a dozen
    peers without a reference within 2 % of each other in time."""
    rows = []
    for k in range(n):
        label = f"case {k} " + ("with a rather long label, really" if long_labels else "")
        extra = {"met": k % 7 == 0} if k % 7 == 0 else {}
        rows.append(Row(label, {"kind": "a" if k % 2 else "b"}, 1.0 + 0.5 * k / n,
                        10.0 ** (-3 * k / n), extra))
    rows += [Row(f"peer number {k}", {"kind": "peer"}, 1.2 * (1 + 0.002 * k), math.nan)
             for k in range(12)]
    sweep = Sweep("crowded", "a crowded sweep", lambda quick: [Case("all")],
                  _crowded_run(rows), columns=("met",), group_by="kind",
                  error_label="an error label long enough to need wrapping on the axis it is "
                              "written along, twice over, twice over, twice over",
                  needs_gl=False, highlight=lambda r: r.label.startswith("case 3 "))
    return SweepResult(sweep, rows, "a renderer", "2026-12-24 01:00", True, (), 1.0)


@pytest.mark.parametrize("n, long_labels", [(8, False), (60, False), (60, True)])
def test_a_crowded_figure_leaves_labels_out_instead_of_overlapping(
        n: int, long_labels: bool, monkeypatch: pytest.MonkeyPatch) -> None:
    fig = report.plot_figure(_crowded(n, long_labels), [(64, 36)])
    assert layout_problems(fig, monkeypatch) == []
    labels = [t for t, _ in drawn_texts(fig, monkeypatch) if t.startswith(("case", "peer"))]
    assert labels      # something is labelled: the check is not passing on an empty plot
    if n == 8:         # room for every label
        assert len([t for t in labels if t.startswith("case")]) == n


def test_the_title_names_the_renderer_the_size_and_quick() -> None:
    result = _crowded(8, False)
    title = report.title_text(result, [(64, 36)])
    assert "a renderer" in title and "64x36" in title and "--quick" in title
    fig = report.plot_figure(result, [(64, 36)])
    assert fig.axes[0].get_title() == title
    saved = _saved("particles")
    assert "200,000 particles" in report.title_text(saved) and "--quick" not in \
        report.title_text(saved)


def test_precision_is_drawn_against_the_magnitude(monkeypatch: pytest.MonkeyPatch) -> None:
    saved = _saved("noise-precision")
    fig = report.plot_figure(saved)
    ax = fig.axes[0]
    assert ax.get_xlabel().startswith("|x|")
    lines = [line for line in ax.get_lines() if len(line.get_xdata()) > 0]
    functions = {r.settings["function"] for r in saved.rows}
    paths = {r.settings["path"] for r in saved.rows}
    assert len(lines) == len(functions) * len(paths)    # one line per function and path
    magnitudes = sorted({float(r.settings["magnitude"]) for r in saved.rows})
    assert all(list(line.get_xdata()) == magnitudes for line in lines)
    naive = max(r.error for r in saved.rows if r.settings["function"] == "simplex3"
                and r.settings["path"] == "naive" and r.settings["magnitude"] == 1e9)
    assert any(line.get_ydata()[-1] == naive for line in lines)   # the worst over the hashes


def _spread(t0: float, t1: float, e0: float, e1: float) -> SweepResult:
    """Six points from (t0, e0) to (t1, e1): axes that span about a decade or less, where
    matplotlib labels the minor ticks of a log axis too."""
    rows = [Row(f"p{k}", {}, t0 * (t1 / t0) ** (k / 5), e0 * (e1 / e0) ** (k / 5))
            for k in range(6)]
    sweep = Sweep("spread", "a narrow sweep", lambda quick: [Case("all")], _crowded_run(rows),
                  needs_gl=False)
    return SweepResult(sweep, rows, "a renderer", "2026-12-24 01:00", False, (), 1.0)


@pytest.mark.parametrize("t0, t1, e0, e1", [(0.13, 7.0, 5.0, 0.1), (0.004, 0.14, 1e-6, 6e-7),
                                            (0.2, 0.5, 3.0, 1.0), (1.0, 1000.0, 1.0, 1e-5)])
def test_tick_labels_do_not_collide_on_narrow_log_axes(
        t0: float, t1: float, e0: float, e1: float, monkeypatch: pytest.MonkeyPatch) -> None:
    fig = report.plot_figure(_spread(t0, t1, e0, e1))
    assert layout_problems(fig, monkeypatch) == []
    ticks = [t for t, _ in drawn_texts(fig, monkeypatch) if "10^" in t]
    assert len(ticks) >= 4      # both axes keep labels
