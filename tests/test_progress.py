"""One progress display (:mod:`noisefx.progress`, on rich): redrawn in place on a terminal,
plain lines at most every few seconds (and the last always) in a file or pipe, never a
carriage return in a log; ``--quiet`` on every long command; the bar's ms/frame equal to the
summary's, the replay on its own line."""

from __future__ import annotations

import io
import re
import subprocess
from pathlib import Path

import pytest

from noisefx.cli.main import build_parser
from tests.scenes import main_exit, run_cli

SMALL = ["--size", "32x18"]


class FakeClock:
    """A clock that moves only when told (seconds)."""

    def __init__(self) -> None:
        self.now = 1000.0

    def __call__(self) -> float:
        return self.now


@pytest.fixture(scope="module")
def piped(tmp_path_factory: pytest.TempPathFactory) -> subprocess.CompletedProcess[str]:
    """``capture particles --frames 20:23`` (20 steps replayed first) with stderr to a pipe."""
    out = tmp_path_factory.mktemp("piped")
    result = run_cli("capture", "particles", *SMALL, "--frames", "20:23", "--out", str(out))
    assert result.returncode == 0, result.stderr
    return result


def test_capture_to_a_pipe_writes_plain_lines_and_no_carriage_return(
        piped: subprocess.CompletedProcess[str]) -> None:
    """Before: 23 redraws joined by ``\\r`` into one line (174 for a 150-step replay)."""
    err = piped.stderr
    assert "\r" not in err and "\x1b" not in err, repr(err)
    lines = err.splitlines()
    assert any(re.fullmatch(r"replay step 20/20 [\d.]+ ms/step ETA 0:00", x) for x in lines), err
    assert any(re.fullmatch(r"frames 3/3 frame_00022\.png [\d.]+ ms/frame ETA 0:00", x)
               for x in lines), err


def test_the_bar_and_the_summary_give_the_same_ms_per_frame_and_the_replay_its_own_line(
        piped: subprocess.CompletedProcess[str]) -> None:
    """Before: the summary spread the replay over the frames (322.9 ms/frame in the bar,
    8576.2 in the summary for the same run)."""
    rates = re.findall(r"([\d.]+) ms/frame", piped.stderr)
    assert len(rates) >= 2 and rates[-2] == rates[-1], piped.stderr   # the bar's last, the summary
    assert re.search(r"^replayed 20 steps to frame 20 in [\d.]+ s \([\d.]+ ms/step\)$",
                     piped.stderr, re.M), piped.stderr


LONG = {"capture": ["capture", "sky"], "encode": ["encode", "d", "o.gif"],
        "soak": ["soak", "sky"], "report": ["report", "all"], "tune": ["tune", "sky",
                                                                       "--budget-ms", "5"],
        **{f"bench {w}": ["bench", *w.split()] for w in ("noise", "precision", "scenes sky",
                                                        "particles")}}


@pytest.mark.parametrize("argv", LONG.values(), ids=LONG.keys())
def test_every_long_command_takes_quiet(argv: list[str]) -> None:
    assert build_parser().parse_args([*argv, "--quiet"]).quiet is True


