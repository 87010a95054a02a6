"""``tools/gpu-bench`` and ``tools/gpu_bench.py``: the plan (the real run and the dry run write
the same files; the real one measures what a user on a GPU asks first), the check that says
whether a folder is complete, the summary and the time budget. The dry run itself runs in CI
(``.ci/run``: ``tools/gpu-bench --dry-run`` then ``check``), not here: it takes a minute."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import pytest

from tests.scenes import ROOT
from tools import gpu_bench as gb

RENDERER = "test renderer"


def fake_folder(out: Path, plan: gb.Plan = gb.DRY) -> Path:
    """A folder as a clean run of ``plan`` writes it, with made-up numbers."""
    out.mkdir(parents=True, exist_ok=True)

    def write(name: str, data: object) -> None:
        (out / name).write_text(json.dumps(data))

    write("info.json", {"renderer": RENDERER, "gl_version": "4.6 test",
                        "passes": {"sky": "yes", "particles": "yes"}})
    hashes = (3,) if plan is gb.DRY else (1, 2, 3)
    write("bench_noise.json", {"renderer": RENDERER, "grid": [64, 32], "rows": [
        {"name": n, "hash": h, "gpu_grid": 2e7, "gpu_points": 1e7, "gpu_end_to_end": 5e6}
        for n in ("simplex3", "fbm3") for h in hashes]})
    for i, size in enumerate(plan.sizes):
        write(gb.size_file(i), {"renderer": RENDERER, "scenes": [
            {"scene": s, "size": list(size), "frames": plan.frames, "frame_ms": 3.5}
            for s in gb.bundled_scenes()]})
    stepping = {"warm_steps": plan.warm, "gpu_steps": plan.steps}
    write("bench_particles.json", {"renderer": RENDERER, **stepping, "rows": [
        {"name": "exact vortex", "count": plan.particles, "gpu_ms": 1.0, "numpy_ms": 20.0,
         "ratio": 20.0}]})
    write("bench_particles_scaling.json", {"renderer": RENDERER, **stepping, "scaling": {
        "rows": [{"count": round(plan.scaling * f), "fluid": 1.0, "bake": 0.5, "step": 2.0,
                  "transform feedback": 0.5} for f in gb.SCALING]}})
    (out / "report").mkdir(exist_ok=True)
    (out / "report" / "report.md").write_text("# report\n")
    meta = {"plan": plan.name, "budget_s": 480, "python": "python3", "commit": "abc",
            "cpus": 2, "date": "2026-01-01T00:00:00Z",
            "steps": [{"name": s.name, "file": s.file, "command": "noisefx " + " ".join(s.args),
                       "exit": 0, "seconds": 1.0, "note": ""} for s in gb.steps(plan, out)]}
    write("results.json", meta)
    (out / "summary.md").write_text(gb.summary(out, meta))
    return out


def edit(path: Path, change) -> None:
    data = json.loads(path.read_text())
    change(data)
    path.write_text(json.dumps(data))


def test_the_real_run_measures_what_a_gpu_user_asks_first_and_the_dry_run_the_same_files(
        tmp_path: Path) -> None:
    real, dry = gb.steps(gb.REAL, tmp_path), gb.steps(gb.DRY, tmp_path)
    assert [(s.name, s.file) for s in real] == [(s.name, s.file) for s in dry]
    commands = [" ".join(s.args) for s in real]
    scenes = " ".join(gb.bundled_scenes())
    assert any(f"bench scenes {scenes} " in c and "--size 1280x720" in c for c in commands)
    assert any(f"bench scenes {scenes} " in c and "--size 1920x1080" in c for c in commands)
    assert "bench particles --count 4000000 --scaling --json" in commands   # 0.5, 1, 2, 4 M
    assert "bench particles --count 1000000 --json" in commands
    assert "bench noise --json" in commands and "info --json" in commands
    assert f"report all --quick --out {tmp_path / 'report'}" in commands
    assert [round(gb.REAL.scaling * f) for f in gb.SCALING] == [500_000, 1_000_000,
                                                                 2_000_000, 4_000_000]
    assert sum(s.timeout for s in real) > gb.DEFAULT_BUDGET_S       # the budget bounds them


def test_a_complete_folder_passes_the_check_and_its_summary_has_the_figures(
        tmp_path: Path) -> None:
    out = fake_folder(tmp_path / "run")
    assert gb.check(out, gb.DRY) == []
    text = (out / "summary.md").read_text()
    assert f"Renderer: {RENDERER};" in text
    assert "| scene | 128x72 ms | 192x108 ms |" in text and "| sky | 3.50 | 3.50 |" in text
    assert "| simplex3 | 20.0 M (10.0 M) |" in text
    assert "| 4,000 | 2.00 | 0.50 | 1.00 | 0.50 |" in text
    assert gb.main(["check", str(out), "--dry-run"]) == 0
    assert gb.check(fake_folder(tmp_path / "real", gb.REAL), gb.REAL) == []


@pytest.mark.parametrize(("change", "needle"), [
    (lambda out: edit(out / "bench_scenes_1080p.json",
                      lambda d: d["scenes"].pop(0)), "bench_scenes_1080p.json: no frame ms for"),
    (lambda out: edit(out / "results.json",
                      lambda d: d["steps"][-1].update(exit=1)), "report: exit 1"),
    (lambda out: edit(out / "results.json",
                      lambda d: d["steps"][2].update(exit=124, note="timed out after 1 s")),
     "scenes_720p: exit 124 timed out after 1 s"),
    (lambda out: edit(out / "bench_noise.json",
                      lambda d: d["rows"][0].update(gpu_grid=0)),
     "bench_noise.json: no samples/s for simplex3 hash 3"),
    (lambda out: edit(out / "bench_particles.json", lambda d: d.update(renderer="other")),
     "bench_particles.json: renderer 'other'"),
    (lambda out: edit(out / "bench_particles_scaling.json",
                      lambda d: d["scaling"]["rows"].pop()),
     "bench_particles_scaling.json: pools [500, 1000, 2000], planned"),
    (lambda out: (out / "report" / "report.md").unlink(), "report/report.md: missing"),
    (lambda out: (out / "info.json").write_text("{"), "info.json: missing or not JSON"),
])
def test_an_incomplete_folder_is_named_line_by_line(tmp_path: Path, change, needle: str) -> None:
    out = fake_folder(tmp_path / "run")
    change(out)
    problems = gb.check(out, gb.DRY)
    assert any(line.startswith(needle) for line in problems), problems
    assert gb.main(["check", str(out), "--dry-run"]) == 1


def test_a_spent_budget_runs_nothing_more_and_says_so(tmp_path: Path) -> None:
    out = tmp_path / "run"
    assert gb.run(out, gb.DRY, budget=1.0, python="/nonexistent/python") == 1
    meta = json.loads((out / "results.json").read_text())
    assert [r["exit"] for r in meta["steps"]] == [None] * len(gb.steps(gb.DRY, out))
    assert all(r["note"] == "not run: the budget is spent" for r in meta["steps"])
    assert "| info | `noisefx info --json` | - (not run: the budget is spent) |" in \
        (out / "summary.md").read_text()
    assert "info: not run: the budget is spent" in gb.check(out, gb.DRY)


@pytest.mark.parametrize("args", [["--bogus"], ["--dry-run", "--bogus"]])
def test_bad_arguments_are_one_line_and_exit_2(tmp_path: Path, args: list[str]) -> None:
    result = subprocess.run([str(ROOT / "tools" / "gpu-bench"), *args], capture_output=True,
                            text=True, timeout=30, cwd=tmp_path)
    assert result.returncode == 2, result.stderr
    assert result.stderr.count("\n") == 1 and "unknown option --bogus" in result.stderr
    with pytest.raises(SystemExit) as info:
        gb.main(["run", str(tmp_path / "x"), "--budget", "soon"])
    assert info.value.code == 2
    assert gb.main(["run", str(tmp_path / "x"), "--budget", "0"]) == 2
