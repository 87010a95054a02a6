"""``noisefx report all`` and ``noisefx report extremes``, on throw-away sweeps and cases (the
real ones take minutes: CI runs ``report all --quick``): the page and its header, the links to
every sweep's files, a sweep that raises, the extreme-case table (holds, fails, raises, left
out by --quick), one progress bar across the sweeps, the Pareto front per group, and the
command line's checks. No timing assertions: times are only checked to be written."""

from __future__ import annotations

import io
import math
import re
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from noisefx.analysis import extremes as extreme_cases
from noisefx.analysis import report_all
from noisefx.analysis.report import read_csv
from noisefx.analysis.studies import register, sweeps, unregister
from noisefx.analysis.sweep import Progress, pareto_front, pareto_fronts, run_sweep
from noisefx.cli.main import main
from noisefx.gl.rawgl import RawGL
from noisefx.progress import Display
from noisefx.schema.override import Override
from noisefx.study.extreme import ExtremeCase, Measured
from noisefx.study.harness import Case, Row, Session, Sweep
from tests.extras import need_extra

FAKE, BROKEN = "test-all-fake", "test-all-broken"


def _cases(quick: bool) -> list[Case]:
    return [Case(f"{f} level {k}", {"function": f, "level": k})
            for f in ("cheap", "dear") for k in ((1, 2) if quick else (1, 2, 3))]


def _run(session: Session, case: Case) -> Row:
    """"dear" is 10x slower and 10x more accurate than "cheap" at each level: one front across
    both keeps only cheap's fastest rows and dear's most accurate ones."""
    f, k = case.settings["function"], case.settings["level"]
    scale = 10.0 if f == "dear" else 1.0
    return Row(case.label, case.settings, 0.1 * k * scale, 10.0 ** -k / scale)


def _scened(session: Session, case: Case) -> Row:
    """Hosts one small scene, so the page can say what it rendered at."""
    with session.host(session.scene("sky", [Override.at("render.size", [48, 27])])) as host:
        host.frame(0)
    return Row(case.label, {}, 0.01, 0.5)


def _broken(session: Session, case: Case) -> Row:
    raise RuntimeError("this sweep is broken on purpose")


@pytest.fixture
def fake() -> Iterator[dict[str, Sweep]]:
    table = {
        FAKE: register(Sweep(FAKE, "a fake sweep with a front per function", _cases, _run,
                             front_by="function", needs_gl=False)),
        "test-all-scened": register(Sweep("test-all-scened", "hosts the sky at 48x27",
                                          lambda q: [Case("one")], _scened)),
        BROKEN: register(Sweep(BROKEN, "raises", lambda q: [Case("x")], _broken,
                               needs_gl=False)),
    }
    yield table
    for name in table:
        unregister(name)


def _measure(value: float) -> Any:
    def run(session: Session) -> Measured:
        if math.isnan(value):
            raise ValueError("no measurement")
        return Measured({"x": value}, f"x = {value:g}")
    return run


CASES = {"fx": (ExtremeCase("holds", "x below 1", _measure(0.5), {"x < 1": lambda v: v["x"] < 1}),
                ExtremeCase("fails", "x below 1", _measure(2.0), {"x < 1": lambda v: v["x"] < 1}),
                ExtremeCase("raises", "anything", _measure(math.nan), {}),
                ExtremeCase("slow", "x below 1", _measure(0.1),
                            {"x < 1": lambda v: v["x"] < 1}, quick=False))}


def _machine() -> report_all.Machine:
    return report_all.Machine("fake: renderer", "4.5 fake", 2,
                              "noisefx report all --quick --out x")


def test_pareto_fronts_are_the_front_of_each_group() -> None:
    rng = np.random.default_rng(5)
    for _ in range(30):
        n = int(rng.integers(1, 30))
        pts = [(float(t), float(e)) for t, e in rng.integers(0, 6, (n, 2))]
        groups = [int(g) for g in rng.integers(0, 3, n)]
        want = sorted(i for g in set(groups) for i in
                      [[j for j in range(n) if groups[j] == g][k] for k in
                       pareto_front([pts[j] for j in range(n) if groups[j] == g])])
        assert pareto_fronts(pts, groups) == want
    assert pareto_fronts([], []) == []


def test_a_front_per_function_keeps_each_function_s_choice(fake: dict[str, Sweep]) -> None:
    result = run_sweep(fake[FAKE], quick=False)
    front = {result.rows[i].label for i in result.front}
    assert front == {r.label for r in result.rows}     # within each function, all on it
    one = pareto_front([(r.seconds, r.error) for r in result.rows])
    assert len(one) < len(front)                       # one front across both hides some


def test_the_noise_precision_sweep_has_a_front_per_function() -> None:
    assert sweeps()["noise-precision"].front_by == "function"


