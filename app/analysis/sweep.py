"""The sweep harness: "error against run time" for every effect.

A :class:`Sweep` is a named list of :class:`Case` s (settings). :func:`run_sweep` runs each case
through the sweep's ``run`` callback, which measures its own work - wall clock around
``ctx.finish()`` (:func:`noisefx.gl.timing.time_gpu`), median of several runs; GPU timer queries are
not trustworthy on llvmpipe - and its error against a reference, and returns one or more
:class:`Row` s. :mod:`noisefx.analysis.report` turns the rows into ``NAME.csv``, ``NAME.md`` and a
log-log ``NAME.png`` with the Pareto front (:func:`pareto_front`) marked; ``noisefx report NAME``
(:mod:`noisefx.cli.report`) does both.

Registering a sweep: put a module named ``sweeps_<topic>.py`` in this package and call
:func:`register` at import time; :func:`sweeps` imports every ``sweeps_*`` module on first use,
so the harness never names them. Per-run resources (a sampler, a reference image, a base scene
with the user's ``--set`` overrides applied) go through :meth:`Session.cached`, which releases
them when the run ends, whatever happens.
"""

from __future__ import annotations

import difflib
import importlib
import math
import pkgutil
import sys
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, TextIO

SWEEP_MODULE_PREFIX = "sweeps_"
RESERVED = frozenset({"case", "seconds", "error", "pareto"})   # columns every report has


class SweepError(Exception):
    """Bad input to a sweep (unknown name, overrides it does not take); one line, exit 2."""


@dataclass(frozen=True)
class Case:
    """One point of a sweep: a label (unique within the sweep) and the settings it runs with."""

    label: str
    settings: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Row:
    """One measured result: ``seconds`` and ``error`` as the sweep's labels define them.

    ``error`` is ``nan`` for a row without a reference (e.g. a peer library computing a
    different function): it is reported, drawn as a vertical line and kept off the front.
    ``extra`` holds the sweep's further columns (every key must be in :attr:`Sweep.columns`).
    """

    label: str
    settings: Mapping[str, Any]
    seconds: float
    error: float
    extra: Mapping[str, Any] = field(default_factory=dict)


@dataclass
class Session:
    """What a sweep's ``run`` gets for every case of one run.

    ``ctx`` is the moderngl context (``None`` for a sweep with ``needs_gl=False``); ``sets`` the
    user's ``section.key=value`` overrides (empty unless the sweep takes them); ``state`` a
    scratch dict shared by the cases of this run (e.g. one random stream drawn in order).
    """

    ctx: Any
    renderer: str
    quick: bool
    sets: tuple[str, ...] = ()
    state: dict[str, Any] = field(default_factory=dict)
    _cleanups: list[Callable[[], None]] = field(default_factory=list)

    def cached(self, key: str, make: Callable[[], Any],
               release: Callable[[Any], None] | None = None) -> Any:
        """``state[key]``, made by ``make()`` on first use; ``release(value)`` runs at the end
        of the run (in reverse order of creation, also after an error or Ctrl-C)."""
        if key not in self.state:
            value = make()
            self.state[key] = value
            if release is not None:
                self._cleanups.append(lambda: release(value))
        return self.state[key]

    def close(self) -> None:
        """Run the releases registered through :meth:`cached` (each once)."""
        while self._cleanups:
            self._cleanups.pop()()


@dataclass(frozen=True)
class Sweep:
    """A named sweep; see the module docstring.

    ``cases(quick)`` lists the cases (``quick``: a few seconds' worth, keeping whatever row is
    the sweep's point); ``run(session, case)`` measures one case. ``time_label`` and
    ``error_label`` say what ``Row.seconds`` and ``Row.error`` are (plot axes, Markdown header);
    ``columns`` names the extra columns in order; ``group_by`` a settings key that colours the
    plot; ``takes_sets``: whether ``--set section.key=value`` overrides apply (otherwise they are
    rejected); ``needs_gl``: whether a GL context is made for it; ``notes``: a paragraph for the
    Markdown file (what each column and path means); ``highlight(row)``: rows labelled on the
    plot besides the Pareto front (e.g. a target).
    """

    name: str
    doc: str
    cases: Callable[[bool], Sequence[Case]]
    run: Callable[[Session, Case], Row | Sequence[Row]]
    time_label: str = "seconds (median of several runs)"
    error_label: str = "max abs error against the reference"
    columns: tuple[str, ...] = ()
    group_by: str | None = None
    takes_sets: bool = False
    needs_gl: bool = True
    notes: str = ""
    highlight: Callable[[Row], bool] | None = None


