"""The reference pass and what ``bench --json`` records so saved timings compare across runs:
the load average before and after and the reference pass's ms; the README's frame-time table
shows each scene's ratio to it."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from noisefx.study.reference_pass import REFERENCE_SIZE, load_average, reference_ms
from tests.scenes import run_cli
from tools import update_docs


def test_the_reference_pass_is_timed_and_leaves_the_context_usable(ctx: Any) -> None:
    first, second = reference_ms(ctx, (64, 36), repeats=2), reference_ms(ctx, (64, 36), repeats=2)
    assert first > 0 and second > 0
    # a later framebuffer (moderngl rebinds the bound one after making it) and a draw still work
    tex = ctx.texture((4, 4), 4)
    fbo = ctx.framebuffer(color_attachments=[tex])
    fbo.use()
    fbo.clear(0.25, 0.5, 0.75, 1.0)
    assert np.frombuffer(fbo.read(components=4), np.uint8)[:4].tolist() == [64, 128, 191, 255]
    assert ctx.error == "GL_NO_ERROR"
    fbo.release(), tex.release()


def test_the_load_average_has_three_figures() -> None:
    load = load_average()
    assert len(load) == 3 and all(v >= 0 for v in load)


def test_bench_json_records_the_load_and_the_reference_pass() -> None:
    result = run_cli("bench", "precision", "--functions", "simplex3", "--json")
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    assert len(data["load_before"]) == 3 and len(data["load_after"]) == 3
    assert data["reference_ms"] > 0 and data["reference_size"] == list(REFERENCE_SIZE)


def scenes_file(folder: Path, reference: float | None) -> Path:
    rows = [{"scene": s, "size": [640, 360], "frame_ms": 25.0, "fps": 40.0}
            for s in update_docs.HEADLINE_SCENES]
    data = {"bench": "scenes", "command": "noisefx bench scenes --json", "date": "2026-12-24",
            "renderer": "llvmpipe", "backend": "egl", "gl_version": "4.5", "cpu_count": 2,
            "table": "|x|", "scenes": rows}
    if reference is not None:
        data.update(reference_ms=10.0, reference_size=[640, 360], load_before=[0.5, 0.4, 0.3],
                    load_after=[0.9, 0.5, 0.3])
    path = folder / f"scenes_{reference}.json"
    path.write_text(json.dumps(data))
    return path


def test_the_frame_time_table_shows_the_ratio_to_the_reference(tmp_path: Path) -> None:
    page = update_docs.ROOT / "README.md"
    text = update_docs.frame_times(page, scenes_file(tmp_path, 10.0))
    assert "| showcase | 640x360 | 25.0 | 40.0 | 2.5 |" in text
    assert "reference pass (10.0 ms)" in text
    old = update_docs.frame_times(page, scenes_file(tmp_path, None))
    assert "| showcase | 640x360 | 25.0 | 40.0 | - |" in old and "predates" in old


def test_the_benchmarks_page_names_the_load_and_the_reference(tmp_path: Path) -> None:
    folder = tmp_path / "bench"
    folder.mkdir()
    scenes_file(folder, 10.0)
    page = update_docs.benchmarks_markdown(folder)
    assert "before 0.50 / 0.40 / 0.30, after 0.90 / 0.50 / 0.30" in page
    assert "640x360) 10.0 ms" in page
