"""Bad input found by trying the command line as a new user (issue 26): each case is one line
on stderr and exit 2, outputs are checked before anything renders and nothing is left half
written; a closed pipe ends quietly; bare ``noisefx`` prints its help; a frame count past the
stated maximum, or past the free disk, is refused with the estimate unless ``--yes``; ``seek``
while playing shows frame N next; ``--frames`` means frames to render everywhere."""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest

from noisefx.cli import capture as capture_cli
from noisefx.cli.main import build_parser
from noisefx.demo.controller import Demo, ScriptEventError
from noisefx.demo.script import Event
from noisefx.demo.timeline import Timeline
from noisefx.scene.host import SceneHost
from noisefx.scene.loader import load_scene
from noisefx.scene.overrides import with_overrides
from noisefx.scene.sections import MAX_FRAME
from noisefx.study.options import size_arg
from tests.scenes import ROOT, main_exit, read_png, run_cli, xvfb


def _one_line(code: int, err: str, *needles: str) -> None:
    assert code == 2, err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    for needle in needles:
        assert needle in err, err


@pytest.fixture
def unwritable(tmp_path: Path) -> Path:
    """A folder nothing can be written into (for root, who writes anywhere chmod allows,
    sysfs: creating a file there is refused)."""
    if os.geteuid() != 0:
        folder = tmp_path / "locked"
        folder.mkdir()
        folder.chmod(0o555)
        yield folder
        folder.chmod(0o755)
        return
    if not Path("/sys/kernel").is_dir():
        pytest.skip("running as root without /sys: no folder root cannot write")
    yield Path("/sys/kernel")


def _script(tmp_path: Path, text: str | bytes) -> Path:
    path = tmp_path / "script.toml"
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text)
    return path


# -- demo scripts: refused before the window opens ------------------------------------------------

