"""Simulation snapshots on disk (``capture --state-dir DIR``), for later shards and later runs.

A frame depends only on (scene, seed, frame index), so the state of a scene's simulations
after step ``k`` can be written once and restored by any later run instead of replaying ``k``
steps. A snapshot is valid only for what produced it, so it is filed under a key:

* the scene's content as validated, minus what no simulation sees (the camera, and the output
  keys ``render.size``, ``render.background``, ``render.exposure``, ``render.snapshot_every``,
  ``render.snapshot_memory_mb``);
  asset files (a fire profile PNG) count by their bytes, not their path;
* the code a simulation can run: the ``.py`` files of the layers up to the scene
  (:data:`SIM_CODE`) and every shader (editing the CLI or the capture keeps the snapshots);
* the GL renderer and version (another driver's float results differ, so its states would not
  equal a replay there).

Files are ``DIR/<key>/step_<k>.state``, each written atomically (a temporary file, then a
rename), so an interrupted run leaves only whole snapshots; a file that does not read back
(truncated by hand, another format) is ignored like a missing one. The format is a magic line,
a JSON header describing the snapshot's structure (tuples, lists, None, numbers, strings,
bytes) and the bytes blobs after it: never pickle, so a shared folder cannot run code.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import re
import struct
from collections.abc import Sequence
from functools import cache
from pathlib import Path
from typing import Any

from noisefx.atomic import write_atomic
from noisefx.paths import GLSL_ROOT

MAGIC = b"noisefx-state 1\n"
SIM_CODE = ("schema", "gl", "noise", "passes", "effects", "scene")
OUTPUT_ONLY = frozenset({"size", "background", "exposure", "snapshot_every",
                         "snapshot_memory_mb"})
_NAME = re.compile(r"step_(\d{9})\.state")


class StateError(Exception):
    """The state folder cannot be used (not a folder, not writable): one line."""


def _canonical(value: Any) -> Any:
    """A JSON-able form of a validated scene value (asset paths by their content)."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: _canonical(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, Path):
        return {"asset": hashlib.sha256(value.read_bytes()).hexdigest()}
    if isinstance(value, dict):
        return {str(k): _canonical(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_canonical(v) for v in value]
    if isinstance(value, float):
        return repr(value)
    if value is None or isinstance(value, bool | int | str):
        return value
    return repr(value)


@cache
def code_digest() -> str:
    """sha256 over the simulations' Python sources and every shader (names and bytes)."""
    h = hashlib.sha256()
    package = Path(__file__).resolve().parents[1]
    files = [*((package, p) for sub in SIM_CODE for p in (package / sub).rglob("*.py")),
             *((GLSL_ROOT, p) for p in GLSL_ROOT.rglob("*") if p.is_file())]
    for root, path in sorted(files, key=lambda rp: (str(rp[0]), str(rp[1]))):
        h.update(str(path.relative_to(root)).encode() + b"\0" + path.read_bytes())
    return h.hexdigest()


def scene_key(config: Any, renderer: str) -> str:
    """The key a scene's snapshots are filed under (see the module docstring)."""
    render = {k: v for k, v in _canonical(config.render).items() if k not in OUTPUT_ONLY}
    content = {"render": render, "light": _canonical(config.light),
               "passes": {name: _canonical(s) for name, s in config.passes.items()},
               "code": code_digest(), "renderer": renderer}
    text = json.dumps(content, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:24]


# -- the file format -----------------------------------------------------------------------

def encode(snapshot: Any) -> bytes:
    """``snapshot`` (tuples, lists, None, bool/int/float/str, bytes) as one byte string."""
    blobs: list[bytes] = []

    def tree(v: Any) -> Any:
        if isinstance(v, bytes | bytearray | memoryview):
            blobs.append(bytes(v))
            return {"b": len(blobs) - 1}
        if isinstance(v, tuple):
            return {"t": [tree(x) for x in v]}
        if isinstance(v, list):
            return {"l": [tree(x) for x in v]}
        if v is None or isinstance(v, bool | int | float | str):
            return {"v": v}
        raise TypeError(f"a snapshot holds a {type(v).__name__}, which cannot be saved")

    header = json.dumps({"tree": tree(snapshot), "sizes": [len(b) for b in blobs]}).encode()
    return MAGIC + struct.pack("<Q", len(header)) + header + b"".join(blobs)


def decode(data: bytes) -> Any:
    """The snapshot :func:`encode` wrote (ValueError when ``data`` is not one, whole)."""
    if not data.startswith(MAGIC) or len(data) < len(MAGIC) + 8:
        raise ValueError("not a noisefx state file")
    at = len(MAGIC)
    (n,) = struct.unpack_from("<Q", data, at)
    at += 8
    try:
        header = json.loads(data[at:at + n])
    except (ValueError, UnicodeDecodeError):
        raise ValueError("a damaged state header") from None
    at += n
    blobs = []
    for size in header["sizes"]:
        blobs.append(data[at:at + size])
        at += size
    if at != len(data):
        raise ValueError("a truncated or padded state file")

    def value(node: dict[str, Any]) -> Any:
        if "b" in node:
            return blobs[node["b"]]
        if "t" in node:
            return tuple(value(x) for x in node["t"])
        if "l" in node:
            return [value(x) for x in node["l"]]
        return node["v"]

    return value(header["tree"])


# -- the store -------------------------------------------------------------------------------

@dataclasses.dataclass
class StateStore:
    """Snapshots of one scene (its key) in ``root``; counts what it read and wrote."""

    root: Path
    key: str
    loaded: int = 0     # snapshots restored from disk
    saved: int = 0      # snapshots written
    damaged: set[int] = dataclasses.field(default_factory=set)   # unreadable files seen

    @property
    def folder(self) -> Path:
        return self.root / self.key

    def steps(self) -> list[int]:
        """The steps with a snapshot on disk, ascending."""
        if not self.folder.is_dir():
            return []
        return sorted(int(m[1]) for p in self.folder.iterdir()
                      if (m := _NAME.fullmatch(p.name)))

    def path(self, step: int) -> Path:
        return self.folder / f"step_{step:09d}.state"

    def load_best(self, lo: int, hi: int) -> tuple[int, list[Any]] | None:
        """The latest readable snapshot with ``lo < step <= hi``, or None."""
        for step in reversed([s for s in self.steps() if lo < s <= hi]):
            try:
                snaps = decode(self.path(step).read_bytes())
            except (OSError, ValueError, KeyError, TypeError, struct.error):
                self.damaged.add(step)   # as if missing; rewritten when reached
                continue
            if isinstance(snaps, list):
                self.loaded += 1
                return step, snaps
        return None

    def save(self, step: int, snapshots: Sequence[Any]) -> None:
        """Write the snapshot of ``step`` unless a readable one is there (any run's snapshot of
        a step is the same)."""
        path = self.path(step)
        if path.exists() and step not in self.damaged:
            return
        self.damaged.discard(step)
        data = encode(list(snapshots))
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
            write_atomic(path, lambda tmp: tmp.write_bytes(data))
        except OSError as exc:
            raise StateError(f"cannot write {path}: {exc.strerror or exc}") from None
        self.saved += 1


def open_store(root: Path, config: Any, renderer: str) -> StateStore:
    """The store of ``config``'s snapshots under ``root`` (created when first written)."""
    if root.exists() and not root.is_dir():
        raise StateError(f"--state-dir {root} exists and is not a folder")
    return StateStore(root, scene_key(config, renderer))
