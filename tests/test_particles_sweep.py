"""The particles sweep's helpers on synthetic data with known answers, and ``noisefx report
particles --quick`` writing its rows, columns and goals; `bench particles`' step parts.

The thresholds are this test's own (each with its reason), not the sweep's constants: the
report's figures are checked against them, and the sweep's fitted orders, ``bounded`` flags
and goal verdicts (``met``) are recomputed here from its rows and must agree.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from pathlib import Path

import numpy as np
import pytest

from noisefx.effects.particles.limits import STATE_DTYPE
from noisefx.effects.particles.studies import common, convergence, stiff
from noisefx.effects.particles.studies.sweep import COLUMNS, cases
from tests.scenes import run_cli

INTEGRATORS = ("euler", "rk2", "rk4")
# the textbook global orders of explicit Euler, midpoint RK2 and classic RK4
EXPECTED_ORDER = {"euler": 1.0, "rk2": 2.0, "rk4": 4.0}
# the fits are over 3 dts of a float32 GPU run: measured 1.00, 2.00, 3.95 (--quick) in the
# turning field; +-0.3 tolerates fitting noise and still tells every order from the next
ORDER_TOL = 0.3
# the sweep fits each order over the 3 smallest dts whose mean error is >= 10x the float32
# floor (docs/effects/particles.md): recomputed here from the rows
FIT_POINTS, FLOOR_MARGIN = 3, 10.0
# "bounded" in the stiff field (lambda = 0.1 m, the finest octave's wavelength): one frame's
# mean error at most a tenth of lambda, the dispersion index (1 for a divergence-free flow)
# at most 1.2, no NaN respawns. Measured (--quick): Euler without substeps 0.36 lambda,
# RK2 adaptive 0.056 lambda and 1.04
BOUND_ERROR, BOUND_DISPERSION = 0.1, 1.2


def test_fit_order_recovers_a_power_law() -> None:
    dts = [0.2, 0.1, 0.05, 0.025]
    for p in (1.0, 2.0, 4.0, 3.3):
        errors = [7.0 * d ** p for d in dts]
        assert convergence.fit_order(dts, errors) == pytest.approx(p, abs=1e-12)


def test_fit_range_takes_the_smallest_dts_above_the_floor() -> None:
    dts = [0.2, 0.1, 0.05, 0.025, 0.0125]
    errors = [1e-2, 1e-3, 1e-4, 2e-6, 1.5e-6]          # the last two at the floor
    fit = lambda e, points=3: convergence.fit_range(dts, e, 1e-6, points, 10.0)  # noqa: E731
    assert fit(errors) == [0, 1, 2]
    assert fit([1.0] * 5) == [2, 3, 4]
    assert fit([1e-6] * 5) == []
    assert fit([math.nan, 1.0, 1.0, 1.0, 1.0], points=5) == [1, 2, 3, 4]
    assert fit([1e-2, 1e-3, 1e-4, 1e-5, 9e-6]) == [1, 2, 3]    # 10x the floor is usable


def test_dispersion_index_is_one_for_uniform_points_and_grows_when_they_cluster() -> None:
    rng = np.random.default_rng(0)
    uniform = rng.uniform(-0.5, 0.5, (200_000, 3))
    assert stiff.dispersion_index(uniform, 0.05) == pytest.approx(1.0, abs=0.05)
    clustered = np.concatenate([uniform[:100_000], np.repeat(uniform[:50_000], 2, axis=0)])
    assert stiff.dispersion_index(clustered, 0.05) > 1.3          # pairs: about 1 + 2/3
    far = uniform + 10.0                                       # outside the cells: ignored
    assert stiff.dispersion_index(np.concatenate([uniform, far]), 0.05) == pytest.approx(
        stiff.dispersion_index(uniform, 0.05))


def test_start_state_and_pool_settings() -> None:
    s = common.start_state(1000, half=1.5)
    assert s.dtype == STATE_DTYPE and len(s) == 1000
    assert np.abs(s["pos_age"][:, :3]).max() <= 1.5 and np.all(s["pos_age"][:, 3] > 0)
    assert np.all(s["vel_life"][:, 3] == common.LIFE) and np.all(s["gen"] == 0)
    pool = common.pool_settings(common.field_settings("stiff"), "rk4", 1000, 8)
    assert (pool.integrator, pool.max_substeps, pool.count) == ("rk4", 8, 1000)
    assert not pool.fluid.enabled and pool.drift == (0.0, 0.0, 0.0) and pool.max_dt >= 1.0


def test_particles_sweep_is_registered() -> None:
    result = run_cli("report", "--list")
    assert result.returncode == 0, result.stderr
    assert "particles" in result.stdout


def turning_order(rows: list[dict[str, str]], integrator: str, floor: float
                  ) -> tuple[float, list[str]]:
    """The order fitted as the sweep documents it, from the turning field's rows: the slope
    of log(mean error) against log(dt) over the FIT_POINTS smallest dts whose error is at
    least FLOOR_MARGIN x the floor; and those rows' cases."""
    mine = [r for r in rows if r["case"].startswith(f"turning: {integrator} dt")]
    usable = [r for r in mine if float(r["mean_err"]) >= FLOOR_MARGIN * floor]
    fit = sorted(usable, key=lambda r: float(r["dt"]))[:FIT_POINTS]
    dts = np.log([float(r["dt"]) for r in fit])
    errors = np.log([float(r["mean_err"]) for r in fit])
    return float(np.polyfit(dts, errors, 1)[0]), sorted(r["case"] for r in fit)


