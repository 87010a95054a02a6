"""The sweep harness and ``noisefx report``: Pareto front, atomic CSV/Markdown/PNG, the CLI, and
the noise sweeps' figures (no timing assertions: times are only checked to be positive)."""

from __future__ import annotations

import math
import sys
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from noisefx.analysis import report
from noisefx.analysis.studies import register, unregister
from noisefx.analysis.sweep import check_overrides, get_sweep, pareto_front, run_sweep
from noisefx.atomic import write_bytes_atomic
from noisefx.cli.main import main
from noisefx.schema.kinds import SceneError
from noisefx.schema.override import Override, parse_override
from noisefx.study.harness import Case, Row, Session, Sweep, SweepError
from tests.extras import need_extra
from tests.scenes import run_cli

FAKE = "test-fake-sweep"


def _brute_front(points: list[tuple[float, float]]) -> list[int]:
    """The definition, O(n^2): i is on the front unless some j is <= in both and < in one."""
    ok = [i for i, (t, e) in enumerate(points) if math.isfinite(t) and math.isfinite(e)]
    return [i for i in ok
            if not any(points[j][0] <= points[i][0] and points[j][1] <= points[i][1]
                       and points[j] != points[i] for j in ok)]


def test_pareto_front_by_hand() -> None:
    points = [(1.0, 5.0), (2.0, 3.0), (3.0, 4.0), (2.0, 3.0), (0.5, math.nan), (4.0, 1.0),
              (1.0, 6.0), (5.0, 1.0), (2.0, 3.5)]
    # (3,4) loses to (2,3); (1,6) to (1,5); (5,1) to (4,1); (2,3.5) to (2,3); nan is off;
    # the two equal (2,3) points do not beat each other
    assert pareto_front(points) == [0, 1, 3, 5]
    assert pareto_front([]) == []
    assert pareto_front([(1.0, 0.0)]) == [0]


def test_pareto_front_matches_the_definition_on_random_points() -> None:
    rng = np.random.default_rng(11)
    for _ in range(50):
        n = int(rng.integers(1, 40))
        # few distinct values: ties in time, in error and in both are common
        pts = [(float(t), float(e)) for t, e in rng.integers(0, 6, (n, 2))]
        assert pareto_front(pts) == _brute_front(pts)


def _fake_cases(quick: bool) -> list[Case]:
    return [Case(f"level {k}", {"level": k}) for k in ((1, 2) if quick else (1, 2, 3, 4))]


def _fake_run(session: Session, case: Case) -> list[Row]:
    k = case.settings["level"]
    rows = [Row(case.label, {"level": k, "kind": "ours"}, 0.1 * k, 10.0 ** -k,
                {"points": 100 * k})]
    if k == 1:   # a row without a reference: time only
        rows.append(Row("peer", {"level": k, "kind": "peer"}, 0.25, math.nan, {"points": 100}))
    return rows


@pytest.fixture
def fake() -> Iterator[Sweep]:
    sweep = register(Sweep(name=FAKE, doc="a fake sweep for the tests", cases=_fake_cases,
                           run=_fake_run, time_label="fake seconds", error_label="fake error",
                           columns=("points",), group_by="kind", needs_gl=False))
    yield sweep
    unregister(FAKE)


def _no_matplotlib(monkeypatch: pytest.MonkeyPatch) -> None:
    """Make every ``import matplotlib...`` fail, as when the extra is not installed."""
    for name in [m for m in sys.modules if m == "matplotlib" or m.startswith("matplotlib.")]:
        monkeypatch.setitem(sys.modules, name, None)
    monkeypatch.setitem(sys.modules, "matplotlib", None)


def test_report_files_have_the_columns_and_read_back_exactly(fake: Sweep, tmp_path: Path
                                                             ) -> None:
    need_extra("report")    # the plot
    result = run_sweep(fake, None, "fake renderer", quick=False)
    assert [r.label for r in result.rows] == ["level 1", "peer", "level 2", "level 3", "level 4"]
    paths, notes = report.write_report(result, tmp_path / "out")
    assert notes == []
    assert [p.name for p in paths] == [f"{FAKE}.csv", f"{FAKE}.md", f"{FAKE}.png"]
    rows = report.read_csv(tmp_path / "out" / f"{FAKE}.csv")
    assert list(rows[0]) == ["case", "level", "kind", "seconds", "error", "points", "pareto"]
    for written, row in zip(rows, result.rows, strict=True):
        assert float(written["seconds"]) == row.seconds     # repr: exact round trip
        if math.isnan(row.error):
            assert written["error"] == ""
        else:
            assert float(written["error"]) == row.error
    # fastest first: level 1 (0.1 s, 1e-1) ... each slower level is more accurate: all on it;
    # the peer has no error and is never on the front
    assert [r["pareto"] for r in rows] == ["1", "0", "1", "1", "1"]
    md = (tmp_path / "out" / f"{FAKE}.md").read_text().splitlines()
    assert "fake renderer" in md[0] and result.date in md[0] and "fake error" in md[0]
    assert md[2].startswith("| case | level | kind | seconds | error | points | pareto |")
    assert len([line for line in md if line.startswith("| level")]) == 4
    with Image.open(tmp_path / "out" / f"{FAKE}.png") as img:
        assert img.format == "PNG" and min(img.size) > 100
    assert not list((tmp_path / "out").glob(".*.tmp"))