def test_report_all_writes_every_sweep_and_a_page_linking_them(fake: dict[str, Sweep], ctx: Any,
                                                               tmp_path: Path) -> None:
    need_extra("report")    # each sweep's plot
    out = tmp_path / "report"
    text = io.StringIO()
    every_case = Display(text, live=False, every=0.0)       # a line per case
    result = report_all.run_all(ctx, _machine(), out, quick=True, progress=Progress(every_case),
                                sweeps=fake, extreme_table=CASES)
    names = sorted(p.name for p in out.iterdir())
    assert names == sorted([f"{FAKE}.csv", f"{FAKE}.md", f"{FAKE}.png", "test-all-scened.csv",
                            "test-all-scened.md", "test-all-scened.png", "extremes.csv",
                            "extremes.md", "report.md"])
    page = (out / "report.md").read_text()
    for needle in ("| command | `noisefx report all --quick --out x` |",
                   "| renderer | fake: renderer |", "| GL version | 4.5 fake |",
                   "| CPU cores | 2; load average", "| resolution | 48x27 (test-all-scened)",
                   f"[CSV]({FAKE}.csv) · [table]({FAKE}.md) · [plot]({FAKE}.png)",
                   f"![{FAKE}: error against time]({FAKE}.png)", "(one front per function)",
                   f"| {BROKEN} | raises | - | - | - |",
                   "**error**: RuntimeError: this sweep is broken on purpose",
                   "| fx | holds | x below 1 | x = 0.5 | yes |",
                   "| fx | fails | x below 1 | x = 2 | **no**: x < 1 |",
                   "| fx | raises | anything | error: ValueError: no measurement",
                   "| fx | slow | x below 1 | not run (--quick) | - | - |",
                   "3 cases run, 1 hold, 2 do not, 1 left out by --quick"):
        assert needle in page, needle
    assert re.search(r"\| date \| \d{4}-\d\d-\d\d \d\d:\d\d to \d{4}-\d\d-\d\d \d\d:\d\d", page)
    assert len(result.problems) == 3
    assert page.count("\n- ") == 3                          # the problems listed
    rows = read_csv(out / f"{FAKE}.csv")
    assert len(rows) == 4 and all(r["pareto"] == "1" for r in rows)
    x = read_csv(out / "extremes.csv")
    assert [(r["case"], r["holds"]) for r in x] == [("holds", "1"), ("fails", "0"),
                                                    ("raises", "0"), ("slow", "")]
    assert x[0]["value"] == '{"x": 0.5}' and x[1]["failed"] == "x < 1"
    bar = text.getvalue()
    assert f"sweep 1/4 {FAKE}: 1/4 cheap level 1" in bar
    assert "sweep 4/4 extremes: 1/4 fx: holds" in bar
    for target in re.findall(r"\]\(([^)#]+)\)", page):       # every link resolves
        assert (out / target).is_file(), target


def test_a_full_run_runs_the_cases_left_out_by_quick(ctx: Any) -> None:
    found = extreme_cases.run_extremes(ctx, "fake", quick=False, table=CASES)
    assert [r.holds for r in found.rows] == [True, False, False, True]


def test_a_gl_error_left_behind_fails_its_case(ctx: Any) -> None:
    def leave_an_error(session: Session) -> Measured:
        raw = RawGL.of(session.ctx)
        assert raw is not None
        raw._bind_tex(0x1234, 0)                  # not a texture target: GL_INVALID_ENUM
        return Measured({}, "bound a texture to no target")

    found = extreme_cases.run_extremes(
        ctx, "fake", table={"fx": (ExtremeCase("gl error", "none", leave_an_error),)})
    assert found.rows[0].failures == ("no GL error left behind",)
    assert ctx.error == "GL_NO_ERROR"


@pytest.mark.parametrize("name", ["all", "extremes"])
def test_report_all_and_extremes_take_no_sets(name: str, tmp_path: Path,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "never"
    assert main(["report", name, "--set", "render.size=64", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "takes no --set" in err
    assert not out.exists()


def test_the_command_line_runs_both_and_exits_1_on_a_failed_case(
        fake: dict[str, Sweep], tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str]) -> None:
    """In process, with the registry's sweeps and cases replaced by the fake ones."""
    held = {"fx": CASES["fx"][:1]}
    monkeypatch.setattr(report_all, "registered_sweeps", lambda: {FAKE: fake[FAKE]})
    monkeypatch.setattr(extreme_cases, "extremes", lambda: held)
    out = tmp_path / "r"
    assert main(["report", "all", "--quick", "--out", str(out)]) == 0
    said = capsys.readouterr().err    # one line per sweep, the extremes, the page written
    assert f"\n{FAKE}: 4 rows, no goals stated\n" in said and "|" not in said
    assert said.splitlines()[-1].startswith(f"wrote {out / 'report.md'}")
    page = (out / "report.md").read_text()
    assert f"| command | `noisefx report all --quick --out {out}` |" in page
    assert "| fx | holds |" in page and "1 cases run, 1 hold, 0 do not" in page
    assert main(["report", "extremes", "--out", str(tmp_path / "x")]) == 0
    said = capsys.readouterr().err    # the terminal: a summary; the table: in extremes.md
    assert "extremes: 1 cases run, 1 hold, 0 do not" in said and "|" not in said
    assert "| fx | holds | x below 1 | x = 0.5 | yes |" in (tmp_path / "x" / "extremes.md"
                                                          ).read_text()
    monkeypatch.setattr(extreme_cases, "extremes", lambda: CASES)
    assert main(["report", "extremes", "--quick", "--out", str(tmp_path / "y")]) == 1
    err = capsys.readouterr().err
    assert "noisefx report: fx: fails: x < 1" in err
    assert "noisefx report: fx: raises: ValueError: no measurement" in err


def test_no_sweep_may_be_called_all() -> None:
    register(Sweep("all", "shadowed by report all", lambda q: [], lambda s, c: []))
    try:
        with pytest.raises(ValueError, match="may not be called 'all'"):
            sweeps()
    finally:
        unregister("all")
