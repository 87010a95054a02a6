"""Which sweeps and benchmarks exist: the noise library's (this package's studies modules)
and every registered effect's (the module its spec names in ``PassSpec.studies``).

A studies module holds ``SWEEPS`` (a tuple of :class:`~noisefx.passes.study.Sweep`) and/or
``BENCHES`` (a tuple of :class:`~noisefx.passes.study.Bench`) and/or ``TUNING`` (the effect's
knobs for the frame-budget tuner, :class:`~noisefx.passes.tuning.Tuning`). ``noisefx report`` and
``noisefx bench`` list exactly these, so a new effect's sweep or benchmark appears with no
command-line edit. :func:`register` adds a sweep by hand (tests use throw-away ones).
"""

from __future__ import annotations

import importlib
from collections.abc import Iterator
from types import ModuleType

from noisefx.passes.study import Bench, Sweep
from noisefx.passes.tuning import Tuning
from noisefx.scene.registry import active_specs

OWN_MODULES = ("noisefx.analysis.sweeps_noise", "noisefx.analysis.benches")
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
    return _unique([*found, *_EXTRA.values()], "sweep")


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
