"""Readable figures for the reports: a figure whose texts all fit, and labels placed without
overlap.

:func:`new_figure` makes a matplotlib figure on the Agg canvas (no window, no global backend
switch) with the constrained layout, which keeps the title, the axis labels, the tick labels
and a legend outside the axes inside the figure. :func:`freeze_layout` draws it once and fixes
that layout, so labels placed afterwards cannot move the axes, and blanks the minor tick labels
that would touch another (:func:`thin_tick_labels`). :func:`place_labels` then
places each :class:`Label` greedily, most important first: it tries offsets around the point
(near first, then farther, with a thin leader line) and keeps the first whose rendered text
extent lies inside the axes and overlaps no text already drawn or placed, nor a drawn point
(:func:`keep_free`); a label with no free spot is left out and counted (the caller says so: every
row is in the Markdown table). Long axis labels and titles are wrapped (:func:`wrap`).

matplotlib is the optional ``report`` extra: :func:`new_figure` returns None without it.
"""

from __future__ import annotations

import math
import textwrap
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

MARKER_PX = 5.0      # half-size of a labelled point's marker box, pixels (kept free of text)
POINT_PX = 2.5       # the same for every other drawn point
PAD_PX = 1.5         # free space kept around each placed label, pixels
RADII = (5.0, 13.0, 24.0, 38.0)     # offsets tried, points, nearest first
DIRECTIONS = ((1, 1), (1, -1), (-1, 1), (-1, -1), (1, 0), (-1, 0), (0, 1), (0, -1))


@dataclass(frozen=True)
class Label:
    """A text for the point ``(x, y)`` (data coordinates); ``style``: Text keyword arguments
    (colour, weight, size)."""

    x: float
    y: float
    text: str
    style: dict[str, Any] = field(default_factory=dict)


def new_figure(width: float, height: float, dpi: int = 110) -> tuple[Any, Any] | None:
    """(figure, axes) on the Agg canvas with the constrained layout; None without
    matplotlib."""
    try:
        import matplotlib  # noqa: F401  (first: a blocked package fails here, not below)
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError:
        return None
    fig = Figure(figsize=(width, height), dpi=dpi, layout="constrained")
    FigureCanvasAgg(fig)
    return fig, fig.add_subplot()


def wrap(text: str, width: int) -> str:
    """``text`` broken into lines of at most ``width`` characters (at spaces)."""
    return "\n".join(textwrap.wrap(text, width)) or text


def freeze_layout(fig: Any) -> Any:
    """Draw ``fig`` once (the constrained layout places the axes, legend and labels), then keep
    that layout and thin the tick labels (:func:`thin_tick_labels`); returns the renderer."""
    fig.canvas.draw()
    fig.set_layout_engine("none")
    renderer = fig.canvas.get_renderer()
    for ax in fig.axes:
        thin_tick_labels(ax, renderer)
    return renderer


def _in_view(axis: Any, ticks: Iterable[Any]) -> list[Any]:
    lo, hi = sorted(axis.get_view_interval())
    return [t for t in ticks if t.get_loc() is not None and lo <= t.get_loc() <= hi
            and t.label1.get_visible() and t.label1.get_text().strip()]


def thin_tick_labels(ax: Any, renderer: Any) -> None:
    """Blank the minor tick labels that touch a major one or an earlier minor one (a log
    axis spanning about a decade labels its minor ticks: 3x10^-1 and 4x10^-1 then collide)."""
    for axis in (ax.xaxis, ax.yaxis):
        kept = [t.label1.get_window_extent(renderer)
                for t in _in_view(axis, axis.get_major_ticks())]
        dropped = []
        for tick in _in_view(axis, axis.get_minor_ticks()):
            box = tick.label1.get_window_extent(renderer)
            if any(box.padded(PAD_PX).overlaps(other) for other in kept):
                dropped.append(tick.get_loc())
            else:
                kept.append(box)
        if dropped:
            axis.set_minor_formatter(_blanked(axis.get_minor_formatter(), dropped))


def _blanked(base: Any, dropped: Sequence[float]) -> Any:
    """``base`` (a tick formatter) writing nothing at the ``dropped`` locations."""
    from matplotlib.ticker import Formatter

    class Blanked(Formatter):
        def set_locs(self, locs: Any) -> None:
            base.set_locs(locs)
            super().set_locs(locs)

        def __call__(self, x: float, pos: int | None = None) -> str:
            if any(math.isclose(x, d, rel_tol=1e-9) for d in dropped):
                return ""
            return base(x, pos)

    return Blanked()


