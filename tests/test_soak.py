"""Soak and memory: every bundled scene stays flat over a short soak, the verdict catches a
leak of GL objects or of memory, the snapshot memory cap holds over long seeks with frames that
equal a fresh render, and ``noisefx soak`` reports bad input in one line (exit 2).

The soaks here are short (60 frames at 64x36, a warm-up of 12: the first 20 %), so the particle
scenes run with a twentieth of their pool: a pool fills in ``count / rate`` seconds (4-5 s in
the bundled scenes) and while it fills llvmpipe holds more memory for the particles drawn,
which a 2 s run cannot outgrow. Measured at 64x36 with the full pools, ``particles_million``
rose 75 MiB above its warm-up's peak in 60 frames (the others stayed within 1 MiB, at twice
the time). A twentieth fills in 0.2-0.25 s, inside the warm-up; the emitters, fluid, vortex
and rendering are the scene's. The full pools are soaked by ``.ci/run`` (300 frames, the
default 6 s warm-up; docs/soak.md).
"""

from __future__ import annotations

import json
import random
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from noisefx.capture.soak import (
    RSS_TOLERANCE,
    SoakResult,
    SoakSample,
    Verdict,
    check_plan,
    judge,
    sample_frames,
    soak_host,
    warmup_frames,
)
from noisefx.scene.host import SceneHost
from noisefx.scene.loader import bundled_scenes, load_scene
from noisefx.scene.overrides import apply_sets, with_overrides
from tests.frames import hosted
from tests.scenes import main_exit, run_cli

SIZE = (64, 36)
FRAMES, EVERY, WARMUP = 60, 10, 12
POOL_SHARE = 20                     # the particle scenes' pools are cut to 1/20 (see above)
TINY = Path(__file__).parent / "scenes" / "particles_tiny.toml"
MIB = 2**20


def _soaked(name: str) -> Any:
    config = with_overrides(load_scene(name), size=SIZE)
    particles = config.passes.get("particles")
    if particles is not None:
        config = apply_sets(config, [f"particles.count={particles.count // POOL_SHARE}"])
    return config


@pytest.mark.parametrize("name", bundled_scenes())
def test_every_bundled_scene_stays_flat_over_a_short_soak(ctx: Any, name: str) -> None:
    """60 frames: after the warm-up the same GL objects and bytes, resident memory within
    8 MiB of the warm-up's peak, no GL error; the particles count no NaN respawn."""
    config = _soaked(name)
    with hosted(ctx, config) as host:
        result = soak_host(host, FRAMES, EVERY, warmup=WARMUP)
    print(name, result.verdict.reason)
    assert result.verdict.flat, result.verdict.reason
    assert [s.frame for s in result.samples] == [9, 11, 19, 29, 39, 49, 59]
    assert len({(s.objects, s.object_bytes) for s in result.samples[1:]}) == 1
    assert all(s.gl_errors == 0 for s in result.samples)
    if "particles" in config.passes:
        assert result.samples[-1].nan_respawns == 0
    else:
        assert result.samples[-1].nan_respawns is None


def test_a_pass_that_makes_an_object_every_frame_is_not_flat(ctx: Any) -> None:
    """One 4 KiB buffer a frame through the host's resources: the object count changes after
    the warm-up, and the verdict says when."""
    with hosted(ctx, with_overrides(load_scene("sky"), size=SIZE)) as host:
        _, sky, _ = host.passes[0]
        draw = sky.render

        def leaky(frame: Any) -> None:
            host.res.buffer("leak", reserve=4096)
            draw(frame)

        sky.render = leaky
        result = soak_host(host, 20, 5, warmup=4)
    assert not result.verdict.flat
    assert result.verdict.reason.startswith("GL objects changed after the warm-up")
    assert "at frame 3 ->" in result.verdict.reason and "\n" not in result.verdict.reason
    assert result.verdict.object_change == 19 - 3 and result.verdict.byte_change == 16 * 4096