def test_session_resources_are_released_after_an_error(tmp_path: Path) -> None:
    released = []

    def run(session: Session, case: Case) -> Row:
        session.cached("thing", lambda: "x", released.append)
        if case.label == "b":
            raise KeyboardInterrupt
        return Row(case.label, {}, 1.0, 1.0)

    sweep = Sweep("broken", "raises on b", lambda q: [Case("a"), Case("b")], run,
                  needs_gl=False)
    with pytest.raises(KeyboardInterrupt):
        run_sweep(sweep)
    assert released == ["x"]


def test_undeclared_columns_are_a_sweep_bug() -> None:
    sweep = Sweep("loose", "an undeclared column", lambda q: [Case("a")],
                  lambda s, c: Row("a", {}, 1.0, 1.0, {"mystery": 1}), needs_gl=False)
    with pytest.raises(ValueError, match="mystery"):
        run_sweep(sweep)


def test_interrupted_write_leaves_the_old_file_whole(tmp_path: Path,
                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    target = tmp_path / "x.csv"
    target.write_bytes(b"old, complete\n")

    def half_then_interrupt(self: Path, data: bytes) -> int:
        with self.open("wb") as handle:
            handle.write(data[: len(data) // 2])
        raise KeyboardInterrupt

    monkeypatch.setattr(Path, "write_bytes", half_then_interrupt)
    with pytest.raises(KeyboardInterrupt):
        write_bytes_atomic(target, b"new content " * 100)
    assert target.read_bytes() == b"old, complete\n"
    assert [p.name for p in tmp_path.iterdir()] == ["x.csv"]   # no temporary file left


def test_without_matplotlib_csv_and_markdown_are_written_with_one_note(
        fake: Sweep, tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str]) -> None:
    _no_matplotlib(monkeypatch)
    out = tmp_path / "r"
    assert main(["report", FAKE, "--quick", "--out", str(out)]) == 0
    err = capsys.readouterr().err
    assert sorted(p.name for p in out.iterdir()) == [f"{FAKE}.csv", f"{FAKE}.md"]
    notes = [line for line in err.splitlines() if line.startswith("noisefx report:")]
    assert notes == [f"noisefx report: {report.NO_MATPLOTLIB}"]
    assert "Traceback" not in err


def test_overrides_are_checked() -> None:
    """A sweep takes the user's overrides only when it says so; the strings are read at the
    command line (``parse_override``: a malformed one is a one-line SceneError there)."""
    scene_based = Sweep("scened", "takes sets", lambda q: [], lambda s, c: [], takes_sets=True)
    given = [parse_override("render.size=64"), parse_override("sky.exposure = 2")]
    assert check_overrides(scene_based, given) == (Override(("render", "size"), 64),
                                                   Override(("sky", "exposure"), 2))
    for bad in ("render=64", "render.size", ".size=1", "render.=1"):
        with pytest.raises(SceneError, match=r"section\.key=value"):
            parse_override(bad)
    plain = Sweep("plain", "takes none", lambda q: [], lambda s, c: [])
    with pytest.raises(SweepError, match=r"takes no --set overrides .*'render\.size=64'"):
        check_overrides(plain, given)


def test_unknown_sweep_suggests_a_name() -> None:
    with pytest.raises(SweepError, match="did you mean 'noise-speed'"):
        get_sweep("noise-sped")


@pytest.mark.parametrize("args, needle", [
    (["report", "nosie-speed"], "did you mean 'noise-speed'"),
    (["report", "noise-precision", "--set", "render.size=64"], "takes no --set"),
    (["report"], "--list"),
])
def test_report_bad_inputs_exit_2_with_one_line(args: list[str], needle: str, tmp_path: Path,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "never"
    assert main([*args, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and needle in err, err
    assert not out.exists()


def test_report_list_names_the_sweeps() -> None:
    result = run_cli("report", "--list")
    assert result.returncode == 0, result.stderr
    names = [line.split()[0] for line in result.stdout.splitlines()]
    assert {"noise-precision", "noise-speed"} <= set(names)
    assert all(len(line.split(None, 1)) == 2 for line in result.stdout.splitlines())  # + doc


def test_noise_precision_quick_matches_bench_precision(tmp_path: Path, sampler: object) -> None:
    from noisefx.analysis.precision import measure
    from noisefx.analysis.sweeps_noise import PRECISION_QUICK as Q

    need_extra("report")    # the plot

    result = run_cli("report", "noise-precision", "--quick", "--out", str(tmp_path))
    assert result.returncode == 0, result.stderr
    for ext in ("csv", "md", "png"):
        assert (tmp_path / f"noise-precision.{ext}").stat().st_size > 0
    rows = report.read_csv(tmp_path / "noise-precision.csv")
    # what `noisefx bench precision` computes: measure() with its default seed and stream
    expected = measure(sampler, Q["functions"], Q["hashes"], Q["magnitudes"], Q["points"])
    assert len(rows) == 2 * len(expected)
    got = {(r["function"], int(r["hash"]), float(r["magnitude"]), r["path"]): float(r["error"])
           for r in rows}
    for e in expected:
        # the same points on the same renderer give the same float32 results
        assert got[(e.name, e.hash, e.magnitude, "naive")] == pytest.approx(e.naive, rel=1e-12)
        assert got[(e.name, e.hash, e.magnitude, "far-origin")] == pytest.approx(e.safe,
                                                                                 rel=1e-12)
    assert all(float(r["seconds"]) > 0 for r in rows)


def test_noise_speed_quick_has_the_target_row(tmp_path: Path, sampler: object) -> None:
    from noisefx.analysis.sweeps_noise import TARGET_POINTS, default_hash

    need_extra("bench")     # the peer rows
    result = run_cli("report", "noise-speed", "--quick", "--out", str(tmp_path), timeout=300)
    assert result.returncode == 0, result.stderr
    rows = report.read_csv(tmp_path / "noise-speed.csv")
    (target,) = [r for r in rows if r["path"] == "target"]
    assert int(target["points"]) == TARGET_POINTS == 4 * 2**20
    assert int(target["hash"]) == default_hash(sampler)
    assert target["peer"] == "OpenSimplex2 3D"
    assert float(target["vs_peer"]) == pytest.approx(
        float(target["peer_total_s"]) / float(target["total_s"]), rel=1e-9)
    # GPU simplex3 against its float64 twin: float32 arithmetic, ~1e-6 (2e-5: the README's bound)
    assert float(target["error"]) <= 2e-5
    (peer,) = [r for r in rows if r["path"] == "target-peer"]
    assert peer["error"] == "" and float(peer["total_s"]) == pytest.approx(
        float(target["peer_total_s"]), rel=1e-9)
    paths = {r["path"] for r in rows}
    assert {"gpu-grid", "gpu-points", "end-to-end", "peer-grid", "peer-points"} <= paths
    assert all(float(r["error"]) <= 2e-5 for r in rows if r["error"])


def test_noise_speed_target_measured_here_without_the_bench_function(
        ctx: object, monkeypatch: pytest.MonkeyPatch) -> None:
    """The sweep's own target measurement (used while bench_noise has no end_to_end_target)."""
    from noisefx.analysis import bench_noise, sweeps_noise

    need_extra("bench")     # the peer row
    monkeypatch.delattr(bench_noise, "end_to_end_target", raising=False)
    session = Session(ctx, "test", quick=True)
    try:
        target, peer = sweeps_noise._run_target(session, Case("target", {"path": "target"}))
        h = sweeps_noise.default_hash(sweeps_noise._sampler(session))
    finally:
        session.close()
    assert target.extra["measured_by"] == "sweeps_noise"
    assert target.settings == {"function": "simplex3", "hash": h, "path": "target"}
    assert target.extra["points"] == peer.extra["points"] == 4 * 2**20
    assert target.error <= 2e-5 and math.isnan(peer.error)
    assert target.extra["vs_peer"] == pytest.approx(peer.seconds / target.seconds, rel=1e-9)


def _goal_run(session: Session, case: Case) -> list[Row]:
    return [Row("fast", {"kind": "ours"}, 0.1, 0.5), Row("exact", {"kind": "ours"}, 1.0, 0.01),
            Row("GOAL speed", {"kind": "goal"}, math.nan, math.nan,
                {"goal": "twice as fast", "met": True}),
            Row("GOAL error", {"kind": "goal"}, math.nan, math.nan,
                {"goal": "error <= 1e-3", "met": False})]


def test_the_terminal_gets_a_summary_and_the_table_stays_in_the_file(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    register(Sweep(name=FAKE, doc="a fake sweep with goals", cases=lambda q: [Case("all")],
                   run=_goal_run, columns=("goal", "met"), group_by="kind", needs_gl=False))
    try:
        assert main(["report", FAKE, "--quick", "--out", str(tmp_path)]) == 0
    finally:
        unregister(FAKE)
    said = capsys.readouterr()
    assert said.out == ""                    # no Markdown table: the summary is on stderr
    err = said.err.splitlines()
    assert not [line for line in err if line.startswith("|")], err
    start = next(k for k, line in enumerate(err) if line.startswith(f"{FAKE} --quick: "))
    summary = err[start:]                    # after the progress lines
    assert summary[0].startswith(f"{FAKE} --quick: 4 rows, 2 on the Pareto front"), summary
    assert summary[1] == "goals: 1 of 2 met (not met: GOAL error)"
    written = [str(tmp_path / f"{FAKE}.{ext}") for ext in ("csv", "md")]
    assert len(summary) == 3 and summary[2].startswith(f"wrote {', '.join(written)}"), summary
    md = (tmp_path / f"{FAKE}.md").read_text()
    assert "| GOAL error |" in md and "twice as fast" in md