def drawn_text_boxes(fig: Any, renderer: Any) -> list[Any]:
    """The window extents (pixels) of every visible, non-empty text ``fig`` draws: title, axis
    labels, the tick labels in view, legend entries, annotations."""
    from matplotlib.text import Text

    unseen: set[int] = set()     # tick labels out of the view interval are not drawn
    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis):
            lo, hi = sorted(axis.get_view_interval())
            for tick in [*axis.get_major_ticks(), *axis.get_minor_ticks()]:
                loc = tick.get_loc()
                if loc is None or not lo <= loc <= hi:
                    unseen |= {id(tick.label1), id(tick.label2)}
    return [text.get_window_extent(renderer) for text in fig.findobj(Text)
            if id(text) not in unseen and text.get_visible() and text.get_text().strip()]


def _alignment(dx: int, dy: int) -> tuple[str, str]:
    return ({1: "left", 0: "center", -1: "right"}[dx],
            {1: "bottom", 0: "center", -1: "top"}[dy])


def _fits(box: Any, inside: Any, taken: Iterable[Any]) -> bool:
    grown = box.padded(PAD_PX)
    if (grown.x0 < inside.x0 or grown.x1 > inside.x1 or grown.y0 < inside.y0
            or grown.y1 > inside.y1):
        return False
    return not any(grown.overlaps(other) for other in taken)


def place_labels(ax: Any, labels: Sequence[Label], renderer: Any, occupied: list[Any]) -> int:
    """Annotate ``ax`` with ``labels`` in order, each at the first free offset (see the module
    docstring); ``occupied``: the boxes taken so far (:func:`drawn_text_boxes`), to which the
    labels' markers and placed texts are added. Returns how many found no free spot."""
    keep_free(ax, ((label.x, label.y) for label in labels), occupied, MARKER_PX)
    inside = ax.get_window_extent(renderer)
    left_out = 0
    for label in labels:
        placed = _place_one(ax, label, renderer, inside, occupied)
        if placed is None:
            left_out += 1
        else:
            occupied.append(placed)
    return left_out


def keep_free(ax: Any, points: Iterable[tuple[float, float]], occupied: list[Any],
              half: float = POINT_PX) -> None:
    """Add a box of ``half`` pixels around each data point to ``occupied`` (no label covers
    a drawn point)."""
    from matplotlib.transforms import Bbox

    for x, y in points:
        px, py = ax.transData.transform((x, y))
        occupied.append(Bbox.from_extents(px - half, py - half, px + half, py + half))


def place_line_labels(ax: Any, lines: Sequence[tuple[float, str]], renderer: Any,
                      occupied: list[Any], colour: str = "tab:red") -> int:
    """Label vertical lines at data ``x``: the text turned upright beside the line, at the top
    of the axes or else at the bottom, left or right of it; a label that fits nowhere is left
    out. Returns how many were left out."""
    inside = ax.get_window_extent(renderer)
    left_out = 0
    for x, text in lines:
        for y, va, ha in ((0.98, "top", "right"), (0.98, "top", "left"),
                          (0.02, "bottom", "right"), (0.02, "bottom", "left")):
            t = ax.text(x, y, text, transform=ax.get_xaxis_transform(), rotation=90, va=va,
                        ha=ha, fontsize=7, color=colour)
            t.set_in_layout(False)
            box = t.get_window_extent(renderer)
            if _fits(box, inside, occupied):
                occupied.append(box)
                break
            t.remove()
        else:
            left_out += 1
    return left_out


def _place_one(ax: Any, label: Label, renderer: Any, inside: Any,
               occupied: list[Any]) -> Any | None:
    """Annotate ``label`` at its first free offset; its extent, or None (nothing added)."""
    from matplotlib.transforms import IdentityTransform

    style = {"fontsize": 7, **label.style}
    probe = ax.text(0, 0, label.text, transform=IdentityTransform(), **style)
    for radius in RADII:
        for dx, dy in DIRECTIONS:
            offset = (dx * radius, dy * radius * 0.8)
            ha, va = _alignment(dx, dy)
            px, py = ax.transData.transform((label.x, label.y))
            scale = ax.figure.dpi / 72
            probe.set_position((px + offset[0] * scale, py + offset[1] * scale))
            probe.set_horizontalalignment(ha)
            probe.set_verticalalignment(va)
            box = probe.get_window_extent(renderer)
            if _fits(box, inside, occupied):
                probe.remove()
                leader = ({"arrowstyle": "-", "lw": 0.6, "color": "0.4", "shrinkA": 0,
                           "shrinkB": 3} if radius > RADII[0] else None)
                ann = ax.annotate(label.text, (label.x, label.y), xytext=offset,
                                  textcoords="offset points", ha=ha, va=va,
                                  annotation_clip=False, arrowprops=leader, **style)
                ann.set_in_layout(False)
                return box
    probe.remove()
    return None
