"""The sweep harness: "error against run time" for every effect.

A :class:`~noisefx.study.harness.Sweep` (declared in an effect's studies module, or in
:mod:`noisefx.analysis.sweeps_noise` for the noise library) is a named list of cases.
:func:`run_sweep` runs each case through the sweep's ``run`` callback in one
:class:`~noisefx.study.harness.Session` - with the scene layer's scene access
(:class:`noisefx.scene.studies.SceneStudies`) handed in, so a sweep renders scenes without
importing the layer above it - and collects the rows. :mod:`noisefx.analysis.report` turns
them into ``NAME.csv``, ``NAME.md`` and a log-log ``NAME.png`` with the Pareto front
(:func:`pareto_front`) marked; ``noisefx report NAME`` (:mod:`noisefx.cli.report`) does both.
Which sweeps exist is :mod:`noisefx.analysis.studies` (built from the pass registry).
"""

from __future__ import annotations

import difflib
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from noisefx.analysis.studies import sweeps
from noisefx.progress import Display
from noisefx.scene.studies import SceneStudies
from noisefx.schema.override import Override
from noisefx.study.harness import RESERVED, Row, Scenes, Session, Sweep, SweepError, rows_of


@dataclass(frozen=True)
class SweepResult:
    """The rows of one run and what they were measured on."""

    sweep: Sweep
    rows: list[Row]
    renderer: str
    date: str            # local date and time of the run, ISO (minutes)
    quick: bool
    overrides: tuple[Override, ...]   # the user's, as run (``str()``: their --set spelling)
    seconds: float       # wall time of the whole run

    @property
    def front(self) -> list[int]:
        """Indices of the rows on the Pareto front (see :func:`pareto_front`), or on their
        group's front when the sweep has ``front_by`` (:func:`pareto_fronts`)."""
        points = [(r.seconds, r.error) for r in self.rows]
        key = self.sweep.front_by
        if key is None:
            return pareto_front(points)
        return pareto_fronts(points, [r.settings.get(key) for r in self.rows])


def get_sweep(name: str) -> Sweep:
    """The sweep called ``name``; :class:`SweepError` with a did-you-mean otherwise."""
    table = sweeps()
    if name in table:
        return table[name]
    close = difflib.get_close_matches(name, list(table), n=1)
    hint = f"; did you mean {close[0]!r}?" if close else ""
    raise SweepError(f"unknown sweep {name!r}{hint} (known: {', '.join(table) or 'none'})")


def check_overrides(sweep: Sweep, overrides: Sequence[Override]) -> tuple[Override, ...]:
    """The user's overrides for ``sweep``: :class:`SweepError` unless it takes them."""
    if overrides and not sweep.takes_sets:
        raise SweepError(f"sweep {sweep.name!r} takes no --set overrides (it is not "
                         f"scene-based), got {str(overrides[0])!r}")
    return tuple(overrides)


def pareto_front(points: Sequence[tuple[float, float]]) -> list[int]:
    """Indices (ascending) of the points no other point beats in both time and error.

    Point j beats i when ``t_j <= t_i`` and ``e_j <= e_i`` with at least one strict; equal
    points do not beat each other (both stay). Points with a non-finite or negative coordinate
    (e.g. ``nan`` error: no reference) are never on the front and beat nothing.
    """
    valid = [(t, e, i) for i, (t, e) in enumerate(points)
             if math.isfinite(t) and math.isfinite(e) and t >= 0 and e >= 0]
    valid.sort()
    front: list[int] = []
    best = math.inf      # lowest error among strictly faster points seen so far
    k = 0
    while k < len(valid):
        t = valid[k][0]
        same = [v for v in valid[k:] if v[0] == t]   # one time: only its lowest errors survive
        low = min(v[1] for v in same)
        if low < best:
            front.extend(v[2] for v in same if v[1] == low)
            best = low
        k += len(same)
    return sorted(front)