def bounded(row: dict[str, str]) -> bool:
    return (float(row["err1_mean_lambda"]) <= BOUND_ERROR
            and float(row["dispersion"]) <= BOUND_DISPERSION and row["nan_respawns"] == "0")


def test_particles_report_quick_writes_the_rows_and_goals(tmp_path: Path) -> None:
    """The quick run (~30 s on llvmpipe): every case a row, the columns; the turning field's
    orders (recomputed from its rows) within ORDER_TOL of 1, 2, 4; in the stiff field Euler
    without substeps not bounded and the default RK2 with substeps bounded; the fluid's
    divergence falling with the iterations - and the sweep's own flags and verdicts agree."""
    from noisefx.analysis.report import read_csv

    result = run_cli("report", "particles", "--quick", "--out", str(tmp_path), timeout=300)
    assert result.returncode == 0, result.stderr
    assert {p.name for p in tmp_path.iterdir()} >= {"particles.csv", "particles.md"}
    rows = read_csv(tmp_path / "particles.csv")
    assert [r["case"] for r in rows] == [c.label for c in cases(True)]
    assert set(COLUMNS) | {"case", "kind", "field", "integrator", "dt", "seconds", "error",
                           "pareto"} <= set(rows[0])
    by = {r["case"]: r for r in rows}
    floor = float(by["turning: reference"]["floor"])
    orders_met = True
    for i in INTEGRATORS:
        row = by[f"scene: {i} dt 0.1"]
        assert float(row["seconds"]) > 0 and float(row["error"]) == float(row["mean_err"]) > 0
        assert float(row["max_err"]) >= float(row["mean_err"])
        assert by[f"turning: {i} dt 0.1"]["seconds"] == ""          # not plotted
        order, fit = turning_order(rows, i, floor)
        assert len(fit) == FIT_POINTS
        flagged = sorted(r["case"] for r in rows
                         if r["case"].startswith(f"turning: {i} ") and r["fit"] == "True")
        assert flagged == fit
        assert all(float(by[c]["order"]) == pytest.approx(order, rel=1e-9) for c in fit)
        assert abs(order - EXPECTED_ORDER[i]) <= ORDER_TOL, (i, order)
        orders_met &= abs(order - EXPECTED_ORDER[i]) <= ORDER_TOL
    assert by["GOAL orders turning"]["met"] == str(orders_met)
    assert float(by["GOAL orders scene"]["order"]) > 2.5      # C1 field: RK4 -> 3
    stiff_rows = {f"{i} {a}": by[f"stiff: {i} {a}"] for i in INTEGRATORS
                  for a in ("adaptive", "no substeps")}
    for name, row in stiff_rows.items():
        assert row["bounded"] == str(bounded(row)), name
        assert row["nan_respawns"] == "0", name
    assert not bounded(stiff_rows["euler no substeps"])
    assert bounded(stiff_rows["rk2 adaptive"])
    assert by["GOAL stiff"]["met"] == "True"
    assert int(stiff_rows["rk4 adaptive"]["substeps_max"]) > 1
    falls = True
    for solver in ("jacobi", "rbgs"):
        mine = sorted((r for r in rows if r["case"].startswith(f"fluid: {solver} ")),
                      key=lambda r: int(r["iterations"]))
        divs = [float(r["max_div"]) for r in mine]
        assert len(divs) >= 3
        falls &= all(b < a for a, b in itertools.pairwise(divs))
    assert falls
    assert by["GOAL fluid"]["met"] == str(falls)
    assert "| GOAL stiff |" in (tmp_path / "particles.md").read_text()


