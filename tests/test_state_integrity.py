"""Snapshots you can trust (``capture --state-dir``): a damaged or mismatched file is one line on
stderr, is replayed and rewritten, and is never used.

The reported cases, through the CLI: 50 bytes flipped in live particle data, ``step_20`` copied
over ``step_10``, one digit changed in the header, a snapshot of another key, an old-format file
(and a damaged file at a step the run only writes). Each run exits 0 with frames equal, pixel for
pixel, to a run without a state folder, says ``state: step_10: <why>; replaying`` and leaves the
file as a clean run writes it."""

from __future__ import annotations

import json
import shutil
import struct
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from noisefx.cli.main import main
from noisefx.scene import state_store
from tests.scenes import main_exit, read_png

SCENE = ["particles", "--size", "32x18", "--set", "particles.count=2000"]
LEGACY_MAGIC = b"noisefx-state 1\n"


def _capture(frames: str, out: Path, state: Path | None = None, *extra: str) -> list[str]:
    args = ["capture", *SCENE, *extra, "--frames", frames, "--out", str(out)]
    return args + (["--state-dir", str(state)] if state is not None else [])


def _frames(folder: Path) -> dict[str, np.ndarray]:
    return {p.name: read_png(p) for p in sorted(folder.glob("frame_*.png"))}


def _one_folder(state: Path) -> Path:
    (folder,) = [p for p in state.iterdir() if p.is_dir()]
    return folder


def _step(folder: Path, k: int) -> Path:
    return folder / f"step_{k:09d}.state"


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """Frames 10..19 without a state folder; a warm folder (steps
    10 and 20 written by frames 10..19); a folder of another seed's key (steps 10, 11)."""
    root = tmp_path_factory.mktemp("integrity")
    assert main(_capture("10:20", root / "fresh")) == 0
    assert main(_capture("10:20", root / "w", root / "warm")) == 0
    assert main(_capture("10:11", root / "x", root / "other", "--set", "render.seed=5")) == 0
    folder = _one_folder(root / "warm")
    return {"fresh": _frames(root / "fresh"),
            "warm": root / "warm", "key": folder.name,
            "good": {k: _step(folder, k).read_bytes() for k in (10, 20)},
            "other": _step(_one_folder(root / "other"), 10)}


def _blob_start(data: bytes) -> int:
    """Where the first blob (the particles' live data) starts, in either format."""
    (n,) = struct.unpack_from("<Q", data, 16)
    return 24 + n + (0 if data.startswith(LEGACY_MAGIC) else 32)


def _flip_live(path: Path, runs: dict[str, Any]) -> None:
    data = bytearray(path.read_bytes())
    at = _blob_start(bytes(data)) + 1000
    data[at:at + 50] = bytes(b ^ 0x5A for b in data[at:at + 50])
    path.write_bytes(bytes(data))


def _step_20_over_10(path: Path, runs: dict[str, Any]) -> None:
    path.write_bytes(runs["good"][20])


def _header_digit(path: Path, runs: dict[str, Any]) -> None:
    data = path.read_bytes()
    assert data.count(b'{"b": 1}') == 1
    path.write_bytes(data.replace(b'{"b": 1}', b'{"b": 2}'))


def _another_key(path: Path, runs: dict[str, Any]) -> None:
    shutil.copy(runs["other"], path)


def legacy_encode(snapshot: Any) -> bytes:
    """A snapshot in the first format (no version in the header, no step, key or digests)."""
    blobs: list[bytes] = []

    def tree(v: Any) -> Any:
        if isinstance(v, bytes):
            blobs.append(v)
            return {"b": len(blobs) - 1}
        if isinstance(v, tuple | list):
            return {"t" if isinstance(v, tuple) else "l": [tree(x) for x in v]}
        return {"v": v}

    header = json.dumps({"tree": tree(snapshot), "sizes": [len(b) for b in blobs]}).encode()
    return LEGACY_MAGIC + struct.pack("<Q", len(header)) + header + b"".join(blobs)


def _old_format(path: Path, runs: dict[str, Any]) -> None:
    path.write_bytes(legacy_encode(state_store.decode(path.read_bytes())))


CASES: dict[str, tuple[Callable[[Path, dict[str, Any]], None], str]] = {
    "flipped_live_bytes": (_flip_live, "digest mismatch (blob 0)"),
    "step_20_over_step_10": (_step_20_over_10, "holds step 20"),
    "header_digit": (_header_digit, "header digest mismatch"),
    "another_key": (_another_key, "holds the state of another key"),
    "old_format": (_old_format, "format 1, this version reads 2"),
}


@pytest.mark.parametrize("case", list(CASES))
def test_a_damaged_or_mismatched_snapshot_is_replayed_said_and_rewritten(
        case: str, runs: dict[str, Any], tmp_path: Path,
        capsys: pytest.CaptureFixture[str]) -> None:
    damage, why = CASES[case]
    state = tmp_path / "state"
    shutil.copytree(runs["warm"], state)
    path = _step(state / runs["key"], 10)
    damage(path, runs)
    assert path.read_bytes() != runs["good"][10]
    code, err = main_exit(_capture("10:12", tmp_path / "out", state), capsys)
    assert code == 0, err
    frames = _frames(tmp_path / "out")
    assert sorted(frames) == ["frame_00010.png", "frame_00011.png"]
    for name, rgb in frames.items():
        assert np.array_equal(rgb, runs["fresh"][name]), name
    lines = [line for line in err.splitlines() if line.startswith("state:")]
    assert lines == [f"state: step_10: {why}; replaying"], err
    assert "12 step(s) run from step 0" in err, err      # replayed, not loaded
    # rewritten as a clean run writes it, and valid: it reads back with its step and key
    assert path.read_bytes() == runs["good"][10]
    state_store.decode(path.read_bytes(), step=10, key=runs["key"])


def test_a_mismatched_snapshot_met_between_frames_is_stepped_over_and_rewritten(
        runs: dict[str, Any], tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Frames 10..19 with a snapshot every 5 steps start from step 10; at frame 15 another
    step's snapshot lies on disk: it is not restored, the step is run and the file rewritten."""
    state = tmp_path / "state"
    shutil.copytree(runs["warm"], state)
    path = _step(state / runs["key"], 15)
    path.write_bytes(runs["good"][10])
    code, err = main_exit(_capture("10:20", tmp_path / "out", state, "--state-every", "5"),
                          capsys)
    assert code == 0, err
    frames = _frames(tmp_path / "out")
    assert sorted(frames) == sorted(runs["fresh"])
    for name, rgb in runs["fresh"].items():
        assert np.array_equal(frames[name], rgb), name
    lines = [line for line in err.splitlines() if line.startswith("state:")]
    assert lines == ["state: step_15: holds step 10; replaying"], err
    state_store.decode(path.read_bytes(), step=15, key=runs["key"])