def pareto_fronts(points: Sequence[tuple[float, float]], groups: Sequence[Any]) -> list[int]:
    """Indices (ascending) of the points on their own group's Pareto front: :func:`pareto_front`
    within each distinct value of ``groups`` (one per point), so a point is beaten only by
    points of its group."""
    members: dict[Any, list[int]] = {}
    for i, group in enumerate(groups):
        members.setdefault(group, []).append(i)
    front: list[int] = []
    for indices in members.values():
        front += [indices[k] for k in pareto_front([points[i] for i in indices])]
    return sorted(front)


class Progress:
    """A sweep's cases on a :class:`~noisefx.progress.Display` (the one every long command
    uses: a bar redrawn on a terminal, plain lines every few seconds in a log):
    ``3/12 label (25 %) 4.2 s``.

    Across several sweeps (``noisefx report all``) :meth:`stage` names the sweep about to run:
    the bar then spans all of them and the text reads ``sweep 2/6 fire: 3/41 steps 8 jitter
    (22 %) 40.1 s``.
    """

    def __init__(self, display: Display | None = None) -> None:
        self.display = display if display is not None else Display()
        self.start = self.display.clock()
        self._stage: tuple[int, int, str] | None = None

    def stage(self, index: int, total: int, name: str) -> None:
        """Sweep ``index`` (1-based) of ``total``, called ``name``, is starting; the cases
        reported next belong to it."""
        self._stage = (index, total, name)

    def __call__(self, index: int, total: int, label: str) -> None:
        """Case ``index`` (1-based) of ``total``, called ``label``, is starting."""
        done = (index - 1) / max(1, total)
        prefix, last = "", index >= total
        if self._stage is not None:
            k, n, name = self._stage
            done = (k - 1 + done) / max(1, n)
            prefix, last = f"sweep {k}/{n} {name}: ", last and k >= n
        seconds = self.display.clock() - self.start
        self.display.show(done, f"{prefix}{index}/{total} {label} ({done * 100:.0f} %) "
                          f"{seconds:.1f} s", final=last)

    def close(self) -> None:
        self.display.close()


def run_sweep(sweep: Sweep, ctx: Any = None, renderer: str = "", quick: bool = False,
              overrides: Sequence[Override] = (),
              progress: Callable[[int, int, str], None] | None = None,
              say: Callable[[str], None] = lambda text: None,
              scenes: Scenes | None = None) -> SweepResult:
    """Run every case of ``sweep`` and collect the rows (nothing is written here).

    ``progress(i, n, label)`` is called as case ``i`` of ``n`` starts (e.g. :class:`Progress`);
    ``scenes`` is the scene access handed to the sweep (default: a
    :class:`~noisefx.scene.studies.SceneStudies`).
    """
    checked = check_overrides(sweep, overrides)
    cases = list(sweep.cases(quick))
    labels = [c.label for c in cases]
    if len(set(labels)) != len(labels):
        raise ValueError(f"sweep {sweep.name!r}: case labels must be unique")
    session = Session(ctx, renderer, quick, checked, scenes or SceneStudies(), say)
    start = time.perf_counter()
    rows: list[Row] = []
    try:
        for i, case in enumerate(cases, start=1):
            if progress:
                progress(i, len(cases), case.label)
            for row in rows_of(sweep.run(session, case)):
                unknown = set(row.extra) - set(sweep.columns)
                clash = set(row.settings) & (RESERVED | set(sweep.columns))
                if unknown or clash:
                    raise ValueError(f"sweep {sweep.name!r}, row {row.label!r}: undeclared "
                                     f"column(s) {sorted(unknown)}, settings named like a "
                                     f"column {sorted(clash)}")
                rows.append(row)
    finally:
        session.close()
    return SweepResult(sweep, rows, renderer, time.strftime("%Y-%m-%d %H:%M"), quick, checked,
                       time.perf_counter() - start)
