"""What an effect declares about its stiff and extreme cases: :class:`ExtremeCase` and what one
measured, :class:`Measured`.

Each effect lists its cases in one place, the ``EXTREMES`` tuple of the module its spec names
(``PassSpec.extremes``: ``noisefx.effects.<name>.studies.extremes``, in the effect's
``studies/``): huge coordinates, week-long run times, step counts and tessellation targets at
their range ends, a camera inside a volume or below the ground, NaN in a buffer, one particle
and two million. A case runs through the :class:`~noisefx.passes.study.Session` a study gets
(scenes, hosts and standalone build contexts, never the scene layer itself) and returns a
:class:`Measured`: the figures by name and one line for a report. Its ``checks`` name what must
hold of those figures; the case holds when every check does. ``tests/test_extremes.py`` runs
every declared case (a failing check fails its test and names the check), and ``noisefx report
extremes`` / ``noisefx report all`` show them as a table (case, expected, measured, holds).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from noisefx.passes.study import Session


@dataclass(frozen=True)
class Measured:
    """What a case measured: ``value`` the figures its checks read, by name (numbers, bools,
    short strings), and ``text`` one line for the report (the figures that matter, with
    units)."""

    value: Mapping[str, Any]
    text: str


Check = Callable[[Mapping[str, Any]], bool]


@dataclass(frozen=True)
class ExtremeCase:
    """One stiff or extreme case of an effect.

    ``name`` is unique within the effect (it says the case: "steps 4096, tiny unit");
    ``expected`` says in words what must hold; ``run(session)`` renders or steps and returns a
    :class:`Measured`; ``checks`` maps a short description to a predicate on
    ``Measured.value``. ``quick=False`` leaves the case out of ``noisefx report --quick`` (the
    tests always run it).
    """

    name: str
    expected: str
    run: Callable[[Session], Measured]
    checks: Mapping[str, Check] = field(default_factory=dict)
    quick: bool = True

    def failures(self, measured: Measured) -> list[str]:
        """The descriptions of the checks that do not hold for ``measured`` (a check that
        raises, e.g. on a missing figure, does not hold)."""
        failed = []
        for text, check in self.checks.items():
            try:
                ok = bool(check(measured.value))
            except Exception:   # a missing or broken figure fails its check
                ok = False
            if not ok:
                failed.append(text)
        return failed

    def holds(self, measured: Measured) -> bool:
        """Whether every check holds for ``measured``."""
        return not self.failures(measured)