@pytest.mark.parametrize("argv", [
    ["capture", "particles", *SMALL, "--frames", "3:5"],
    ["soak", "sky", *SMALL, "--frames", "20", "--every", "5", "--warmup", "4"],
    ["bench", "noise", "--functions", "simplex2", "--hashes", "1", "--grid", "16x8",
     "--repeats", "1"],
], ids=["capture", "soak", "bench"])
def test_quiet_prints_nothing_on_stderr_for_a_good_run(
        argv: list[str], tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = ["--out", str(tmp_path / "f")] if argv[0] == "capture" else []
    code, err = main_exit([*argv, *out, "--quiet"], capsys)
    assert code == 0 and err == "", err


def test_encode_quiet_prints_nothing(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main_exit(["capture", "sky", *SMALL, "--frames", "2", "--out", str(tmp_path / "f"),
                      "--quiet"], capsys)[0] == 0
    code, err = main_exit(["encode", str(tmp_path / "f"), str(tmp_path / "a.gif"), "--quiet"],
                          capsys)
    assert code == 0 and err == "" and (tmp_path / "a.gif").exists(), err


def test_quiet_still_prints_the_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, err = main_exit(["capture", "sky", "--set", "sky.nope=1", "--quiet",
                           "--out", str(tmp_path)], capsys)
    assert code == 2 and err.count("\n") == 1 and "sky.nope" in err


# -- the display itself ------------------------------------------------------------------------

def _plain(every: float = 5.0) -> tuple[object, io.StringIO, FakeClock]:
    from noisefx.progress import Display

    clock, stream = FakeClock(), io.StringIO()
    return Display(stream, live=False, every=every, clock=clock), stream, clock


def test_plain_lines_come_every_few_seconds_and_the_last_always() -> None:
    display, stream, clock = _plain()
    for k in range(1, 24):                  # one update a second for 23 s
        clock.now += 1.0
        display.show(k / 23, f"step {k}/23", final=k == 23)
    display.close()
    assert stream.getvalue().splitlines() == ["step 5/23", "step 10/23", "step 15/23",
                                              "step 20/23", "step 23/23"]


def test_said_lines_are_plain_and_quiet_says_nothing() -> None:
    from noisefx.progress import Display

    display, stream, _ = _plain()
    display.say("  wrote x")
    display.show(1.0, "done", final=True)
    assert stream.getvalue() == "  wrote x\ndone\n"
    quiet = io.StringIO()
    hushed = Display(quiet, quiet=True, live=False)
    hushed.say("  wrote x")
    hushed.show(1.0, "done", final=True)
    hushed.close()
    assert quiet.getvalue() == ""


def test_on_a_terminal_the_bar_is_redrawn_in_place_and_said_lines_go_above_it() -> None:
    from noisefx.progress import Display

    clock, stream = FakeClock(), io.StringIO()
    display = Display(stream, live=True, clock=clock)
    display.show(0.25, "frames 1/4")
    clock.now += 1.0
    display.say("  a note")
    display.show(0.5, "frames 2/4")
    clock.now += 1.0
    display.show(1.0, "frames 4/4", final=True)
    display.close()
    text = stream.getvalue()
    assert "\x1b[" in text                             # cursor moves: drawn in place
    for needle in ("frames 1/4", "frames 2/4", "frames 4/4", "a note"):
        assert needle in text, repr(text)
    assert text.index("a note") < text.index("frames 2/4")
    assert text.removesuffix("\x1b[?25h").endswith("frames 4/4\n")     # the finished bar stays


def test_the_sweep_progress_spans_the_sweeps_on_the_display() -> None:
    from noisefx.analysis.sweep import Progress

    display, stream, clock = _plain(every=0.0)
    progress = Progress(display)
    progress.stage(2, 4, "fire")
    progress(1, 2, "steps 4")
    clock.now += 1.5
    progress(2, 2, "steps 8")
    progress.close()
    lines = stream.getvalue().splitlines()
    assert lines[0] == "sweep 2/4 fire: 1/2 steps 4 (25 %) 0.0 s"
    assert lines[1] == "sweep 2/4 fire: 2/2 steps 8 (38 %) 1.5 s"      # (1 + 1/2) / 4


def test_soak_bar_and_summary_give_the_same_ms_per_frame(
        capsys: pytest.CaptureFixture[str]) -> None:
    """Before: no bar in a log, and on a terminal it counted from the context's making."""
    from noisefx.cli.main import main

    assert main(["soak", "sky", *SMALL, "--frames", "20", "--every", "5", "--warmup", "4"]) == 0
    got = capsys.readouterr()
    bar = re.findall(r"frames 20/20 ([\d.]+) ms/frame", got.err)
    summary = re.findall(r"^flat: 20 frames in [\d.]+ s \(([\d.]+) ms/frame\)", got.out, re.M)
    assert bar and bar == summary, (got.err, got.out)


def test_the_interrupt_line_names_the_frames_complete_or_the_replay_step() -> None:
    from noisefx.cli.common import CaptureProgress
    from noisefx.progress import Display

    shown = Display(io.StringIO(), quiet=True)
    progress = CaptureProgress(shown, range(40, 80), Path("out"))
    assert progress.interrupted() == "0 of 40 frames complete"
    progress.replay(12, 40, 1.0)
    assert progress.interrupted() == "0 of 40 frames complete (stopped in the replay at step 12/40)"
    progress.replay(40, 40, 2.0)
    progress.frame(1, 40, Path("out/frame_00040.png"), 0.1)
    assert progress.interrupted() == ("1 of 40 frames complete in out: frame_00040.png; "
                                      "--frames 41:80 renders the rest")
    progress.frame(40, 40, Path("out/frame_00079.png"), 4.0)
    assert progress.interrupted() == "40 of 40 frames complete in out: frame_00040.png to " \
                                     "frame_00079.png"


def test_report_quiet_prints_nothing_on_stderr(tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    from noisefx.analysis.studies import register, unregister
    from noisefx.study.harness import Case, Row, Sweep

    name = "test-progress-quiet"
    register(Sweep(name, "two cases, no GL", lambda quick: [Case("a"), Case("b")],
                   lambda session, case: [Row(case.label, {"k": case.label}, 0.1, 0.01, {})],
                   needs_gl=False))
    try:
        code, err = main_exit(["report", name, "--quiet", "--out", str(tmp_path)], capsys)
    finally:
        unregister(name)
    assert code == 0 and err == "", err
    assert (tmp_path / f"{name}.csv").is_file()