def test_bench_particles_prints_both_timings_and_their_ratio() -> None:
    """``noisefx bench particles`` on a small pool: the renderer, both ms and the ratio, the
    steps it warmed up and timed as asked (a benchmark: no timing is asserted)."""
    import json

    result = run_cli("bench", "particles", "--count", "2000", "--no-fluid", "--warm", "40",
                     "--steps", "5", "--json", timeout=300)
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    assert report["renderer"] and report["goal_ratio"] == 5.0
    assert (report["warm_steps"], report["gpu_steps"], report["numpy_steps"]) == (40, 5, 3)
    assert "wall clock around ctx.finish(), 5 steps)" in report["table"]
    # the header names the stepper that ran (auto: compute on llvmpipe)
    assert report["stepper"] in ("feedback", "compute")
    assert f"the GPU step by {report['stepper']} (`particles.stepper`" in report["table"]
    assert "after 40 steps" in report["table"]
    rows = report["rows"]
    assert [r["name"] for r in rows] == ["exact vortex"]
    r = rows[0]
    assert r["count"] == 2000 and r["gpu_ms"] > 0 and r["numpy_ms"] > 0
    assert r["ratio"] == pytest.approx(r["numpy_ms"] / r["gpu_ms"])
    bad = run_cli("bench", "particles", "--set", "particles.count=0")
    assert bad.returncode == 2 and "particles.count" in bad.stderr
    bad = run_cli("bench", "particles", "--steps", "0")
    assert bad.returncode == 2 and "--steps" in bad.stderr and bad.stderr.count("\n") == 1


def test_the_step_parts_add_up_and_follow_the_settings(ctx) -> None:
    """``bench particles``' second table: the fluid's step, the bake and the transform
    feedback of the scene's step; each part 0 where the scene leaves it out."""
    from noisefx.effects.particles.studies.bench import step_parts
    from noisefx.scene.loader import load_scene
    from noisefx.scene.standalone import standalone_build

    s = load_scene("particles").passes["particles"]
    s = dataclasses.replace(s, count=2000)
    got = step_parts(standalone_build(ctx, "particles"), s, (), 1 / 30, steps=4, warm=2)
    assert got["fluid"] > 0 and got["bake"] > 0 and got["transform feedback"] > 0
    assert got["step"] == pytest.approx(got["fluid"] + got["bake"] + got["transform feedback"])
    bare = dataclasses.replace(s, fluid=dataclasses.replace(s.fluid, enabled=False),
                               vortex=dataclasses.replace(s.vortex, grid=(0, 0, 0)))
    none = step_parts(standalone_build(ctx, "particles"), bare, (), 1 / 30, steps=2, warm=1)
    assert none["fluid"] == 0 and none["bake"] == 0 and none["transform feedback"] > 0


def test_the_scaling_fit_recovers_a_line_and_the_pools_keep_their_lifetimes() -> None:
    from noisefx.effects.particles.studies import scaling
    from noisefx.scene.loader import load_scene

    counts = [1000, 2000, 4000, 8000]
    got = scaling.fit(counts, [5.0 + 0.002 * n for n in counts])
    assert got["slope_ms_per_100k"] == pytest.approx(200.0)
    assert got["intercept_ms"] == pytest.approx(5.0)
    assert got["max_rel_residual"] < 1e-9
    bent = scaling.fit(counts, [5.0 + 1e-7 * n * n for n in counts])
    assert bent["max_rel_residual"] > 0.05                       # not a line: it shows
    s = load_scene("particles").passes["particles"]
    small = scaling.scaled(s, s.count // 8)
    assert small.count == s.count // 8
    assert [e.rate * 8 for e in small.emitters] == pytest.approx([e.rate for e in s.emitters])


def test_bench_particles_scaling_prints_the_rows_and_the_line() -> None:
    import json

    result = run_cli("bench", "particles", "--count", "4000", "--scaling", "--json",
                     timeout=600)
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)["scaling"]
    assert [r["count"] for r in data["rows"]] == [500, 1000, 2000, 4000]
    assert all(r["step"] > 0 and r["fluid"] > 0 for r in data["rows"])
    assert set(data["fits"]) == {"step", "transform feedback"}