def test_memory_that_grows_every_frame_is_not_flat(ctx: Any) -> None:
    """1 MiB of Python memory kept per frame (touched, so resident): more than 8 MiB over the
    frames after the warm-up, with the GL objects unchanged."""
    kept: list[bytearray] = []
    with hosted(ctx, with_overrides(load_scene("sky"), size=SIZE)) as host:
        _, sky, _ = host.passes[0]
        draw = sky.render

        def hoarding(frame: Any) -> None:
            kept.append(bytearray(b"\x01" * MIB))
            draw(frame)

        sky.render = hoarding
        result = soak_host(host, 30, 5, warmup=5)
    kept.clear()
    assert not result.verdict.flat
    assert result.verdict.reason.startswith("resident memory peaked")
    assert result.verdict.rss_growth > RSS_TOLERANCE and result.verdict.object_change == 0


def _sample(frame: int, rss: int = 100 * MIB, objects: int = 9, nbytes: int = 1000) -> SoakSample:
    return SoakSample(frame, rss, objects, nbytes, 0, None, 0, 0)


def test_the_verdict_judges_the_high_water_mark_after_the_warm_up() -> None:
    """Growth inside the warm-up is not judged; after it the resident memory may rise 8 MiB
    above the warm-up's highest sample, not 8 MiB + 1 byte; a drop is no growth; a GL error
    anywhere fails first."""
    warm = [_sample(4, 50 * MIB, objects=3), _sample(9)]
    assert judge([*warm, _sample(14, 100 * MIB + RSS_TOLERANCE)], 10).flat
    assert judge([*warm, _sample(14, 60 * MIB)], 10).flat
    over = judge([*warm, _sample(14, 100 * MIB + RSS_TOLERANCE + 1)], 10)
    assert not over.flat and "at frame 9 -> 108.0 MiB at frame 14" in over.reason
    cycle = [_sample(4, 120 * MIB), _sample(9), _sample(14, 125 * MIB)]   # below 120 + 8
    assert judge(cycle, 10).flat and judge(cycle, 10).rss_growth == 5 * MIB
    fewer = judge([*warm, _sample(14, objects=8)], 10)
    assert not fewer.flat and fewer.object_change == -1
    error = judge([*warm, _sample(14)], 10, "frame 2: GL_INVALID_OPERATION")
    assert not error.flat and error.reason == "GL error at frame 2: GL_INVALID_OPERATION"


def test_the_warm_up_is_a_fifth_of_the_frames_and_at_least_six_seconds() -> None:
    assert warmup_frames(10_000, 30.0) == 2000
    assert warmup_frames(300, 30.0) == 180 and warmup_frames(300, 10.0) == 60
    assert warmup_frames(300, 30.0, warmup=7) == 7
    assert check_plan(185, 30, 30.0) == 180
    with pytest.raises(ValueError, match="leaves 4 frame"):
        check_plan(184, 30, 30.0)
    assert sample_frames(300, 100, 180) == [99, 179, 199, 299]


# ---------------------------------------------------------------------------------------------
# the snapshot memory cap


def _frame(host: SceneHost, index: int) -> np.ndarray:
    host.frame(index)
    return host.read_rgb()


def test_the_snapshot_cap_holds_over_long_seeks_and_frames_stay_exact(ctx: Any) -> None:
    """The tiny particle scene (snapshots every 10 frames of 75,184 bytes: 15 MB for 2,000
    frames) capped at 2 MiB: walked to frame 2,000 and seeked back and forth, the snapshots
    never hold more than the cap, every seek replays fewer steps than the interval, the
    interval is within the documented bound (max(10, 2 H s / B) = 143: it doubles three times
    to 80) and every frame equals the one a fresh host (no snapshots, stepping only forward)
    renders."""
    cap = 2.0
    capped_config = apply_sets(load_scene(TINY), [f"render.snapshot_memory_mb={cap}"])
    fresh_config = apply_sets(load_scene(TINY), ["render.snapshot_every=0"])
    rng = random.Random(18)
    seeks = [1999, 3, 1500, 777, 1234, 42, 1000, 1001, 250, 1750, 1999, 10, 640]
    seeks += rng.sample(range(2001), 5)
    with hosted(ctx, capped_config) as host:
        budget = host.stepper.snapshot_budget
        assert budget == int(cap * MIB)
        for index in range(0, 2001, 50):                   # the walk out
            host.frame(index)
            assert host.stepper.snapshot_bytes() <= budget
        one = host.stepper.snapshot_bytes() // len(host.stepper.snapshots)
        every = host.stepper.snapshot_every
        assert every == 80 and every <= max(10, 2 * 2000 * one / budget)
        assert sorted(host.stepper.snapshots) == list(range(every, 2001, every))
        seen = {}
        for index in seeks:
            seen[index] = _frame(host, index)
            assert host.stepper.snapshot_bytes() <= budget
            assert host.stepper.last.steps < every, (index, host.stepper.last)
    assert not np.array_equal(seen[1000], seen[1001])     # the particles move: it can tell
    with hosted(ctx, fresh_config) as fresh:
        for index in sorted(seen):
            assert np.array_equal(_frame(fresh, index), seen[index]), index
            assert not fresh.stepper.snapshots


