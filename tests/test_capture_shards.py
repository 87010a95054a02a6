"""Frame ranges as shards: ``--frames 0:10`` plus ``--frames 10:20`` equal ``--frames 20``,
pixel for pixel, for a simulated scene (particles) and a stateless one (fire_campfire), with
and without ``--state-dir``; with a warm state folder the second shard replays fewer steps."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from noisefx.capture import capture
from noisefx.cli.main import main
from noisefx.scene.loader import load_scene
from noisefx.scene.overrides import with_overrides
from tests.scenes import main_exit, read_png

SIZE = (96, 54)


def _frames(folder: Path) -> dict[str, np.ndarray]:
    return {p.name: read_png(p) for p in sorted(folder.glob("frame_*.png"))}


def _same(a: dict[str, np.ndarray], b: dict[str, np.ndarray]) -> None:
    assert sorted(a) == sorted(b)
    for name in a:
        assert np.array_equal(a[name], b[name]), name


@pytest.fixture(scope="module")
def whole(tmp_path_factory: pytest.TempPathFactory) -> dict[str, dict[str, np.ndarray]]:
    """Frames 0..19 of each scene in one run."""
    out = {}
    for scene in ("particles", "fire_campfire"):
        folder = tmp_path_factory.mktemp(f"whole_{scene}")
        config = with_overrides(load_scene(scene), size=SIZE)
        capture(config, range(20), folder)
        out[scene] = _frames(folder)
    return out


@pytest.mark.parametrize("scene", ["particles", "fire_campfire"])
@pytest.mark.parametrize("state", [False, True], ids=["replay", "state_dir"])
def test_two_shards_equal_one_run(scene: str, state: bool, whole: dict, tmp_path: Path) -> None:
    config = with_overrides(load_scene(scene), size=SIZE)
    state_dir = tmp_path / "state" if state else None
    first = capture(config, range(0, 10), tmp_path / "frames", state_dir=state_dir)
    second = capture(config, range(10, 20), tmp_path / "frames", state_dir=state_dir)
    _same(whole[scene], _frames(tmp_path / "frames"))
    if scene == "fire_campfire":          # no simulation: nothing to replay or keep
        assert first.steps == second.steps == 0 and not (tmp_path / "state").exists()
        return
    if state:
        # the first shard wrote the state of step 10, so the second runs only its own 10 steps
        # (9 between its frames and 1 for the next shard) instead of 10 + 10
        assert first.loaded is None and second.loaded == 10
        assert second.steps == 10 and first.saved >= 1
    else:
        assert second.loaded is None and second.steps == 19   # replays 10, then 9 between


def test_a_warm_state_dir_replays_fewer_steps_through_the_cli(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    args = ["capture", "particles", "--size", "96x54", "--state-dir", str(tmp_path / "s")]
    cold = main_exit([*args, "--frames", "12:14", "--out", str(tmp_path / "a")], capsys)
    warm = main_exit([*args, "--frames", "12:14", "--out", str(tmp_path / "b")], capsys)
    assert cold[0] == warm[0] == 0
    assert "14 step(s) run from step 0" in cold[1]            # 12 replayed, 1 between, 1 next
    # the cold run kept steps 12 and 14: the warm one starts at 12, steps once, finds 14 on disk
    assert "1 step(s) run from the snapshot of step 12" in warm[1]
    _same(_frames(tmp_path / "a"), _frames(tmp_path / "b"))


def test_snapshots_are_keyed_by_what_the_simulation_sees(tmp_path: Path) -> None:
    base = with_overrides(load_scene("particles"), size=SIZE)
    capture(base, range(3, 4), tmp_path / "a", state_dir=tmp_path / "s")
    # another camera or size: the same key (simulations never see them), so it starts at step 4
    moved = with_overrides(base, size=(64, 36))
    again = capture(moved, range(4, 5), tmp_path / "b", state_dir=tmp_path / "s")
    assert again.loaded == 4
    # another seed: another key, so it replays from 0
    other = with_overrides(base, seed=5)
    fresh = capture(other, range(4, 5), tmp_path / "c", state_dir=tmp_path / "s")
    assert fresh.loaded is None and len(list((tmp_path / "s").iterdir())) == 2


def test_a_damaged_snapshot_is_ignored_and_replayed(tmp_path: Path) -> None:
    config = with_overrides(load_scene("particles"), size=SIZE)
    capture(config, range(5, 6), tmp_path / "a", state_dir=tmp_path / "s")
    paths = sorted((tmp_path / "s").glob("*/step_*.state"))
    assert [p.name for p in paths] == ["step_000000005.state", "step_000000006.state"]
    for path in paths:
        path.write_bytes(path.read_bytes()[:-10])       # truncated by hand
    redo = capture(config, range(6, 7), tmp_path / "b", state_dir=tmp_path / "s")
    assert redo.loaded is None and redo.steps == 7   # replayed from 0
    assert redo.saved == 2        # step 6 rewritten (it was damaged), step 7 new
    plain = capture(config, range(6, 7), tmp_path / "c")
    _same({"f": read_png(tmp_path / "b" / "frame_00006.png")},
          {"f": read_png(tmp_path / "c" / "frame_00006.png")})
    assert plain.steps == 6


@pytest.mark.parametrize("args, needle", [
    (["--frames", "5:3"], "0 <= A < B"),
    (["--frames", "0"], ">= 1"),
    (["--frames", "a:b"], "A:B"),
    (["--supersample", "9"], "1..8"),
    (["--supersample", "8", "--size", "2000x100"], "8192"),
    (["--gif", "x.png"], ".gif"),
    (["--webp", "x.gif"], ".webp"),
])
@pytest.mark.gl41
def test_bad_capture_options_exit_2_with_one_line(args: list[str], needle: str, tmp_path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    code, err = main_exit(["capture", "sky", "--out", str(tmp_path / "o"), *args], capsys)
    assert code == 2 and err.count("\n") == 1 and needle in err, err
    assert not (tmp_path / "o").exists()


@pytest.mark.gl41
def test_a_state_dir_that_is_a_file_is_one_line(tmp_path: Path,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "s").write_text("x")
    code, err = main_exit(["capture", "particles", "--state-dir", str(tmp_path / "s"),
                           "--out", str(tmp_path / "o")], capsys)
    assert code == 2 and err.count("\n") == 1 and "not a folder" in err
    assert main(["capture", "sky", "--size", "32x18", "--out", str(tmp_path / "ok")]) == 0


def test_the_replay_before_the_first_frame_shows_progress_with_an_eta(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, err = main_exit(["capture", "particles", "--size", "64x36", "--frame", "12",
                           "--out", str(tmp_path)], capsys)
    assert code == 0, err
    assert "replay step 12/12 " in err and "ETA" in err
