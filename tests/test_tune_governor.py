"""The demo's live re-tuning (``noisefx demo --budget-ms``): with a fake clock, nothing changes
while the frame time stays in the band or leaves it for less than a second; over the budget for
a second it goes cheaper, under the band for a second it goes finer; then the window under
Xvfb runs with a budget (tables measured, applied at start)."""

from __future__ import annotations

from pathlib import Path

import pytest

from noisefx.analysis.tune.choose import BudgetError, Option
from noisefx.analysis.tune.governor import Governor
from noisefx.analysis.tune.tables import EffectTable, Tables
from noisefx.schema.override import Override
from tests.scenes import run_cli, xvfb


def _tables() -> Tables:
    opts = [Option({"steps": n}, ms, err) for n, ms, err in
            ((4.0, 10.0, 1.0), (8.0, 20.0, 0.5), (16.0, 40.0, 0.2), (32.0, 80.0, 0.0))]
    return Tables("t", "r", (64, 36), 60, 50.0, 10.0,
                  {"fire": EffectTable("fire", "steps", {"steps": 16.0}, {"steps": 64.0}, 1.0,
                                       opts)})


def _feed(g: Governor, ms: float, seconds: float, start: float, fps: float = 30.0):
    out, t = [], start
    while t < start + seconds:
        overrides = g.observe(ms, t)
        if overrides:
            out.append((t, [str(o) for o in overrides]))
        t += 1.0 / fps
    return out, t


def test_the_initial_choice_fits_the_budget() -> None:
    g = Governor(_tables(), 60.0)
    assert g.initial_overrides() == [Override.at("fire.steps", 16.0)]       # 10 + 40 <= 54
    assert Governor(_tables(), 35.0).initial_overrides() == [Override.at("fire.steps", 8.0)]
    assert Governor(_tables(), 30.0).initial_overrides() == [Override.at("fire.steps", 4.0)]
    assert str(g.initial_overrides()[0]) == "fire.steps=16.0"   # what the CLI prints


def test_in_the_band_or_a_short_excursion_changes_nothing() -> None:
    g = Governor(_tables(), 60.0)
    changes, t = _feed(g, 50.0, 5.0, 0.0)                   # inside [45, 60]
    assert changes == []
    changes, t = _feed(g, 90.0, 0.8, t)                     # over, but under a second
    assert changes == []
    changes, t = _feed(g, 55.0, 3.0, t)
    assert changes == []
    for _ in range(3):                                      # single hitches of 2 s each
        assert g.observe(2000.0, t) is None
        changes, t = _feed(g, 50.0, 2.0, t + 2.0)
        assert changes == []
    assert g.changes == 0


def test_over_the_budget_for_a_second_goes_cheaper_and_holds() -> None:
    g = Governor(_tables(), 60.0)
    changes, t = _feed(g, 100.0, 1.5, 0.0)           # measured 2x the prediction (50 ms)
    assert len(changes) == 1
    when, sets = changes[0]
    assert 1.0 <= when < 1.2 and sets == ["fire.steps=4.0"]   # budget / 2 = 30: 10 + 10
    assert "over the budget's band" in g.last_reason
    later, _ = _feed(g, 100.0, 0.5, t)               # the next decision waits a second
    assert later == []


def test_under_the_band_for_a_second_goes_finer() -> None:
    g = Governor(_tables(), 60.0)
    changes, _ = _feed(g, 25.0, 1.5, 0.0)            # half the prediction: room for more
    assert [s for _, s in changes] == [["fire.steps=32.0"]]


def test_an_unreachable_budget_ends_at_the_cheapest_point() -> None:
    g = Governor(_tables(), 60.0)
    g.budget_ms = 5.0                                  # the panel's slider
    changes, _ = _feed(g, 50.0, 1.5, 0.0)
    assert [s for _, s in changes] == [["fire.steps=4.0"]]


