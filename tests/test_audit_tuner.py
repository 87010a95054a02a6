"""The frame-budget tuner's chooser at its default bins (0.25 ms) and its Pareto filter, the
cases an audit found no test for (issue 26, part 10): every choice fits 90 % of its budget
where rounding matters, the chooser equals an exhaustive search at 0.25 ms bins on budgets
off the bins, and a tied, costlier option never stays on a front. Pure Python, no GL."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from noisefx.analysis.tune.choose import (
    HEADROOM,
    RESOLUTION_MS,
    BudgetError,
    Option,
    choose,
    pareto,
)

STEP = 0.25          # the default bins, written out: the tests hold the chooser to them


def _tables(rng: np.random.Generator, quantum: float | None = None) -> dict[str, list[Option]]:
    """Three effects of 2-6 options, costs 0.3-12 ms off the bins; with ``quantum``, costs
    and errors rounded to it (ties in both)."""
    out = {}
    for name in ("a", "b", "c"):
        n = int(rng.integers(2, 7))
        ms, err = rng.uniform(0.3, 12.0, n), rng.uniform(0.0, 1.0, n)
        if quantum is not None:
            ms, err = np.round(ms / quantum) * quantum + quantum, np.round(err * 4) / 4
        out[name] = [Option({"k": i}, float(m), float(e)) for i, (m, e) in
                     enumerate(zip(ms, err, strict=True))]
    return out


def _exhaustive(tables: dict[str, list[Option]], base: float, budget: float) -> float:
    """The smallest summed error over every combination whose costs, each rounded up to a
    0.25 ms bin, fit in the whole bins below 90 % of the budget."""
    room = math.floor((0.9 * budget - base) / STEP + 1e-9)
    best = math.inf
    for combo in itertools.product(*tables.values()):
        if sum(math.ceil(o.ms / STEP - 1e-9) for o in combo) <= room:
            best = min(best, sum(o.error for o in combo))
    return best


def _dominated(o: Option, options: list[Option]) -> bool:
    return any(p.ms <= o.ms and p.error <= o.error and (p.ms < o.ms or p.error < o.error)
               for p in options)


def test_the_defaults_are_what_these_tests_assume() -> None:
    assert RESOLUTION_MS == STEP and HEADROOM == 0.9


# guards: cost bins rounded (round) instead of ceiled; budget bins ceiled instead of floored
def test_every_choice_at_the_default_bins_fits_90_percent_of_its_budget() -> None:
    """100 random tables, each on 12 budgets that are not whole bins: the expected frame time
    is at most 0.9 x the budget (a rounded-down cost, or a budget rounded up to the next
    bin, lets a choice overrun it by up to a bin per effect)."""
    rng = np.random.default_rng(26)
    checked = 0
    for _ in range(100):
        tables, base = _tables(rng), float(rng.uniform(0.0, 3.0))
        cheapest = base + sum(min(o.ms for o in t) for t in tables.values())
        for budget in np.linspace(cheapest / 0.9 + 0.01, cheapest / 0.9 + 25.0, 12):
            try:
                got = choose(tables, base, float(budget))
            except BudgetError:         # the cheapest options' bins do not fit
                continue
            assert got.expected_ms <= 0.9 * budget + 1e-9, (budget, got.options)
            checked += 1
    assert checked > 1000


# guards: cost bins rounded instead of ceiled; budget bins ceiled instead of floored
@pytest.mark.parametrize("seed", range(4))
def test_the_choice_equals_the_exhaustive_search_at_0_25_ms_bins(seed: int) -> None:
    """At the default bins, on budgets between bins: the chooser's summed error is the
    exhaustive search's (which ceils costs and floors the room, as documented)."""
    rng = np.random.default_rng(100 + seed)
    tables, base = _tables(rng), 0.6
    cheapest = base + sum(min(o.ms for o in t) for t in tables.values())
    for budget in np.linspace(cheapest / 0.9 + 0.07, cheapest / 0.9 + 20.0, 15):
        want = _exhaustive(tables, base, float(budget))
        try:
            got = choose(tables, base, float(budget))
        except BudgetError:
            assert want == math.inf, budget
            continue
        assert got.error == pytest.approx(want, abs=1e-12), budget


# guards: cost bins rounded instead of ceiled
def test_a_cost_just_over_a_bin_is_charged_the_next_bin() -> None:
    """1.1 ms is 4.4 bins, charged 5: with 1.0 ms of room (budget 1.0 / 0.9) the 0.9 ms
    option is chosen, never the 1.1 ms one (rounding would charge it 4 bins: it would fit)."""
    tables = {"a": [Option({"k": 0}, 0.9, 1.0), Option({"k": 1}, 1.1, 0.0)]}
    got = choose(tables, 0.0, 1.0 / 0.9)
    assert got.options["a"].point == {"k": 0} and got.expected_ms == 0.9


# guards: budget bins ceiled instead of floored
def test_room_between_bins_is_floored_to_a_whole_bin() -> None:
    """1.2 ms of room holds 4 whole bins (1.0 ms), not 5: a 1.25 ms option does not fit."""
    tables = {"a": [Option({"k": 0}, 1.0, 1.0), Option({"k": 1}, 1.25, 0.0)]}
    got = choose(tables, 0.0, 1.2 / 0.9)
    assert got.options["a"].point == {"k": 0} and got.expected_ms == 1.0
    assert choose(tables, 0.0, 1.25 / 0.9).options["a"].point == {"k": 1}   # it can choose it


# guards: pareto's `<` made `<=` (a tied, costlier option kept)
def test_a_tied_costlier_option_is_not_on_the_front() -> None:
    """Equal error at 2, 3 and 5 ms: only the 2 ms option stays (the others are dominated:
    cost more, err no less)."""
    opts = [Option({"k": 0}, 3.0, 0.4), Option({"k": 1}, 2.0, 0.4), Option({"k": 2}, 1.0, 0.8),
            Option({"k": 3}, 5.0, 0.4), Option({"k": 4}, 6.0, 0.1)]
    assert [o.point["k"] for o in pareto(opts)] == [2, 1, 4]


# guards: pareto's `<` made `<=`; the Pareto filter (a second, independent test)
def test_the_front_is_the_definition_on_tables_with_ties() -> None:
    """Random tables with costs and errors on coarse steps (many ties): the front holds
    exactly one option per undominated (cost, error) pair, none dominated, cheapest first
    with strictly falling errors; the chooser's fronts are these."""
    rng = np.random.default_rng(7)
    for _ in range(300):
        opts = _tables(rng, quantum=1.0)["a"]
        front = pareto(opts)
        undominated = {(o.ms, o.error) for o in opts if not _dominated(o, opts)}
        assert sorted((o.ms, o.error) for o in front) == sorted(undominated)
        assert all(a.ms < b.ms and a.error > b.error for a, b in itertools.pairwise(front))
    tables = _tables(np.random.default_rng(8), quantum=1.0)
    got = choose(tables, 0.0, 100.0)
    assert all(list(got.fronts[n]) == pareto(tables[n]) for n in tables)
    assert not any(_dominated(got.options[n], tables[n]) for n in tables)
