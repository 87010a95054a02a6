"""What an effect offers the frame-budget tuner (``noisefx tune``): its quality knobs.

An effect's studies module may hold ``TUNING``, a :class:`Tuning`: from the effect's settings
in a scene it gives a short list of candidate points (each a mapping of the effect's keys to
values, e.g. ``{"steps": 12, "resolution": "half"}``) and one reference point finer than all
of them. The tuner renders the scene at each point (only that effect's keys changed), measures
the effect's milliseconds and the image's distance from the reference render, and chooses one
point per effect under a budget (:mod:`noisefx.analysis.tune`). The candidates stay near the
scene's own values (multiples of them), so the table is measured where the scene lives and the
scene's own point is always one of them.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

Point = Mapping[str, Any]


@dataclass(frozen=True)
class Tuning:
    """An effect's knobs: ``points(settings)`` the candidates (the scene's own point among
    them), ``reference(settings)`` the finer point the errors are measured against, and
    ``doc`` what the knobs are (the tuner's output names it)."""

    effect: str
    points: Callable[[Any], Sequence[Point]]
    reference: Callable[[Any], Point]
    doc: str

    def own_point(self, settings: Any) -> dict[str, Any]:
        """The scene's own values of the keys the candidates vary."""
        keys = {k for p in self.points(settings) for k in p}
        return {k: lookup(settings, k) for k in sorted(keys)}


def lookup(settings: Any, dotted: str) -> Any:
    """``settings.a.b`` for ``"a.b"`` (a key of a sub-table such as ``vortex.grid``)."""
    value = settings
    for part in dotted.split("."):
        value = getattr(value, part)
    return value


def scaled(value: float, factors: Sequence[float], lo: float = 0.0,
           whole: bool = False) -> list[float | int]:
    """``value`` times each factor (at least ``lo``; rounded to ints when ``whole``), in order,
    without repeats."""
    out: list[float | int] = []
    for f in factors:
        v = max(lo, value * f)
        v = round(v) if whole else float(v)
        if v not in out:
            out.append(v)
    return out
