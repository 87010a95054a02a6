"""Which sweeps and benchmarks exist: the noise library's (this package's studies modules)
and every registered effect's (the module its spec names in ``PassSpec.studies``).

A studies module holds ``SWEEPS`` (a tuple of :class:`~noisefx.study.harness.Sweep`) and/or
``BENCHES`` (a tuple of :class:`~noisefx.study.harness.Bench`) and/or ``TUNING`` (the effect's
knobs for the frame-budget tuner, :class:`~noisefx.study.tuning.Tuning`). ``noisefx report`` and
``noisefx bench`` list exactly these, so a new effect's sweep or benchmark appears with no
command-line edit. :func:`register` adds a sweep by hand (tests use throw-away ones).

The stiff and extreme cases come from the same registry: the module each spec names in
``PassSpec.extremes`` holds ``EXTREMES`` (a tuple of
:class:`~noisefx.study.extreme.ExtremeCase`); :func:`extremes` lists them by effect.
"""

from __future__ import annotations

import importlib
from collections.abc import Iterator
from types import ModuleType

from noisefx.scene.registry import active_specs
from noisefx.study.extreme import ExtremeCase
from noisefx.study.harness import Bench, Sweep
from noisefx.study.tuning import Tuning

OWN_MODULES = ("noisefx.analysis.sweeps_noise", "noisefx.analysis.sweeps_scale",
               "noisefx.analysis.benches")
ALL, EXTREMES = "all", "extremes"     # `noisefx report all | extremes`: never a sweep's name
_EXTRA: dict[str, Sweep] = {}


def study_modules() -> Iterator[ModuleType]:
    """The noise library's studies modules, then each active spec's (registry order)."""
    names = [*OWN_MODULES, *(s.studies for s in active_specs() if s.studies)]
    for name in dict.fromkeys(names):
        yield importlib.import_module(name)


def _unique(items: list, kind: str) -> dict:
    table: dict = {}
    for item in items:
        if item.name in table and table[item.name] is not item:
            raise ValueError(f"{kind} {item.name!r} registered twice")
        table[item.name] = item
    return dict(sorted(table.items()))


def sweeps() -> dict[str, Sweep]:
    """Every sweep by name (sorted): the studies modules' ``SWEEPS`` and :func:`register` ed
    ones."""
    found = [s for m in study_modules() for s in getattr(m, "SWEEPS", ())]
    table = _unique([*found, *_EXTRA.values()], "sweep")
    taken = sorted({ALL, EXTREMES} & set(table))
    if taken:
        raise ValueError(f"a sweep may not be called {taken[0]!r} (noisefx report {taken[0]})")
    return table


def benches() -> dict[str, Bench]:
    """Every benchmark by name (sorted): the studies modules' ``BENCHES``."""
    return _unique([b for m in study_modules() for b in getattr(m, "BENCHES", ())],
                   "benchmark")


def tunings() -> dict[str, Tuning]:
    """Every effect's knobs for ``noisefx tune`` by effect name: the studies modules'
    ``TUNING``."""
    found = [t for m in study_modules() if (t := getattr(m, "TUNING", None)) is not None]
    return {t.effect: t for t in found}


def register(sweep: Sweep) -> Sweep:
    """Add ``sweep`` beside the declared ones (a name may be registered once); returns it."""
    if sweep.name in _EXTRA and _EXTRA[sweep.name] is not sweep:
        raise ValueError(f"sweep {sweep.name!r} registered twice")
    _EXTRA[sweep.name] = sweep
    return sweep


def unregister(name: str) -> None:
    """Remove a sweep added with :func:`register`."""
    _EXTRA.pop(name, None)


def extremes() -> dict[str, tuple[ExtremeCase, ...]]:
    """Every active spec's stiff and extreme cases (``EXTREMES`` of the module its
    ``PassSpec.extremes`` names), by effect name in registry order; effects without any are
    left out. Case names must be unique within an effect."""
    table: dict[str, tuple[ExtremeCase, ...]] = {}
    for spec in active_specs():
        if not spec.extremes:
            continue
        cases = tuple(getattr(importlib.import_module(spec.extremes), "EXTREMES", ()))
        names = [c.name for c in cases]
        if len(set(names)) != len(names):
            raise ValueError(f"{spec.name}: extreme case names must be unique, got {names}")
        if cases:
            table[spec.name] = cases
    return table
