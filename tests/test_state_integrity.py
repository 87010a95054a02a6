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

from noisefx.capture import capture
from noisefx.cli.main import main
from noisefx.scene import state_store
from noisefx.scene.loader import load_scene
from noisefx.scene.overrides import apply_sets, with_overrides
from noisefx.scene.simulation import Stepper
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


def test_the_python_api_says_it_too(runs: dict[str, Any], tmp_path: Path) -> None:
    """``capture(..., on_state=)`` gets the line as it happens; the result keeps them."""
    state = tmp_path / "state"
    shutil.copytree(runs["warm"], state)
    _step_20_over_10(_step(state / runs["key"], 10), runs)
    config = apply_sets(with_overrides(load_scene("particles"), size=(32, 18)),
                        ["particles.count=2000"])
    lines: list[str] = []
    result = capture(config, range(10, 12), tmp_path / "out", state_dir=state,
                     on_state=lines.append)
    assert result.state_notes == tuple(lines) == ("state: step_10: holds step 20; replaying",)
    assert result.loaded is None and result.steps == 12
    for name, rgb in _frames(tmp_path / "out").items():
        assert np.array_equal(rgb, runs["fresh"][name]), name
    assert _step(state / runs["key"], 10).read_bytes() == runs["good"][10]


# -- the format and the store, without GL -----------------------------------------------------

SNAP = [(b"\x00\x01" * 12, None), [1, 2.5, "x", True, b"\xff" * 9], b""]
KEY = "0123456789abcdef01234567"


def test_a_snapshot_reads_back_with_its_step_and_key() -> None:
    data = state_store.encode(SNAP, 7, KEY)
    assert state_store.decode(data, step=7, key=KEY) == SNAP
    assert state_store.decode(data) == SNAP
    with pytest.raises(state_store.StateFileError, match=r"^holds step 7$"):
        state_store.decode(data, step=8, key=KEY)
    with pytest.raises(state_store.StateFileError, match=r"^holds the state of another key$"):
        state_store.decode(data, step=7, key="f" * 24)


def test_no_byte_of_a_file_changes_unseen() -> None:
    """Every byte flipped, every truncation and one byte appended: refused, with a reason
    (a StateFileError, never another exception, never the snapshot)."""
    data = state_store.encode(SNAP, 7, KEY)
    variants = [data[:i] + bytes([data[i] ^ bit]) + data[i + 1:]
                for i in range(len(data)) for bit in (0x01, 0x80)]
    variants += [data[:i] for i in range(len(data))] + [data + b"\x00"]
    reasons = set()
    for bad in variants:
        with pytest.raises(state_store.StateFileError) as info:
            state_store.decode(bad, step=7, key=KEY)
        reasons.add(str(info.value))
    assert {"empty file", "truncated", "padded", "header digest mismatch",
            "digest mismatch (blob 0)", "digest mismatch (blob 1)"} <= reasons, reasons


def _sealed(header: Any, blobs: bytes = b"") -> bytes:
    """A file whose header is ``header`` (JSON text or a value) with a right digest."""
    raw = header.encode() if isinstance(header, str) else json.dumps(header).encode()
    digest = state_store._blake(raw)
    return state_store.MAGIC + struct.pack("<Q", len(raw)) + digest + raw + blobs


def _header(**change: Any) -> dict[str, Any]:
    blob = b"abc"
    base = {"format": 2, "step": 7, "key": KEY, "tree": {"l": [{"b": 0}]},
            "blobs": [[len(blob), state_store._blake(blob).hex()]]}
    return {**base, **change}


BAD_HEADERS: list[tuple[Any, str]] = [
    ("{", "header does not parse"),
    ("[" * 100000 + "]" * 100000, "header does not parse"),
    ([1, 2], "header does not parse"),
    (_header(format="2"), "header: format is not int"),
    (_header(format=3), "header: format 3, this version reads 2"),
    (_header(step="7"), "header: step is not int"),
    (_header(step=True), "header: step is not int"),
    (_header(key=5), "header: key is not str"),
    (_header(blobs={"0": 3}), "header: blobs is not a list"),
    (_header(blobs=[[3]]), "header: a blob is not [size, digest]"),
    (_header(blobs=[[-3, "0" * 64]]), "header: a blob is not [size, digest]"),
    (_header(blobs=[[3, "xyz"]]), "header: a blob is not [size, digest]"),
    (_header(tree=None), "header: tree is not dict"),
    (_header(tree={"b": 1}), "header: a tree node 'b' is not a snapshot's"),
    (_header(tree={"l": [{"b": 0}, {"b": 0}]}), "header: a tree node 'b' is not a snapshot's"),
    (_header(tree={"l": {"b": 0}}), "header: a tree node 'l' is not a snapshot's"),
    (_header(tree={"v": {"a": 1}}), "header: a tree node 'v' is not a snapshot's"),
    (_header(tree={"b": 0, "v": 1}), "header: a tree node is not one {kind: value}"),
    (_header(tree={"l": []}), "header: a blob is not in the tree"),
    (_header(tree={"l": [{"v": 1}] * 1}) | {"blobs": []}, "padded"),
]


@pytest.mark.parametrize("header, why", BAD_HEADERS, ids=[w for _, w in BAD_HEADERS])
def test_a_header_with_a_right_digest_and_wrong_fields_is_refused(header: Any, why: str) -> None:
    with pytest.raises(state_store.StateFileError) as info:
        state_store.decode(_sealed(header, b"abc"), step=7, key=KEY)
    assert str(info.value) == why


