"""The frame-budget tuner: the chooser against an exhaustive search, monotone in the budget,
a budget below the cheapest choice refused in one line, and the command on a small scene (the
written scene validates; with cached tables the same choice every time)."""

from __future__ import annotations

import itertools
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from noisefx.analysis.tune.choose import BudgetError, Option, choose, pareto
from noisefx.scene.loader import load_scene

BUDGETS = (30.0, 45.0, 60.0, 90.0, 150.0)


def _tables(seed: int) -> dict[str, list[Option]]:
    rng = np.random.default_rng(seed)
    out = {}
    for name in ("a", "b", "c"):
        n = int(rng.integers(2, 7))
        ms = np.sort(rng.uniform(1.0, 40.0, n))
        err = rng.uniform(0.0, 1.0, n)
        out[name] = [Option({"k": i}, float(m), float(e)) for i, (m, e) in
                     enumerate(zip(ms, err, strict=True))]
    return out


def _exhaustive(tables, base: float, budget: float, step: float) -> float:
    """The smallest summed error over every combination whose costs, each rounded up to
    ``step`` ms (as the chooser bins them), fit 90 % of the budget."""
    best = np.inf
    for combo in itertools.product(*tables.values()):
        cost = sum(np.ceil(o.ms / step - 1e-9) for o in combo)
        if cost <= np.floor((0.9 * budget - base) / step + 1e-9):
            best = min(best, sum(o.error for o in combo))
    return best


def test_pareto_keeps_only_undominated_options() -> None:
    opts = [Option({"k": 0}, 5.0, 0.5), Option({"k": 1}, 6.0, 0.6),
            Option({"k": 2}, 4.0, 0.9), Option({"k": 3}, 9.0, 0.1)]
    assert [o.point["k"] for o in pareto(opts)] == [2, 0, 3]


@pytest.mark.parametrize("seed", range(8))
def test_choice_equals_the_exhaustive_search_and_fits(seed: int) -> None:
    tables, base = _tables(seed), 7.5
    for budget in BUDGETS:
        want = _exhaustive(tables, base, budget, 0.01)
        try:
            got = choose(tables, base, budget, resolution_ms=0.01)
        except BudgetError:
            assert want == np.inf
            continue
        assert got.expected_ms <= 0.9 * budget + 1e-9
        assert got.error == pytest.approx(want, abs=1e-12)


@pytest.mark.parametrize("seed", range(8))
def test_a_larger_budget_never_yields_a_larger_error(seed: int) -> None:
    tables = _tables(seed)
    errors = []
    for budget in BUDGETS:
        try:
            errors.append(choose(tables, 5.0, budget).error)
        except BudgetError:
            errors.append(np.inf)
    assert all(b <= a for a, b in itertools.pairwise(errors)), errors


def test_a_budget_below_the_cheapest_choice_is_refused() -> None:
    tables = {"a": [Option({}, 10.0, 0.3)], "b": [Option({}, 20.0, 0.1)]}
    with pytest.raises(BudgetError, match=r"below the cheapest choice: 35\.0 ms"):
        choose(tables, 5.0, 30.0)
    assert choose(tables, 5.0, 40.0).expected_ms == 35.0


def _tune(tmp_path: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "noisefx", "tune", "fire_candle",
                           "--size", "64x36", "--frame", "2", "--repeats", "1",
                           "--cache", str(tmp_path / "cache"), *args],
                          capture_output=True, text=True, timeout=600)


def test_the_command_writes_a_valid_scene_and_is_deterministic_with_its_cache(
        tmp_path: Path) -> None:
    out = tmp_path / "tuned.toml"
    first = _tune(tmp_path, "--budget-ms", "400", "--out", str(out))
    assert first.returncode == 0, first.stderr
    assert "measured now" in first.stdout
    tuned = load_scene(str(out))                      # validates
    assert tuned.passes["fire"].steps >= 2.0
    text = out.read_text()
    budgets = {}
    for budget in ("400", "150", "80", "60", "50"):
        again = _tune(tmp_path, "--budget-ms", budget, "--out", str(tmp_path / f"{budget}.toml"))
        if again.returncode == 2:
            assert "below the cheapest choice" in again.stderr
            assert len(again.stderr.strip().splitlines()) == 1      # cached: no progress
            assert not (tmp_path / f"{budget}.toml").exists()
            continue
        assert again.returncode == 0, again.stderr
        assert "cached tables" in again.stdout
        summed = next(line for line in again.stdout.splitlines()
                      if line.startswith("expected:"))
        budgets[float(budget)] = float(summed.rsplit(" ", 1)[1])
    assert (tmp_path / "400.toml").read_text() == text          # the same choice
    errors = [budgets[b] for b in sorted(budgets)]
    assert all(b <= a for a, b in itertools.pairwise(errors)), budgets
    as_json = _tune(tmp_path, "--budget-ms", "400", "--out", str(tmp_path / "j.toml"), "--json")
    assert as_json.returncode == 0, as_json.stderr
    data = json.loads(as_json.stdout)                           # the whole stdout
    assert data["bench"] == "tune" and data["cached_tables"] and data["budget_ms"] == 400
    assert (tmp_path / "j.toml").read_text() == text
    fire = data["chosen"]["fire"]
    assert tuned.passes["fire"].steps == fire["point"]["steps"]
    assert data["expected_ms"] == pytest.approx(data["base_ms"] + sum(
        c["ms"] for c in data["chosen"].values()))
    assert data["cheapest_ms"] <= data["expected_ms"] <= 0.9 * 400
    assert data["measured_ms"] is None and data["ratio"] is None


def test_bad_budgets_are_one_line_errors(tmp_path: Path) -> None:
    for budget, why in (("0", "must be > 0"), ("0.01", "below the cheapest choice")):
        got = _tune(tmp_path, "--budget-ms", budget, "--out", str(tmp_path / "x.toml"))
        assert got.returncode == 2
        errors = [line for line in got.stderr.splitlines() if "error:" in line]
        assert len(errors) == 1 and why in errors[0], got.stderr    # progress lines aside
        assert not (tmp_path / "x.toml").exists()