def test_capture_stats_report_the_snapshots_held(tmp_path: Path) -> None:
    stats = tmp_path / "stats.json"
    proc = run_cli("capture", str(TINY), "--frames", "45", "--out", str(tmp_path / "f"),
                   "--stats", str(stats), "--set", "render.snapshot_memory_mb=0.2")
    assert proc.returncode == 0, proc.stderr
    frames = json.loads(stats.read_text())["frames"]
    # one snapshot is 75,184 bytes: two fit in 0.2 MiB; the third (step 30) doubles the
    # interval to 20 and leaves step 20's
    assert [(f["index"], f["snapshots"], f["snapshot_bytes"]) for f in frames[9::10]] == [
        (9, 0, 0), (19, 1, 75184), (29, 2, 150368), (39, 1, 75184)]


# ---------------------------------------------------------------------------------------------
# the command line


@pytest.mark.parametrize(("args", "needle"), [
    (["--frames", "0"], "--frames: must be >= 1"),
    (["--frames", "100"], "--frames 100 leaves 0 frame(s) after the warm-up of 180"),
    (["--frames", "20", "--warmup", "16"], "--frames 20 leaves 4 frame(s) after the warm-up"),
    (["--every", "0"], "--every: must be >= 1"),
    (["--warmup", "x"], "--warmup"),
    (["--size", "9x9"], "size"),
    (["--set", "sky.sun_size=999"], "sky.sun_size"),
])
def test_bad_input_exits_2_with_one_line(args: list[str], needle: str,
                                         capsys: pytest.CaptureFixture[str]) -> None:
    code, err = main_exit(["soak", "sky", *args], capsys)
    assert code == 2, err
    assert err.count("\n") == 1 and needle in err, err


def test_an_unknown_scene_exits_2_with_one_line(capsys: pytest.CaptureFixture[str]) -> None:
    code, err = main_exit(["soak", "no_such_scene"], capsys)
    assert code == 2 and err.count("\n") == 1 and "no_such_scene" in err


def test_not_flat_exits_1_with_a_one_line_reason(monkeypatch: pytest.MonkeyPatch,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    """The command's exit and message for a run that is not flat (the run itself is faked:
    the verdict's own tests are above)."""
    from noisefx.cli import soak as cli_soak

    verdict = Verdict(False, "GL objects changed after the warm-up: 9 -> 10", 180, 0, 1, 64)
    result = SoakResult([_sample(179), _sample(299, objects=10)], verdict, 1.0, None)
    monkeypatch.setattr(cli_soak, "soak", lambda *a, **k: result)
    code, err = main_exit(["soak", "sky"], capsys)
    assert code == 1
    assert err == "noisefx soak: not flat: GL objects changed after the warm-up: 9 -> 10\n"


def test_the_command_prints_samples_and_a_flat_verdict() -> None:
    proc = run_cli("soak", "sky", "--frames", "20", "--every", "5", "--warmup", "4")
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert lines[0].startswith("soak sky: 20 frames 160x90, warm-up 4")
    assert [int(line.split()[0]) for line in lines[2:-1]] == [3, 4, 9, 14, 19]
    assert lines[-1].startswith("flat: 20 frames in ")
    json_proc = run_cli("soak", "sky", "--frames", "20", "--warmup", "4", "--json")
    assert json_proc.returncode == 0, json_proc.stderr
    doc = json.loads(json_proc.stdout)
    assert doc["verdict"]["flat"] and doc["warmup"] == 4 and doc["size"] == [160, 90]
    assert [s["frame"] for s in doc["samples"]] == [3, 19]