def test_the_window_runs_with_a_budget(tmp_path: Path) -> None:
    with xvfb() as display:
        run = run_cli("demo", "fire_candle", "--size", "64x36", "--no-panel", "--quit-after", "20",
                      "--budget-ms", "500", env={"DISPLAY": display,
                                                 "XDG_CACHE_HOME": str(tmp_path / "cache")},
                      cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    assert "tune: fire" in run.stderr                    # the tables were measured first
    assert list((tmp_path / "cache" / "noisefx" / "tune").glob("*.json"))
    bad = run_cli("demo", "fire_candle", "--budget-ms", "-3", cwd=tmp_path)
    assert bad.returncode == 2 and "must be > 0" in bad.stderr


def _scaled_tables() -> Tables:
    """The fire's table with the whole frame measured at three render scales: at 0.5 the fire
    costs half (ratio 0.5 of its own 40 ms) and the fixed part 6 ms, with an image error."""
    from noisefx.analysis.tune.frame import ScaleRow

    t = _tables()
    t.own_ms = {"fire": 40.0}
    t.scales = [ScaleRow(1.0, 50.0, {"fire": 40.0}, 10.0, 0.0, 0.0),
                ScaleRow(0.75, 35.0, {"fire": 28.0}, 7.0, 2.0, 0.5),
                ScaleRow(0.5, 26.0, {"fire": 20.0}, 6.0, 4.0, 1.0)]
    return t


def test_the_render_scale_is_a_knob_of_the_whole_frame() -> None:
    """Where the budget allows, scale 1 (no image error); where the fire's finest points
    no longer fit, a smaller scale when it buys less error than coarser fire steps; below
    every scale's cheapest frame, a one-line refusal naming the smallest scale."""
    t = _scaled_tables()
    roomy = t.choose(200.0)
    assert roomy.options["render"].point == {"scale": 1.0}
    assert roomy.options["fire"].point == {"steps": 32.0}
    # 45 ms: at scale 1 fire 16 steps (10 + 40 = 50 > 40.5) no; steps 8 (error 0.5) fits;
    # at 0.75 steps 16 costs 40 x 0.7 = 28 + 7 = 35 (error 0.2 + 0.5): steps 8 at scale 1 wins
    mid = t.choose(45.0)
    assert mid.error == min(0.5, 0.2 + 0.5)
    assert mid.expected_ms <= 0.9 * 45.0
    assert mid.expected_ms == t.base_ms + sum(o.ms for o in mid.options.values())
    # 15 ms: only scale 0.5 with 4 steps fits (6 + 10 x 0.5 = 11 <= 13.5)
    tight = t.choose(15.0)
    assert tight.options["render"].point == {"scale": 0.5}
    assert [str(o) for o in Governor(t, 15.0).initial_overrides()] == [
        "fire.steps=4.0", "render.scale=0.5"]
    with pytest.raises(BudgetError) as info:
        t.choose(10.0)
    assert "\n" not in str(info.value) and "render scale 0.5" in str(info.value)
    cheapest = Governor(t, 10.0).cheapest()
    assert cheapest.options["render"].point == {"scale": 0.5}
    assert cheapest.expected_ms == pytest.approx(11.0)


def test_the_cheapest_frame_is_the_least_over_every_scale_not_the_smallest_scale() -> None:
    """On a cheap scene the upscaler's own pass can cost more than the pixels it saves (CI
    measured 2.17 ms at scale 0.5 against 2.11 ms chosen at a larger scale): the cheapest
    frame is the least sum over the scales, so no choice ever costs less than it."""
    from noisefx.analysis.tune.frame import ScaleRow

    t = _tables()
    t.own_ms = {"fire": 40.0}
    t.scales = [ScaleRow(1.0, 50.0, {"fire": 40.0}, 10.0, 0.0, 0.0),
                ScaleRow(0.75, 45.0, {"fire": 30.0}, 15.0, 2.0, 0.5),   # upscale: +5 fixed
                ScaleRow(0.5, 46.0, {"fire": 28.0}, 18.0, 4.0, 1.0)]    # fire barely shrinks
    cheapest = t.cheapest(10.0)
    # scale 1: 10 + 10 = 20; scale 0.75: 15 + 10 x 0.75 = 22.5; scale 0.5: 18 + 7 = 25
    assert cheapest.options["render"].point == {"scale": 1.0}
    assert cheapest.expected_ms == pytest.approx(20.0)
    for budget in (23.0, 30.0, 45.0, 100.0, 400.0):
        assert t.choose(budget).expected_ms >= cheapest.expected_ms - 1e-9
    with pytest.raises(BudgetError, match=r"20\.0 ms per frame at render scale 1 "):
        t.choose(20.0)


def test_the_tables_keep_their_scale_rows_through_the_cache() -> None:
    t = _scaled_tables()
    back = Tables.from_json(t.as_json())
    assert back.scales == t.scales and back.own_ms == t.own_ms
    assert back.choose(15.0) == t.choose(15.0)
