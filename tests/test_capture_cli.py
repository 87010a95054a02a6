"""capture/demo with scene overrides (--seed, --fps, --set), frame statistics, output paths
that cannot be made, SIGTERM during a capture, and the demo's window showing exactly the frame
capture writes (the counter simulation under Xvfb)."""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from noisefx.cli.main import main
from tests.scenes import ROOT, main_exit, read_png, run_cli, xvfb

COUNTER = str(Path(__file__).parent / "scenes" / "test_counter.toml")
PLUGINS = {"NOISEFX_PASS_MODULES": "tests.fixture_passes"}


def test_seed_and_set_on_the_command_line(tmp_path: Path) -> None:
    code = main(["capture", "sky", "--seed", "7", "--set", "sky.sun_size=2", "--frame", "3",
                 "--size", "64x36", "--out", str(tmp_path / "a")])
    assert code == 0
    bigger = read_png(tmp_path / "a" / "frame_00003.png")
    main(["capture", "sky", "--frame", "3", "--size", "64x36", "--out", str(tmp_path / "b")])
    plain = read_png(tmp_path / "b" / "frame_00003.png")
    assert bigger.shape == (36, 64, 3) and not np.array_equal(bigger, plain)   # a larger sun
    code = main(["capture", "sky", "--set", "render.size=[48, 20]", "--set", "render.fps=10",
                 "--frame", "3", "--out", str(tmp_path / "c")])
    assert code == 0 and read_png(tmp_path / "c" / "frame_00003.png").shape == (20, 48, 3)


