"""The particles sweep's helpers on synthetic data with known answers, and ``noisefx report
particles --quick`` writing its rows, columns and goals."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from noisefx.effects.particles import sweep as sp
from noisefx.effects.particles.limits import STATE_DTYPE
from tests.scenes import run_cli


def test_fit_order_recovers_a_power_law() -> None:
    dts = [0.2, 0.1, 0.05, 0.025]
    for p in (1.0, 2.0, 4.0, 3.3):
        assert sp.fit_order(dts, [7.0 * d ** p for d in dts]) == pytest.approx(p, abs=1e-12)


def test_fit_range_takes_the_smallest_dts_above_the_floor() -> None:
    dts = [0.2, 0.1, 0.05, 0.025, 0.0125]
    errors = [1e-2, 1e-3, 1e-4, 2e-6, 1.5e-6]          # the last two at the floor
    assert sp.fit_range(dts, errors, floor=1e-6) == [0, 1, 2]
    assert sp.fit_range(dts, [1.0] * 5, floor=1e-6) == [2, 3, 4]
    assert sp.fit_range(dts, [1e-6] * 5, floor=1e-6) == []
    assert sp.fit_range(dts, [math.nan, 1.0, 1.0, 1.0, 1.0], floor=1e-6, points=5) == [1, 2, 3, 4]


def test_dispersion_index_is_one_for_uniform_points_and_grows_when_they_cluster() -> None:
    rng = np.random.default_rng(0)
    uniform = rng.uniform(-0.5, 0.5, (200_000, 3))
    assert sp.dispersion_index(uniform, 0.05) == pytest.approx(1.0, abs=0.05)
    clustered = np.concatenate([uniform[:100_000], np.repeat(uniform[:50_000], 2, axis=0)])
    assert sp.dispersion_index(clustered, 0.05) > 1.3          # pairs: about 1 + 2/3
    far = uniform + 10.0                                       # outside the cells: ignored
    assert sp.dispersion_index(np.concatenate([uniform, far]), 0.05) == pytest.approx(
        sp.dispersion_index(uniform, 0.05))


def test_start_state_and_pool_settings() -> None:
    s = sp.start_state(1000, half=1.5)
    assert s.dtype == STATE_DTYPE and len(s) == 1000
    assert np.abs(s["pos_age"][:, :3]).max() <= 1.5 and np.all(s["pos_age"][:, 3] > 0)
    assert np.all(s["vel_life"][:, 3] == sp.LIFE) and np.all(s["gen"] == 0)
    pool = sp.pool_settings(sp.field_settings("stiff"), "rk4", 1000, 8)
    assert (pool.integrator, pool.max_substeps, pool.count) == ("rk4", 8, 1000)
    assert not pool.fluid.enabled and pool.drift == (0.0, 0.0, 0.0) and pool.max_dt >= 1.0


def test_particles_sweep_is_registered() -> None:
    result = run_cli("report", "--list")
    assert result.returncode == 0, result.stderr
    assert "particles" in result.stdout


def test_particles_report_quick_writes_the_rows_and_goals(tmp_path: Path) -> None:
    """The quick run (~30 s on llvmpipe): every case a row, the columns, the turning field's
    orders within +-0.3 of 1, 2, 4, the stiff goal (Euler without substeps not bounded, the
    default RK2 with substeps bounded) and the fluid's divergence falling."""
    from noisefx.analysis.report import read_csv

    result = run_cli("report", "particles", "--quick", "--out", str(tmp_path), timeout=300)
    assert result.returncode == 0, result.stderr
    assert {p.name for p in tmp_path.iterdir()} >= {"particles.csv", "particles.md"}
    rows = read_csv(tmp_path / "particles.csv")
    assert [r["case"] for r in rows] == [c.label for c in sp._cases(True)]
    assert set(sp.COLUMNS) | {"case", "kind", "field", "integrator", "dt", "seconds", "error",
                              "pareto"} <= set(rows[0])
    by = {r["case"]: r for r in rows}
    for i in sp.INTEGRATORS:
        row = by[f"scene: {i} dt 0.1"]
        assert float(row["seconds"]) > 0 and float(row["error"]) == float(row["mean_err"]) > 0
        assert float(row["max_err"]) >= float(row["mean_err"])
        assert by[f"turning: {i} dt 0.1"]["seconds"] == ""          # not plotted
        fitted = [r for r in rows if r["case"].startswith(f"turning: {i} ") and r["fit"] == "True"]
        assert len(fitted) == sp.FIT_POINTS
        order = float(fitted[0]["order"])
        assert abs(order - sp.EXPECTED_ORDER[i]) <= sp.ORDER_TOL
    assert by["GOAL orders turning"]["met"] == "True"
    assert float(by["GOAL orders scene"]["order"]) > 2.5      # C1 field: RK4 -> 3
    assert by["stiff: euler no substeps"]["bounded"] == "False"
    assert by["stiff: rk2 adaptive"]["bounded"] == "True"
    assert by["GOAL stiff"]["met"] == "True"
    assert int(by["stiff: rk4 adaptive"]["substeps_max"]) > 1
    assert all(by[f"stiff: {i} {a}"]["nan_respawns"] == "0" for i in sp.INTEGRATORS
               for a in ("adaptive", "no substeps"))
    assert by["GOAL fluid"]["met"] == "True"
    assert float(by["fluid: rbgs 20 iterations"]["max_div"]) < float(
        by["fluid: rbgs 0 iterations"]["max_div"])
    assert "| GOAL stiff |" in (tmp_path / "particles.md").read_text()


def test_bench_particles_prints_both_timings_and_their_ratio() -> None:
    """``noisefx bench particles`` on a small pool: the renderer, both ms and the ratio
    (a benchmark: no timing is asserted)."""
    import json

    result = run_cli("bench", "particles", "--count", "2000", "--no-fluid", "--json",
                     timeout=300)
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    assert report["renderer"] and report["goal_ratio"] == 5.0
    rows = report["rows"]
    assert [r["name"] for r in rows] == ["exact vortex"]
    r = rows[0]
    assert r["count"] == 2000 and r["gpu_ms"] > 0 and r["numpy_ms"] > 0
    assert r["ratio"] == pytest.approx(r["numpy_ms"] / r["gpu_ms"])
    bad = run_cli("bench", "particles", "--set", "particles.count=0")
    assert bad.returncode == 2 and "particles.count" in bad.stderr