@dataclass(frozen=True)
class SweepResult:
    """The rows of one run and what they were measured on."""

    sweep: Sweep
    rows: list[Row]
    renderer: str
    date: str            # local date and time of the run, ISO (minutes)
    quick: bool
    sets: tuple[str, ...]
    seconds: float       # wall time of the whole run

    @property
    def front(self) -> list[int]:
        """Indices of the rows on the Pareto front (see :func:`pareto_front`)."""
        return pareto_front([(r.seconds, r.error) for r in self.rows])


SWEEPS: dict[str, Sweep] = {}
_loaded = False


def register(sweep: Sweep) -> Sweep:
    """Add ``sweep`` to :data:`SWEEPS` (a name may be registered once); returns it."""
    if sweep.name in SWEEPS and SWEEPS[sweep.name] is not sweep:
        raise ValueError(f"sweep {sweep.name!r} registered twice")
    SWEEPS[sweep.name] = sweep
    return sweep


def unregister(name: str) -> None:
    """Remove a sweep (tests register throw-away ones)."""
    SWEEPS.pop(name, None)


def sweeps() -> dict[str, Sweep]:
    """Every registered sweep by name, after importing this package's ``sweeps_*`` modules."""
    global _loaded
    if not _loaded:
        package = importlib.import_module(__package__ or "noisefx.analysis")
        for info in pkgutil.iter_modules(package.__path__):
            if info.name.startswith(SWEEP_MODULE_PREFIX):
                importlib.import_module(f"{package.__name__}.{info.name}")
        from noisefx.scene.registry import active_specs

        for spec in active_specs():
            if spec.studies:
                importlib.import_module(spec.studies)
        _loaded = True
    return dict(sorted(SWEEPS.items()))


def get_sweep(name: str) -> Sweep:
    """The sweep called ``name``; :class:`SweepError` with a did-you-mean otherwise."""
    table = sweeps()
    if name in table:
        return table[name]
    close = difflib.get_close_matches(name, list(table), n=1)
    hint = f"; did you mean {close[0]!r}?" if close else ""
    raise SweepError(f"unknown sweep {name!r}{hint} (known: {', '.join(table) or 'none'})")


def check_sets(sweep: Sweep, sets: Sequence[str]) -> tuple[str, ...]:
    """Validate ``--set`` overrides for ``sweep``: it must take them, each ``section.key=value``."""
    if not sets:
        return ()
    if not sweep.takes_sets:
        raise SweepError(f"sweep {sweep.name!r} takes no --set overrides (it is not "
                         f"scene-based), got {sets[0]!r}")
    for text in sets:
        key, eq, _ = text.partition("=")
        section, dot, name = key.strip().partition(".")
        if not (eq and dot and section and name):
            raise SweepError(f"--set expects section.key=value, got {text!r}")
    return tuple(sets)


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


class Progress:
    """``[####------] 3/12 label  4.2 s`` on stderr: redrawn in place on a terminal, one line
    per case otherwise (logs stay readable)."""

    def __init__(self, stream: TextIO | None = None, width: int = 24) -> None:
        self.width = width
        self.stream = stream or sys.stderr
        self.start = time.perf_counter()
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self._shown = False

    def __call__(self, index: int, total: int, label: str) -> None:
        """Case ``index`` (1-based) of ``total``, called ``label``, is starting."""
        filled = round(self.width * (index - 1) / max(1, total))
        bar = "#" * filled + "-" * (self.width - filled)
        text = f"[{bar}] {index}/{total} {label}  {time.perf_counter() - self.start:.1f} s"
        if self.tty:
            self.stream.write(f"\r\x1b[K{text}")
        else:
            self.stream.write(text + "\n")
        self.stream.flush()
        self._shown = True

    def close(self) -> None:
        if self._shown and self.tty:
            self.stream.write("\n")
            self.stream.flush()


def _rows(result: Row | Sequence[Row]) -> Iterator[Row]:
    if isinstance(result, Row):
        yield result
    else:
        yield from result


def run_sweep(sweep: Sweep, ctx: Any = None, renderer: str = "", quick: bool = False,
              sets: Sequence[str] = (), progress: Callable[[int, int, str], None] | None = None
              ) -> SweepResult:
    """Run every case of ``sweep`` and collect the rows (nothing is written here).

    ``progress(i, n, label)`` is called as case ``i`` of ``n`` starts (e.g. :class:`Progress`).
    """
    checked = check_sets(sweep, sets)
    cases = list(sweep.cases(quick))
    labels = [c.label for c in cases]
    if len(set(labels)) != len(labels):
        raise ValueError(f"sweep {sweep.name!r}: case labels must be unique")
    session = Session(ctx, renderer, quick, checked)
    start = time.perf_counter()
    rows: list[Row] = []
    try:
        for i, case in enumerate(cases, start=1):
            if progress:
                progress(i, len(cases), case.label)
            for row in _rows(sweep.run(session, case)):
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