@pytest.mark.parametrize("event, needle", [
    ("time = inf\nquit = true", "time"),
    ("time = nan\nquit = true", "time"),
    ("time = 1e300\nquit = true", "time"),
    (f"frame = {2**63 - 1}\nquit = true", "frame"),
    (f"frame = 1\nseek = {2**63 - 1}", "seek"),
    (f"frame = 1\nseek = {MAX_FRAME + 1}", f"{MAX_FRAME:,}"),
])
def test_a_script_time_or_frame_out_of_range_is_one_line(
        event: str, needle: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    script = _script(tmp_path, f"[[event]]\n{event}\n")
    code, err = main_exit(["demo", "sky", "--script", str(script)], capsys)
    _one_line(code, err, str(script), "event 1", needle)


def test_a_script_that_is_not_utf8_is_one_line(tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    script = _script(tmp_path, b'[[event]]\nframe = 1\nscreenshot = "caf\xe9.png"\n')
    code, err = main_exit(["demo", "sky", "--script", str(script)], capsys)
    _one_line(code, err, str(script), "UTF-8")


@pytest.mark.parametrize("action, name", [("screenshot", "shot.png"), ("save", "scene.toml")])
def test_a_script_output_into_an_unwritable_folder_is_refused_before_the_window(
        action: str, name: str, unwritable: Path, tmp_path: Path,
        capsys: pytest.CaptureFixture[str]) -> None:
    target = unwritable / "sub" / name
    script = _script(tmp_path, f'[[event]]\nframe = 1\n{action} = "{target}"\n')
    code, err = main_exit(["demo", "sky", "--script", str(script)], capsys)
    _one_line(code, err, "event 1", str(unwritable))


def test_demo_outputs_into_an_unwritable_folder_are_refused(
        unwritable: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, err = main_exit(["demo", "sky", "--quit-after", "2", "--screenshot",
                           str(unwritable / "shot.png")], capsys)
    _one_line(code, err, "--screenshot", str(unwritable))
    code, err = main_exit(["demo", "sky", "--screenshot-dir", str(unwritable / "shots")], capsys)
    _one_line(code, err, "--screenshot-dir", str(unwritable))


def test_a_screenshot_into_a_missing_folder_is_written_there(tmp_path: Path) -> None:
    shot = tmp_path / "new" / "folder" / "shot.png"
    script = _script(tmp_path, f'[[event]]\nframe = 2\nscreenshot = "{shot}"\n')
    with xvfb() as display:
        run = run_cli("demo", "sky", "--set", "render.size=[64, 36]", "--no-panel", "--script",
                      str(script),
                      env={"DISPLAY": display}, cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    assert read_png(shot).shape == (36, 64, 3)


def test_the_last_frames_screenshot_into_a_missing_folder_is_written_there(tmp_path: Path) -> None:
    shot = tmp_path / "new" / "last.png"
    with xvfb() as display:
        run = run_cli("demo", "sky", "--set", "render.size=[64, 36]", "--no-panel",
                      "--quit-after", "2",
                      "--screenshot", str(shot), env={"DISPLAY": display}, cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    assert read_png(shot).shape == (36, 64, 3)


# -- the demo's save and screenshot at run time: one line naming the user's path ---------------

def _demo(ctx: Any, said: list[str]) -> Demo:
    config = with_overrides(load_scene("sky"), size=(64, 36))
    return Demo(SceneHost(ctx, config), config, said.append, Timeline(config.render.fps))


def test_save_into_an_unwritable_folder_is_one_line_naming_the_users_path(
        ctx: Any, unwritable: Path) -> None:
    said: list[str] = []
    demo = _demo(ctx, said)
    target = unwritable / "mine.toml"
    assert demo.save(target) is None
    assert len(said) == 1 and str(target) in said[0] and ".tmp" not in said[0], said
    with pytest.raises(ScriptEventError) as info:
        demo.run_event(Event(3, "save", target, index=4), lambda _: None)
    message = str(info.value)
    assert "event 4" in message and str(target) in message and ".tmp" not in message
    assert len(said) == 1, said          # the script's failure is said once, by the CLI
    demo.host.release()


def test_a_screenshot_that_cannot_be_written_is_one_line(ctx: Any, unwritable: Path) -> None:
    said: list[str] = []
    demo = _demo(ctx, said)
    demo.render(0)
    target = unwritable / "shot.png"
    assert demo.screenshot(target) is None
    assert len(said) == 1 and str(target) in said[0] and ".tmp" not in said[0], said
    with pytest.raises(ScriptEventError, match="event 2"):
        demo.run_event(Event(0, "screenshot", target, index=2), lambda _: None)
    demo.host.release()


# -- capture: outputs checked before rendering -----------------------------------------------

@pytest.mark.parametrize("fmt", ["gif", "webp", "mp4", "webm", "stats"])
def test_capture_outputs_into_an_unwritable_folder_are_refused_before_rendering(
        fmt: str, unwritable: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    if fmt in ("mp4", "webm"):
        pytest.importorskip("av", reason="the video extra (pip install 'noisefx[video]')")
    suffix = "json" if fmt == "stats" else fmt
    out = tmp_path / "frames"
    code, err = main_exit(["capture", "sky", "--frames", "2", "--size", "32x18", "--out",
                           str(out), f"--{fmt}", str(unwritable / f"a.{suffix}")], capsys)
    _one_line(code, err, f"--{fmt}", str(unwritable))
    assert not out.exists()                    # nothing rendered


def test_capture_out_into_an_unwritable_folder_is_refused(
        unwritable: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, err = main_exit(["capture", "sky", "--size", "32x18", "--out",
                           str(unwritable / "frames")], capsys)
    _one_line(code, err, "--out", str(unwritable))


def test_a_gif_into_a_missing_folder_is_written_there(tmp_path: Path,
                                                      capsys: pytest.CaptureFixture[str]) -> None:
    gif = tmp_path / "new" / "anim.gif"
    code, err = main_exit(["capture", "sky", "--frames", "2", "--size", "32x18", "--out",
                           str(tmp_path / "frames"), "--gif", str(gif)], capsys)
    assert code == 0, err
    assert gif.stat().st_size > 0
    assert sorted(p.name for p in gif.parent.iterdir()) == ["anim.gif"]


# -- frame counts and indices ------------------------------------------------------------------

def test_a_frame_count_past_the_maximum_is_refused_with_the_estimate(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "frames"
    code, err = main_exit(["capture", "sky", "--frames", "1000000000", "--out", str(out)],
                          capsys)
    _one_line(code, err, "1,000,000,000 frames", f"{capture_cli.MAX_FRAMES:,}", "--yes", "TB")
    assert not out.exists()


def test_frames_that_would_not_fit_the_disk_are_refused_unless_yes(
        tmp_path: Path, capsys: pytest.CaptureFixture[str],
        monkeypatch: pytest.MonkeyPatch) -> None:
    out = tmp_path / "frames"
    monkeypatch.setattr(capture_cli.shutil, "disk_usage",
                        lambda _: SimpleNamespace(total=10**6, used=0, free=1000))
    args = ["capture", "sky", "--frames", "2", "--size", "32x18", "--out", str(out)]
    code, err = main_exit(args, capsys)
    _one_line(code, err, "2 frames", "free", "--yes")
    assert not out.exists()
    code, err = main_exit([*args, "--yes"], capsys)
    assert code == 0, err
    assert len(list(out.glob("frame_*.png"))) == 2


@pytest.mark.parametrize("args", [
    ["capture", "sky", "--frame", str(MAX_FRAME + 1)],
    ["capture", "sky", "--frame", str(2**63 - 1)],
    ["capture", "sky", "--frames", f"0:{MAX_FRAME + 2}"],
    ["demo", "sky", "--frame", str(2**63 - 1)],
])
def test_a_frame_index_past_the_maximum_is_one_line(args: list[str], tmp_path: Path,
                                                    capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    code, err = main_exit([*args, "--out", str(out)] if args[0] == "capture" else args, capsys)
    _one_line(code, err, f"{MAX_FRAME:,}")
    assert not out.exists()


# -- the command line as a whole ---------------------------------------------------------------

def test_bare_noisefx_prints_its_help() -> None:
    run = run_cli()
    assert run.returncode == 0, run.stderr
    assert run.stdout.startswith("usage: noisefx") and "capture" in run.stdout
    assert run.stderr == ""


@pytest.mark.parametrize("argv", [
    ["bench", "noise", "--functions", "simplex2", "--hashes", "3", "--grid", "16x16",
     "--repeats", "1", "--json"],
    ["glsl", "fbm3"],
    ["glsl", "--list"],
])
def test_a_closed_pipe_ends_quietly(argv: list[str]) -> None:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen([sys.executable, "-m", "noisefx", *argv], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, env=env, cwd=ROOT)
    proc.stdout.close()        # `| head -c 0`: the reader is gone before the first write, so
    # the write fails whatever the output's size (a reader that takes a few bytes first races
    # with a pipe buffer that can hold all of a short output)
    err = proc.stderr.read().decode()
    assert proc.wait(120) == 141, err        # as a shell reports a tool ended by SIGPIPE
    assert "Traceback" not in err and "BrokenPipe" not in err and "Exception" not in err, err


# -- --frames: one meaning; sizes: one metavar ------------------------------------------------

def _options(parser: argparse.ArgumentParser, path: str = "noisefx"):
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from _options(sub, f"{path} {name}")
        else:
            yield path, action


def test_every_size_option_is_spelled_wxh_and_every_frames_is_frames_to_render() -> None:
    found = {"size": 0, "frames": 0}
    for path, action in _options(build_parser()):
        if action.type is size_arg or (action.metavar or "").upper() == "SIZE":
            found["size"] += 1
            assert action.metavar == "WxH", (path, action.option_strings)
        if "--frames" in action.option_strings and action.help != argparse.SUPPRESS:
            found["frames"] += 1
            assert action.metavar in ("N", "N|A:B"), (path, action.metavar)
            assert "quit" not in action.help and "timed" not in action.help, (path, action.help)
    assert found["size"] >= 7 and found["frames"] >= 3, found


def test_demo_quit_after_and_the_old_frames_spelling(capsys: pytest.CaptureFixture[str]) -> None:
    parser = build_parser()
    assert parser.parse_args(["demo", "sky", "--quit-after", "5"]).quit_after == 5
    assert capsys.readouterr().err == ""
    assert parser.parse_args(["demo", "sky", "--frames", "5"]).quit_after == 5
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--frames" in err and "--quit-after" in err, err


def test_bench_scenes_timed_and_the_old_frames_spelling(
        capsys: pytest.CaptureFixture[str]) -> None:
    parser = build_parser()
    assert parser.parse_args(["bench", "scenes", "sky", "--timed", "4"]).timed == 4
    assert capsys.readouterr().err == ""
    assert parser.parse_args(["bench", "scenes", "sky", "--frames", "4"]).timed == 4
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--frames" in err and "--timed" in err, err


# -- seek while playing shows frame N next ----------------------------------------------------

def test_seek_while_playing_shows_that_frame_next() -> None:
    for scripted in (True, False):
        t = Timeline(fps=30.0, scripted=scripted)
        t.advance(1 / 30)
        t.seek(40)
        assert t.advance(1 / 30) == 40                 # as paused
        assert t.advance(1 / 30) == 41
        t.step(2)
        assert t.advance(1 / 30) == 43


def test_a_scripted_seek_while_playing_equals_a_capture_of_that_frame(tmp_path: Path) -> None:
    shot = tmp_path / "shot.png"
    script = _script(tmp_path, f'[[event]]\nframe = 1\nseek = 40\n'
                     f'[[event]]\nframe = 1\nscreenshot = "{shot}"\n')
    with xvfb() as display:
        run = run_cli("demo", "sky", "--set", "render.size=[64, 36]", "--no-panel", "--script",
                      str(script),
                      env={"DISPLAY": display}, cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    for frame in (40, 41):
        cap = run_cli("capture", "sky", "--size", "64x36", "--frame", str(frame), "--out",
                      str(tmp_path / "cap"))
        assert cap.returncode == 0, cap.stderr
    shown = read_png(shot)
    assert np.array_equal(shown, read_png(tmp_path / "cap" / "frame_00040.png"))
    assert not np.array_equal(shown, read_png(tmp_path / "cap" / "frame_00041.png"))


@pytest.mark.parametrize("argv", [
    ["noise", "simplex2", "--size", "16x16", "--out", "{}/n.png"],
    ["glsl", "fbm3", "--out", "{}/fbm3.glsl"],
    ["report", "noise-precision", "--quick", "--out", "{}/report"],
    ["encode", "{frames}", "{}/a.gif"],
    ["tune", "sky", "--budget-ms", "5", "--out", "{}/tuned.toml"],
])
def test_every_other_output_into_an_unwritable_folder_is_one_line_before_it_runs(
        argv: list[str], unwritable: Path, tmp_path: Path,
        capsys: pytest.CaptureFixture[str]) -> None:
    frames = tmp_path / "frames"
    frames.mkdir()
    argv = [a.replace("{frames}", str(frames)).replace("{}", str(unwritable)) for a in argv]
    code, err = main_exit(argv, capsys)
    _one_line(code, err, "--out" if "--out" in argv else "OUT", str(unwritable))
