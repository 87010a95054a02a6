"""Every effect's stiff and extreme cases, as each declares them in its room
(``app/effects/<name>/studies/extremes.py``, listed by ``PassSpec.extremes``; the types are
``noisefx.passes.extreme``): one test per case, failing with the checks that do not hold and
what was measured. ``noisefx report extremes`` runs the same declarations and tabulates them.

The declarations hold the measurements and the bounds; the docstrings of their modules say
where each tolerance comes from and what was measured on llvmpipe first.
"""

from __future__ import annotations

from typing import Any

import pytest

from noisefx.analysis.studies import extremes
from noisefx.passes.extreme import ExtremeCase
from noisefx.passes.study import Session
from noisefx.scene.registry import BUILTIN
from noisefx.scene.studies import SceneStudies

CASES = [(effect, case) for effect, cases in extremes().items() for case in cases]


def test_every_built_in_effect_declares_extremes() -> None:
    """Every built-in effect has its cases in one place (the sky and the occluders too: a
    camera 9.9e6 m out)."""
    declared = set(extremes())
    assert {spec.name for spec in BUILTIN} <= declared


def test_the_issue_s_cases_are_declared() -> None:
    names = {(effect, case.name) for effect, case in CASES}
    for wanted in [("fire", "steps 1"), ("fire", "steps 4096, tiny unit"),
                   ("fire", "a week-long run, t = 604800 s"),
                   ("fire", "camera inside a unit, turbulent"),
                   ("fire", "camera and unit 9.9e6 m out"),
                   ("landscape", "target_px 0.01"), ("landscape", "target_px 1e4"),
                   ("landscape", "camera below the ground"),
                   ("particles", "dt 0"), ("particles", "dt 1 s"), ("particles", "speed 1e4"),
                   ("particles", "NaN injection"), ("particles", "1 particle"),
                   ("particles", "2,000,000 particles"),
                   ("particles", "a week-long run, t = 604800 s"),
                   ("occluders", "the scene 9.9e6 m out")]:
        assert wanted in names, wanted


@pytest.mark.parametrize(("effect", "case"), CASES,
                         ids=[f"{e}: {c.name}" for e, c in CASES])
def test_extreme_case(ctx: Any, effect: str, case: ExtremeCase) -> None:
    session = Session(ctx, "test", quick=False, scenes=SceneStudies())
    try:
        measured = case.run(session)
    finally:
        session.close()
    print(f"{effect}: {case.name}: {measured.text}\n  {dict(measured.value)}")
    failed = case.failures(measured)
    assert not failed, f"{effect}: {case.name}: {failed} do not hold; measured {measured.text}"
