"""`noisefx noise` and `noisefx bench`: files, bad inputs, the benchmark's report."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from noisefx.cli.main import main
from tests.extras import need_extra
from tests.scenes import read_png, run_cli


def test_noise_writes_8_and_16_bit_pngs(tmp_path: Path) -> None:
    eight = run_cli("noise", "simplex3", "--size", "64x32", "--out", str(tmp_path / "a.png"))
    assert eight.returncode == 0, eight.stderr
    assert read_png(tmp_path / "a.png").shape == (32, 64, 3)
    sixteen = run_cli("noise", "fbm3", "--octaves", "6.5", "--bits", "16", "--size", "32x32",
                      "--out", str(tmp_path / "sub/b.png"))
    assert sixteen.returncode == 0, sixteen.stderr
    from PIL import Image

    with Image.open(tmp_path / "sub/b.png") as img:
        values = np.asarray(img)
        assert img.mode.startswith("I") and values.max() > 255  # really 16 bits


@pytest.mark.parametrize("args, needle", [
    (["noise", "simplex5"], "invalid choice"),
    (["noise", "simplex3", "--tile"], "periodic"),
    (["noise", "curl3", "--bits", "16"], "grayscale"),
    (["noise", "fbm3", "--octaves", "17"], "octaves"),
    (["noise", "fbm3", "--weights", "1,x"], "weights"),
    (["noise", "simplex3", "--octaves", "3"], "does not apply to simplex3"),
    (["noise", "perlin3_improved", "--lacunarity", "2"], "apply to perlin3_improved (only to fbm"),
    (["noise", "simplex3", "--scale", "0"], "--scale"),
    (["noise", "simplex3", "--size", "0x4"], "--size"),
    (["bench", "noise", "--functions", "nope"], "unknown function"),
    (["bench", "precision", "--hashes", "3"], "pcg"),
])
@pytest.mark.gl41
def test_noise_bad_inputs_exit_2(args: list[str], needle: str, tmp_path: Path,
                                 capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "x.png"
    full = [*args, "--out", str(out)] if args[0] == "noise" else args
    try:
        code = main(full)
    except SystemExit as exc:
        code = exc.code
    err = capsys.readouterr().err
    assert code == 2, err
    assert err.count("\n") == 1, err
    assert needle in err
    assert not out.exists()


def test_noise_out_must_be_png(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["noise", "simplex2", "--out", str(tmp_path / "x.jpg")]) == 2
    assert ".png" in capsys.readouterr().err


def test_bench_noise_json_reports_rates_and_peer() -> None:
    need_extra("bench")     # the peer's rates
    result = run_cli("bench", "noise", "--functions", "simplex3", "--hashes", "3",
                     "--grid", "128x64", "--repeats", "1", "--json")
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    assert "llvmpipe" in report["renderer"] or report["renderer"]
    (row,) = report["rows"]
    assert row["name"] == "simplex3" and row["hash"] == 3
    for key in ("gpu_grid", "gpu_points", "gpu_end_to_end", "twin", "peer_rate",
                "peer_random_rate"):
        assert row[key] > 0, key
    assert row["peer"] == "OpenSimplex2 3D"
    assert row["ratio_gpu_grid_to_peer"] == pytest.approx(row["gpu_grid"] / row["peer_rate"])
    assert row["ratio_gpu_points_to_peer"] == pytest.approx(
        row["gpu_points"] / row["peer_random_rate"])
    assert row["ratio_gpu_end_to_end_to_peer"] == pytest.approx(
        row["gpu_end_to_end"] / row["peer_random_rate"])


def test_bench_precision_far_origin_beats_naive() -> None:
    result = run_cli("bench", "precision", "--functions", "simplex3", "--json")
    assert result.returncode == 0, result.stderr
    rows = json.loads(result.stdout)["rows"]
    assert [r["magnitude"] for r in rows] == [1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9]
    assert all(r["safe"] <= 1e-4 for r in rows)
    assert all(r["naive"] > 1e-2 for r in rows if r["magnitude"] >= 1e5)


def test_bench_noise_table_has_the_end_to_end_columns() -> None:
    from noisefx.analysis.bench_noise import BenchReport, BenchRow, table

    rows = [BenchRow("simplex3", 3, 3e8, 2e8, 2.5, 3e6, "OpenSimplex2 3D", 4e7, 2e7, 1e8),
            BenchRow("curl3", 3, 8e7, 7e7, 3.0, 1e6, "", float("nan"), float("nan"), 5e7)]
    text = table(BenchReport("test renderer", (64, 32), rows)).splitlines()
    head = [c.strip() for c in text[2].strip("|").split("|")]
    first = dict(zip(head, [c.strip() for c in text[4].strip("|").split("|")], strict=True))
    assert first["GPU end-to-end"] == "100.0" and first["end-to-end ratio"] == "5.0x"
    second = dict(zip(head, [c.strip() for c in text[5].strip("|").split("|")], strict=True))
    assert second["GPU end-to-end"] == "50.0" and second["end-to-end ratio"] == "-"


def test_end_to_end_target_reports_the_issue_numbers(ctx, monkeypatch) -> None:
    """The target measurement's keys and consistency (a smaller point count; no timing claims)."""
    need_extra("bench")     # the peer's rate
    from noisefx.analysis import bench_noise

    monkeypatch.setattr(bench_noise, "TARGET_POINTS", 3 * 2048 + 11)
    result = bench_noise.end_to_end_target(ctx, repeats=1)
    assert result["function"] == "simplex3" and result["points"] == 3 * 2048 + 11
    from noisefx.noise.params import DEFAULT_HASH

    assert result["hash"] == DEFAULT_HASH and result["renderer"] == ctx.info["GL_RENDERER"]
    for key in ("gpu_pass", "transfer_ms_per_m", "end_to_end", "end_to_end_float32",
                "peer_rate"):
        assert result[key] > 0, key
    assert result["ratio"] == pytest.approx(result["end_to_end"] / result["peer_rate"])
    assert result["target_ratio"] == 4.0
    assert result["met"] == (result["ratio"] >= 4.0)