@pytest.mark.parametrize("data, why", [
    (b"", "empty file"), (b"PK\x03\x04" + b"\x00" * 80, "not a noisefx state file"),
    (b"noisefx-state 1\n" + b"\x00" * 80, "format 1, this version reads 2"),
    (b"noisefx-state x\n" + b"\x00" * 80, "format unknown, this version reads 2"),
    (state_store.MAGIC + b"\x00" * 5, "truncated"),
])
def test_a_file_of_another_kind_or_format_is_refused(data: bytes, why: str) -> None:
    with pytest.raises(state_store.StateFileError) as info:
        state_store.decode(data)
    assert str(info.value) == why
    assert state_store.MAGIC.startswith(b"noisefx-state 2\n")


def test_an_old_format_file_is_refused() -> None:
    with pytest.raises(state_store.StateFileError, match=r"^format 1, this version reads 2$"):
        state_store.decode(legacy_encode(SNAP))


def _store(root: Path, lines: list[str]) -> state_store.StateStore:
    return state_store.StateStore(root, KEY, lines.append)


def test_the_store_says_a_bad_file_once_never_uses_it_and_rewrites_it(tmp_path: Path) -> None:
    _store(tmp_path, []).save(5, SNAP)
    path = tmp_path / KEY / "step_000000005.state"
    good = path.read_bytes()
    path.write_bytes(good[:-1] + bytes([good[-1] ^ 1]))
    lines: list[str] = []
    store = _store(tmp_path, lines)
    assert store.load_best(0, 9) is None and store.load_best(0, 9) is None
    assert lines == store.notes == ["state: step_5: digest mismatch (blob 1); replaying"]
    store.save(5, SNAP)
    assert path.read_bytes() == good and store.saved == 1
    assert sorted(p.name for p in (tmp_path / KEY).iterdir()) == [path.name]   # no temporary
    assert store.load_best(0, 9) == (5, SNAP) and lines == store.notes and len(lines) == 1


def test_the_store_rewrites_a_bad_file_it_only_writes_and_keeps_a_whole_one(
        tmp_path: Path) -> None:
    _store(tmp_path, []).save(5, SNAP)
    path = tmp_path / KEY / "step_000000005.state"
    good = path.read_bytes()
    path.write_bytes(state_store.encode(SNAP, 6, KEY))
    lines: list[str] = []
    store = _store(tmp_path, lines)
    store.save(5, SNAP)
    assert lines == ["state: step_5: holds step 6; rewritten"]
    assert path.read_bytes() == good and store.saved == 1
    before = path.stat()
    again = _store(tmp_path, lines)
    again.save(5, SNAP)                        # whole: left as it is
    assert again.saved == 0 and len(lines) == 1
    assert (path.stat().st_ino, path.stat().st_mtime_ns) == (before.st_ino, before.st_mtime_ns)


class _Chain:
    """A CPU simulation whose state hashes every step it took (its snapshot: those bytes)."""

    def __init__(self) -> None:
        self.state = b""

    def reset(self, seed: int) -> None:
        self.state = seed.to_bytes(8, "little")

    def step(self, step: Any) -> None:
        self.state = state_store._blake(self.state + step.index.to_bytes(8, "little"))

    def snapshot(self) -> Any:
        return (self.state,)

    def restore(self, snapshot: Any) -> None:
        (self.state,) = snapshot


def _stepper(root: Path, lines: list[str], sims: int = 1) -> Stepper:
    return Stepper([(_Chain(), 3 + i) for i in range(sims)], 1 / 30, store=_store(root, lines),
                   disk_every=5)


@pytest.mark.parametrize("case", ["flipped", "another_step", "another_key", "other_sims",
                                  "unfit"])
def test_a_stepper_never_restores_a_bad_snapshot(case: str, tmp_path: Path) -> None:
    """The state of step 10 equals a run without a store, whatever lies in step 10's file."""
    fresh = _stepper(tmp_path / "none", [])
    fresh.store = None
    fresh.advance_to(10)
    warm = _stepper(tmp_path, [])
    warm.advance_to(10)                         # writes steps 5 and 10
    path = tmp_path / KEY / "step_000000010.state"
    good = path.read_bytes()
    if case == "flipped":
        path.write_bytes(good[:-3] + b"xyz")
    elif case == "another_step":
        shutil.copy(tmp_path / KEY / "step_000000005.state", path)
    elif case == "another_key":
        path.write_bytes(state_store.encode([(b"?" * 32,)], 10, "f" * 24))
    elif case == "other_sims":
        path.write_bytes(state_store.encode([(b"?" * 32,), (b"?" * 32,)], 10, KEY))
    else:                                       # restore() raises: not this simulation's
        path.write_bytes(state_store.encode([(b"?" * 32, b"?")], 10, KEY))
    lines: list[str] = []
    again = _stepper(tmp_path, lines)
    report = again.advance_to(10)
    assert again.sims[0][0].state == fresh.sims[0][0].state
    assert report.loaded == 5 and report.steps == 5        # from step 5, not the bad 10
    assert len(lines) == 1 and lines[0].startswith("state: step_10: ") and \
        lines[0].endswith("; replaying"), lines
    assert path.read_bytes() == good


def test_quiet_still_says_a_damaged_snapshot(runs: dict[str, Any], tmp_path: Path,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    """--quiet silences progress and the summary, not what was mended: the state line stays
    the one line on stderr."""
    state = tmp_path / "state"
    shutil.copytree(runs["warm"], state)
    path = _step(state / runs["key"], 10)
    _flip_live(path, runs)
    code, err = main_exit([*_capture("10:11", tmp_path / "out", state), "--quiet"], capsys)
    assert code == 0, err
    assert err.splitlines() == ["state: step_10: digest mismatch (blob 0); replaying"], err
