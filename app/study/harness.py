"""What an effect declares about measuring itself: sweeps (error against run time) and
benchmarks, and the :class:`Session` they run in.

An effect's spec names its studies package (``PassSpec.studies``, its ``studies/``) whose
``__init__`` holds ``SWEEPS`` (a tuple of :class:`Sweep`) and/or ``BENCHES`` (a tuple of
:class:`Bench`); ``noisefx report`` and ``noisefx bench`` are built from those declarations, so
no command names an effect, and nothing that renders imports them. A study lives in its
effect's room but runs scenes, which sit in a layer above the effects: it gets
them through ``session.scenes`` (:class:`Scenes`, which the scene layer implements and the
harness hands in), never by importing the scene layer.

A :class:`Sweep` is a named list of :class:`Case` s; its ``run(session, case)`` measures one
case - wall clock around ``ctx.finish()`` (GPU timer queries do not measure execution on
llvmpipe), median of several runs - and its error against a reference, and returns one or
more :class:`Row` s. A :class:`Bench` adds its own command-line options and returns a
:class:`BenchResult` (a table and its data) that ``noisefx bench NAME [--json]`` prints.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import AbstractContextManager
from dataclasses import dataclass, field
from typing import Any, Protocol

from noisefx.schema.override import Override

RESERVED = frozenset({"case", "seconds", "error", "pareto"})   # columns every report has


class SweepError(Exception):
    """Bad input to a sweep or a benchmark (unknown name, overrides it does not take); one
    line, exit 2."""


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


class Scenes(Protocol):
    """Scenes for studies, implemented by the scene layer (:mod:`noisefx.scene.studies`).

    ``config`` values are :class:`~noisefx.scene.config.SceneConfig` objects; a study reads
    them (``config.passes["fire"]``, ``config.render.fps``) but never builds one itself.
    """

    def load(self, ref: str) -> Any:
        """A bundled scene by name (or a ``.toml`` path), validated."""

    def with_overrides(self, config: Any, overrides: Sequence[Override]) -> Any:
        """``config`` with the overrides applied, validated like the file."""

    def document(self, raw: Mapping[str, Any], source: str = "") -> Any:
        """A scene from an already parsed TOML document (a dict), validated like a file;
        ``source`` is the path assets resolve against (default: the bundled scenes'
        folder)."""

    def available(self, ref: str) -> bool:
        """Whether the scene loads with the registered passes (its sections all exist)."""

    def host(self, ctx: Any, config: Any) -> AbstractContextManager[Any]:
        """A :class:`~noisefx.scene.host.SceneHost` for ``config``, released after the
        block."""

    def services(self, config: Any) -> Any:
        """The :class:`~noisefx.passes.api.Services` the host would hand ``config``'s passes
        (solids, point lights)."""

    def build_context(self, ctx: Any, name: str, seed: int = 0, services: Any = None) -> Any:
        """A real :class:`~noisefx.passes.api.BuildContext` outside any scene, for a pass's
        parts run standalone; it has its own resources (release them with
        ``build.res.release()``)."""


@dataclass
class Session:
    """What a study gets for every case of one run.

    ``ctx`` is the moderngl context (``None`` for a sweep with ``needs_gl=False`` and while a
    benchmark only checks its arguments); ``overrides`` the user's (``--set`` on the command
    line; empty unless the sweep takes them); ``scenes`` the scene layer's :class:`Scenes`;
    ``state`` a scratch dict shared by the cases of this run (e.g. one random stream drawn in
    order); ``say(text)`` reports progress inside a long case (stderr in the CLI).
    """

    ctx: Any
    renderer: str
    quick: bool
    overrides: tuple[Override, ...] = ()
    scenes: Scenes | None = None
    say: Callable[[str], None] = lambda text: None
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

    def scene(self, ref: str, overrides: Sequence[Override] = ()) -> Any:
        """Scene ``ref`` with ``overrides``, then the user's (which win), applied."""
        scenes = self.need_scenes()
        return scenes.with_overrides(scenes.load(ref), [*overrides, *self.overrides])

    def with_overrides(self, config: Any, overrides: Sequence[Override]) -> Any:
        """``config`` with ``overrides`` applied (:meth:`Scenes.with_overrides`)."""
        return self.need_scenes().with_overrides(config, overrides)

    def document(self, raw: Mapping[str, Any], source: str = "") -> Any:
        """A scene from a TOML document as a dict (:meth:`Scenes.document`); the user's
        ``--set`` overrides are not applied."""
        return self.need_scenes().document(raw, source)

    def host(self, config: Any) -> AbstractContextManager[Any]:
        """A scene host for ``config`` on this session's context, released after the block."""
        return self.need_scenes().host(self.ctx, config)

    def build_context(self, name: str, seed: int = 0, services: Any = None) -> Any:
        """A standalone build context on this session's context (:meth:`Scenes.build_context`;
        the caller releases ``build.res``)."""
        return self.need_scenes().build_context(self.ctx, name, seed, services)

    def need_scenes(self) -> Scenes:
        if self.scenes is None:
            raise RuntimeError("this session has no scene access (the harness passes one)")
        return self.scenes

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
    plot besides the Pareto front (e.g. a target); ``front_by``: a settings key whose values
    each get their own Pareto front (``"function"``: a front per noise function, where one
    front across functions would show only the cheapest function and hide the choice within
    each). ``plot_x``: (a settings key, its axis label) to draw the error against instead of
    the time (one line per ``front_by`` and ``group_by`` value: e.g. the error against the
    coordinate magnitude); ``size(quick)``: what one case runs at, for the plot's title (e.g.
    ``"200,000 particles"``; default: the render sizes of the scenes the sweep hosted).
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
    front_by: str | None = None
    plot_x: tuple[str, str] | None = None
    size: Callable[[bool], str] | None = None


def rows_of(result: Row | Sequence[Row]) -> Iterator[Row]:
    """The rows a sweep's ``run`` returned (one row or several)."""
    if isinstance(result, Row):
        yield result
    else:
        yield from result


@dataclass(frozen=True)
class BenchResult:
    """What a benchmark measured: ``table`` (Markdown, printed without ``--json``) and
    ``data`` (JSON-ready, printed with ``--json`` beside the command, date and renderer)."""

    table: str
    data: Mapping[str, Any]


@dataclass(frozen=True)
class NoOptions:
    """The options of a benchmark that takes none."""


@dataclass(frozen=True)
class Bench:
    """``noisefx bench NAME``: a benchmark with its own options.

    ``options`` is a frozen dataclass of typed fields declared with
    :func:`noisefx.study.options.option` (the command line maps them to argparse and adds
    ``--json`` and ``--backend`` for every benchmark); ``check(session, opts)`` validates an
    instance before a GL context is made (raise :class:`SweepError` or :class:`ValueError`
    with one line); ``run(session, opts)`` measures on ``session.ctx`` and returns a
    :class:`BenchResult`.
    """

    name: str
    help: str
    description: str
    run: Callable[[Session, Any], BenchResult]
    options: type = NoOptions
    check: Callable[[Session, Any], None] | None = None