@pytest.mark.parametrize("args, needle", [
    (["--set", "sky.nope=1"], "sky.nope"),
    (["--set", "sky.sun_size=abc"], "sky.sun_size"),
    (["--set", "sky.sun_size=90"], "sky.sun_size"),
    (["--set", "sky.sun_size=true"], "sky.sun_size"),
    (["--set", "render.size=[64]"], "render.size"),
    (["--set", "skye.sun_size=2"], "did you mean 'sky'"),
    (["--set", "sky.sun_size"], "section.key=value"),
    (["--set", "camera.path[99].time=1"], "camera.path has 4 entries"),
    (["--fps", "0"], "render.fps"),
    (["--fps", "fast"], "--fps"),
    (["--seed", "-3"], "--seed"),
    (["--stats", "s.txt"], ".json"),
])
@pytest.mark.gl41
def test_bad_overrides_exit_2_with_one_line_naming_the_key(
        args: list[str], needle: str, tmp_path: Path,
        capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    code, err = main_exit(["capture", "sky", "--out", str(out), *args], capsys)
    assert code == 2, err
    assert err.count("\n") == 1, err
    assert needle in err
    assert not out.exists()


def test_set_messages_are_the_scene_files(capsys: pytest.CaptureFixture[str],
                                          tmp_path: Path) -> None:
    scene = tmp_path / "s.toml"
    scene.write_text("[sky]\nsun_size = 90\n")
    assert main(["capture", str(scene), "--out", str(tmp_path / "o")]) == 2
    from_file = capsys.readouterr().err.split(": ", 2)[-1]
    assert main(["capture", "sky", "--set", "sky.sun_size=90", "--out", str(tmp_path / "o")]) == 2
    from_set = capsys.readouterr().err.split(": ", 2)[-1]
    assert from_file.split(": ", 1)[1] == from_set.split(": ", 1)[1]   # same "= 90: allowed"
    assert "--set" in from_set or "--set" in capsys.readouterr().err


def test_set_on_a_section_the_scene_lacks(capsys: pytest.CaptureFixture[str],
                                          tmp_path: Path) -> None:
    scene = tmp_path / "s.toml"
    scene.write_text("[render]\nsize = [32, 16]\n")
    assert main(["capture", str(scene), "--set", "sky.sun_size=2",
                 "--out", str(tmp_path / "o")]) == 2
    assert "has no [sky] table" in capsys.readouterr().err


@pytest.mark.gl41
@pytest.mark.parametrize("where", ["file", "proc"])
def test_out_that_cannot_be_created_is_one_line(where: str, tmp_path: Path) -> None:
    if where == "file":
        (tmp_path / "a_file").write_text("x")
        out = tmp_path / "a_file" / "frames"
    else:
        out = Path("/proc/noisefx_cannot_be_here")
    result = run_cli("capture", "sky", "--size", "32x16", "--out", str(out))
    assert result.returncode == 2, result.stderr
    assert result.stderr.count("\n") == 1 and "Traceback" not in result.stderr
    assert str(out) in result.stderr
    assert not out.exists()


def test_stats_file_has_every_frame_and_pass(tmp_path: Path) -> None:
    stats = tmp_path / "deep" / "stats.json"
    result = run_cli("capture", COUNTER, "--frames", "3", "--out", str(tmp_path / "f"),
                     "--stats", str(stats), env=PLUGINS)
    assert result.returncode == 0, result.stderr
    data = json.loads(stats.read_text())
    assert data["renderer"] and len(data["frames"]) == 3
    assert [f["index"] for f in data["frames"]] == [0, 1, 2]
    assert [f["steps"] for f in data["frames"]] == [0, 1, 1]
    last = data["frames"][-1]
    assert [p["name"] for p in last["passes"]] == ["test_counter", "sky"]   # draw order
    assert last["passes"][0]["primitives"] == 48
    assert last["passes"][0]["counters"] == {"steps_taken": 2.0}
    assert all(p["ms"] > 0 for f in data["frames"] for p in f["passes"])


@pytest.mark.parametrize("signum, code, why", [(signal.SIGTERM, 143, "terminated"),
                                              (signal.SIGINT, 130, "interrupted")],
                         ids=["SIGTERM", "SIGINT"])
def test_a_signal_leaves_only_complete_frames_and_says_how_many(
        signum: int, code: int, why: str, tmp_path: Path) -> None:
    out = tmp_path / "frames"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen([sys.executable, "-m", "noisefx", "capture", "sky", "--frames", "2000",
                             "--size", "320x180", "--out", str(out)], cwd=ROOT, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 60
    while time.time() < deadline and len(list(out.glob("frame_*.png"))) < 3:
        time.sleep(0.02)
    proc.send_signal(signum)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == code, err
    assert why in err.splitlines()[-1]
    assert "Traceback" not in err
    assert list(out.glob(".*")) == []          # no temporary files
    frames = sorted(out.glob("frame_*.png"))
    assert 3 <= len(frames) < 2000
    for path in frames:                        # every frame written is a complete PNG
        with Image.open(path) as img:
            img.load()
            assert img.size == (320, 180)
    # the line before says how many are complete, where, and how to render the rest
    n = len(frames)
    assert err.splitlines()[-2] == (f"  {n} of 2000 frames complete in {out}: frame_00000.png to "
                                    f"frame_{n - 1:05d}.png; --frames {n}:2000 renders the rest")


def test_demo_window_shows_the_frame_capture_writes(tmp_path: Path) -> None:
    shot = tmp_path / "window.png"
    with xvfb() as display:
        windowed = run_cli("demo", COUNTER, "--size", "128x72", "--quit-after", "12",
                           "--screenshot", str(shot), env={**PLUGINS, "DISPLAY": display})
    assert windowed.returncode == 0, windowed.stderr
    shown = int(re.search(r"last frame shown: (\d+)", windowed.stderr).group(1))
    assert shown > 0   # the accumulator advanced the simulation with wall time
    headless = run_cli("capture", COUNTER, "--size", "128x72", "--frame", str(shown),
                       "--out", str(tmp_path), env=PLUGINS)
    assert headless.returncode == 0, headless.stderr
    assert np.array_equal(read_png(shot), read_png(tmp_path / f"frame_{shown:05d}.png"))
    before = run_cli("capture", COUNTER, "--size", "128x72", "--frame", str(shown - 1),
                     "--out", str(tmp_path / "prev"), env=PLUGINS)
    assert before.returncode == 0
    assert not np.array_equal(read_png(shot),
                              read_png(tmp_path / "prev" / f"frame_{shown - 1:05d}.png"))


class FakeClock:
    """A clock that moves only when told (seconds)."""

    def __init__(self) -> None:
        self.now = 1000.0

    def __call__(self) -> float:
        return self.now


def _slow(monkeypatch: pytest.MonkeyPatch, clock: FakeClock, step: float) -> None:
    """On ``clock``: making the context (and the scene's programs) takes 100 s, each replay
    step ``step`` s, each frame written 0.25 s."""
    from noisefx.capture import frames as capture_frames
    from noisefx.scene.host import SceneHost

    make_context, write_png = capture_frames.create_headless, capture_frames.write_png_atomic
    advance = SceneHost.advance_to

    def slow_context(*args, **kwargs):
        clock.now += 100.0
        return make_context(*args, **kwargs)

    def frame_written(*args, **kwargs):
        clock.now += 0.25
        return write_png(*args, **kwargs)

    def slow_replay(host, index, on_step=None):
        def stepped(done: int, total: int) -> None:
            clock.now += step
            on_step(done, total)
        return advance(host, index, stepped if on_step else None)

    monkeypatch.setattr(capture_frames, "perf_counter", clock)
    monkeypatch.setattr(capture_frames, "create_headless", slow_context)
    monkeypatch.setattr(capture_frames, "write_png_atomic", frame_written)
    monkeypatch.setattr(SceneHost, "advance_to", slow_replay)


def test_ms_per_frame_counts_from_the_first_frame_not_the_context(
        tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """``capture --frames 0:4`` with a fake clock: making the context takes 100 s, each frame
    0.25 s. The bar's ms/frame and the summary's are 250.0 - counted from the first frame's
    start, not from the process or the context (before: 25250.0 ms/frame, the context's 100 s
    spread over the 4 frames)."""
    _slow(monkeypatch, clock := FakeClock(), 0.0)
    code, err = main_exit(["capture", "sky", "--size", "32x18", "--frames", "0:4",
                           "--out", str(tmp_path)], capsys)
    assert code == 0, err
    assert "frames 4/4 frame_00003.png 250.0 ms/frame ETA 0:00\n" in err, err
    assert " in 1.00 s (250.0 ms/frame; " in err and "replayed" not in err, err
    assert clock.now == 1101.0


def test_the_replay_is_reported_on_its_own_not_in_ms_per_frame(
        tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """The context takes 100 s, then 12 replay steps of 0.5 s and 2 frames of 0.25 s: the bar
    and the summary say 500.0 ms/step and 250.0 ms/frame, and the replay has its own line
    (before: the summary said 3250.0 ms/frame, the replay spread over the frames)."""
    _slow(monkeypatch, FakeClock(), 0.5)
    code, err = main_exit(["capture", "particles", "--size", "32x18", "--frames", "12:14",
                           "--out", str(tmp_path)], capsys)
    assert code == 0, err
    lines = err.splitlines()
    assert "replay step 12/12 500.0 ms/step ETA 0:00" in lines, err
    assert "frames 2/2 frame_00013.png 250.0 ms/frame ETA 0:00" in lines, err
    assert "replayed 12 steps to frame 12 in 6.00 s (500.0 ms/step)" in lines, err
    assert lines[-1].startswith("wrote 2 frame(s) 32x18 to ") and \
        " in 0.50 s (250.0 ms/frame; " in lines[-1], err
