"""Simulation snapshots on disk (``capture --state-dir DIR``), for later shards and later runs.

A frame depends only on (scene, seed, frame index), so the state of a scene's simulations
after step ``k`` can be written once and restored by any later run instead of replaying ``k``
steps. A snapshot is valid only for what produced it, so it is filed under a key:

* the scene's content as validated, minus what no simulation sees (the camera, and the output
  keys ``render.size``, ``render.scale``, ``render.upscaler``, ``render.background``,
  ``render.exposure``, ``render.snapshot_every``, ``render.snapshot_memory_mb``);
  asset files (a fire profile PNG) count by their bytes, not their path;
* the code a simulation can run (:func:`code_files`): every ``.py`` file of the package but the
  uses above the scene (:data:`NOT_SIM_CODE`: editing the CLI or the capture keeps the
  snapshots), every file under ``glsl/``, and the modules of the pass plugins named in
  ``NOISEFX_PASS_MODULES``;
* the GL renderer and version (another driver's float results differ, so its states would not
  equal a replay there).

Files are ``DIR/<key>/step_<k>.state``, each written atomically (:mod:`noisefx.atomic`), so an
interrupted run leaves only whole snapshots. The format (:data:`FORMAT`): a magic line with the
format's number, the header's length and its BLAKE2b-256 digest, a JSON header, the bytes blobs.
The header holds the format, the step, the key, the snapshot's structure (tuples, lists, None,
numbers, strings, bytes) and each blob's size and BLAKE2b-256 digest: never pickle, so a shared
folder cannot run code. Every one of these is checked on load (:func:`decode`): a file that is
damaged (a flipped byte anywhere, truncated, padded), of another format, step or key is never
used; the store says so in one line (``state: step_10: digest mismatch (blob 0); replaying``),
and the step is computed again and its file rewritten.
"""

from __future__ import annotations

import dataclasses
import hashlib
import importlib.util
import json
import os
import re
import struct
from collections.abc import Callable, Iterator, Sequence
from functools import cache
from pathlib import Path
from typing import Any

from noisefx.atomic import write_atomic
from noisefx.paths import GLSL_ROOT
from noisefx.scene.registry import ENV_MODULES

FORMAT = 2
_PREFIX = b"noisefx-state "
MAGIC = _PREFIX + str(FORMAT).encode() + b"\n"
_LENGTH = struct.Struct("<Q")
_DIGEST = 32                              # bytes of a BLAKE2b digest here
_HEAD = len(MAGIC) + _LENGTH.size + _DIGEST
NOT_SIM_CODE = frozenset({"cli", "capture", "demo", "analysis", "testing", "__main__.py",
                          "glsl", "assets"})
OUTPUT_ONLY = frozenset({"size", "scale", "upscaler", "background", "exposure",
                         "snapshot_every", "snapshot_memory_mb"})
_NAME = re.compile(r"step_(\d{9})\.state")
Note = Callable[[str], None]


class StateError(Exception):
    """The state folder cannot be used (not a folder, not writable): one line."""


class StateFileError(ValueError):
    """A state file that is not whole, or not the snapshot asked for; ``str()`` says why in a
    few words (``digest mismatch (blob 0)``, ``holds step 20``)."""


def _blake(data: bytes) -> bytes:
    return hashlib.blake2b(data, digest_size=_DIGEST).digest()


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


def _is_sim_code(rel: Path) -> bool:
    """Whether the package's module ``rel`` counts: all but the uses above the scene (the
    studies count: the tuner's cache is keyed by :func:`scene_key` too)."""
    return rel.parts[0] not in NOT_SIM_CODE and "__pycache__" not in rel.parts


def _plugin_files(plugins: str) -> Iterator[tuple[Path, Path]]:
    """(root, file) of each module named in ``plugins`` (comma-separated), a package's every
    ``.py`` file; names that cannot be found are left to the registry."""
    for name in filter(None, (m.strip() for m in plugins.split(","))):
        try:
            spec = importlib.util.find_spec(name)
        except (ImportError, ValueError):
            continue
        if spec is None:
            continue
        if spec.submodule_search_locations:
            for folder in map(Path, spec.submodule_search_locations):
                yield from ((folder.parent, p) for p in sorted(folder.rglob("*.py"))
                            if "__pycache__" not in p.parts)
        elif spec.origin and Path(spec.origin).is_file():
            yield Path(spec.origin).parent, Path(spec.origin)


def code_files(plugins: str) -> list[tuple[Path, Path]]:
    """(root, file) of everything :func:`code_digest` covers, in its order: the package's
    modules but :data:`NOT_SIM_CODE`, every file under ``glsl/``, the modules of the pass
    plugins ``plugins`` (as ``NOISEFX_PASS_MODULES``)."""
    package = Path(__file__).resolve().parents[1]
    modules = [(package, p) for p in sorted(package.rglob("*.py"))
               if _is_sim_code(p.relative_to(package))]
    shaders = [(GLSL_ROOT, p) for p in sorted(GLSL_ROOT.rglob("*")) if p.is_file()]
    return [*modules, *shaders, *_plugin_files(plugins)]


@cache
def _digest(plugins: str) -> str:
    h = hashlib.sha256()
    for root, path in code_files(plugins):     # names relative: a copy elsewhere keys the same
        h.update(path.relative_to(root).as_posix().encode() + b"\0")
        h.update(_LENGTH.pack(path.stat().st_size) + path.read_bytes())
    return h.hexdigest()


def code_digest() -> str:
    """sha256 over the names and bytes of :func:`code_files` (the pass plugins of
    ``NOISEFX_PASS_MODULES`` as set now); computed once per process and plugin list."""
    return _digest(os.environ.get(ENV_MODULES, ""))


def clear_code_digest() -> None:
    """Forget the digests computed (the code changed on disk: tests)."""
    _digest.cache_clear()


def scene_key(config: Any, renderer: str) -> str:
    """The key a scene's snapshots are filed under (see the module docstring)."""
    render = {k: v for k, v in _canonical(config.render).items() if k not in OUTPUT_ONLY}
    content = {"render": render, "light": _canonical(config.light),
               "passes": {name: _canonical(s) for name, s in config.passes.items()},
               "code": code_digest(), "renderer": renderer}
    text = json.dumps(content, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:24]


# -- the file format -----------------------------------------------------------------------

def encode(snapshot: Any, step: int, key: str) -> bytes:
    """``snapshot`` (tuples, lists, None, bool/int/float/str, bytes) of ``step`` under ``key``
    as one byte string (the module docstring's format)."""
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

    structure = tree(snapshot)
    header = json.dumps({"format": FORMAT, "step": step, "key": key, "tree": structure,
                         "blobs": [[len(b), _blake(b).hex()] for b in blobs]}).encode()
    return MAGIC + _LENGTH.pack(len(header)) + _blake(header) + header + b"".join(blobs)


def _header_bytes(data: bytes) -> bytes:
    """The header of ``data``, its magic line, length and digest checked."""
    if not data:
        raise StateFileError("empty file")
    line = data[:len(_PREFIX) + 8].partition(b"\n")
    if not line[0].startswith(_PREFIX) or not line[1]:
        raise StateFileError("not a noisefx state file")
    version = line[0][len(_PREFIX):]
    if version != str(FORMAT).encode():
        shown = version.decode() if version.isdigit() else "unknown"
        raise StateFileError(f"format {shown}, this version reads {FORMAT}")
    if len(data) < _HEAD:
        raise StateFileError("truncated")
    (n,) = _LENGTH.unpack_from(data, len(MAGIC))
    header = data[_HEAD:_HEAD + n]
    if len(header) < n:
        raise StateFileError("truncated")
    if _blake(header) != data[len(MAGIC) + _LENGTH.size:_HEAD]:
        raise StateFileError("header digest mismatch")
    return header


def _field(header: dict[str, Any], name: str, kind: type) -> Any:
    value = header.get(name)
    if not isinstance(value, kind) or (kind is int and isinstance(value, bool)):
        raise StateFileError(f"header: {name} is not {'a list' if kind is list else kind.__name__}")
    return value


def _parse(raw: bytes) -> dict[str, Any]:
    """The header's JSON, its fields' types checked (not the tree: :func:`_tree` does)."""
    try:
        header = json.loads(raw)
    except (ValueError, RecursionError):
        raise StateFileError("header does not parse") from None
    if not isinstance(header, dict):
        raise StateFileError("header does not parse")
    if _field(header, "format", int) != FORMAT:
        raise StateFileError(f"header: format {header['format']}, this version reads {FORMAT}")
    _field(header, "step", int)
    _field(header, "key", str)
    for entry in _field(header, "blobs", list):
        if not (isinstance(entry, list) and len(entry) == 2 and isinstance(entry[0], int)
                and not isinstance(entry[0], bool) and entry[0] >= 0
                and isinstance(entry[1], str) and re.fullmatch("[0-9a-f]{64}", entry[1])):
            raise StateFileError("header: a blob is not [size, digest]")
    _field(header, "tree", dict)
    return header


def _blobs(header: dict[str, Any], body: memoryview) -> list[bytes]:
    """The blobs in ``body`` (all that follows the header), each size and digest checked."""
    sizes = [size for size, _ in header["blobs"]]
    if sum(sizes) != len(body):
        raise StateFileError("truncated" if sum(sizes) > len(body) else "padded")
    blobs, at = [], 0
    for i, (size, digest) in enumerate(header["blobs"]):
        blob = bytes(body[at:at + size])
        if _blake(blob).hex() != digest:
            raise StateFileError(f"digest mismatch (blob {i})")
        blobs.append(blob)
        at += size
    return blobs


def _tree(node: Any, blobs: list[bytes], used: set[int]) -> Any:
    """The value a header's tree node describes (StateFileError if it is not one)."""
    if not isinstance(node, dict) or len(node) != 1:
        raise StateFileError("header: a tree node is not one {kind: value}")
    ((kind, value),) = node.items()
    if kind == "b" and isinstance(value, int) and not isinstance(value, bool) \
            and 0 <= value < len(blobs) and value not in used:
        used.add(value)
        return blobs[value]
    if kind in ("t", "l") and isinstance(value, list):
        items = [_tree(x, blobs, used) for x in value]
        return tuple(items) if kind == "t" else items
    if kind == "v" and (value is None or isinstance(value, bool | int | float | str)):
        return value
    raise StateFileError(f"header: a tree node {kind!r} is not a snapshot's")


def decode(data: bytes, step: int | None = None, key: str | None = None) -> Any:
    """The snapshot :func:`encode` wrote, every digest and field checked, and its step and key
    when given (:class:`StateFileError`, a ValueError, when ``data`` is not that, whole)."""
    raw = _header_bytes(data)
    header = _parse(raw)
    if step is not None and header["step"] != step:
        raise StateFileError(f"holds step {header['step']}")
    if key is not None and header["key"] != key:
        raise StateFileError("holds the state of another key")
    blobs = _blobs(header, memoryview(data)[_HEAD + len(raw):])
    used: set[int] = set()
    try:
        value = _tree(header["tree"], blobs, used)
    except RecursionError:
        raise StateFileError("header does not parse") from None
    if len(used) != len(blobs):
        raise StateFileError("header: a blob is not in the tree")
    return value


# -- the store -------------------------------------------------------------------------------

@dataclasses.dataclass
class StateStore:
    """Snapshots of one scene (its key) in ``root``; counts what it read and wrote, and says
    each file it found damaged or mismatched to ``on_note`` (one line) and in :attr:`notes`."""

    root: Path
    key: str
    on_note: Note | None = None
    loaded: int = 0     # snapshots restored from disk
    saved: int = 0      # snapshots written
    damaged: set[int] = dataclasses.field(default_factory=set)   # files not to use
    whole: set[int] = dataclasses.field(default_factory=set)     # files read back whole
    notes: list[str] = dataclasses.field(default_factory=list)

    @property
    def folder(self) -> Path:
        """The key's folder of snapshots."""
        return self.root / self.key

    def steps(self) -> list[int]:
        """The steps with a snapshot on disk, ascending."""
        if not self.folder.is_dir():
            return []
        return sorted(int(m[1]) for p in self.folder.iterdir()
                      if (m := _NAME.fullmatch(p.name)))

    def path(self, step: int) -> Path:
        """The file of ``step``'s snapshot."""
        return self.folder / f"step_{step:09d}.state"

    def read(self, step: int) -> list[Any]:
        """The snapshots (one per simulation) of ``step`` on disk, every check passed
        (StateFileError when not; OSError when it cannot be read)."""
        snaps = decode(self.path(step).read_bytes(), step=step, key=self.key)
        if not isinstance(snaps, list):
            raise StateFileError("holds no list of snapshots")
        return snaps

    def reject(self, step: int, why: str, then: str = "replaying") -> None:
        """``step``'s file is not to be used (``why``): said in one line, rewritten when the
        step is saved."""
        self.damaged.add(step)
        self.whole.discard(step)
        line = f"state: step_{step}: {why}; {then}"
        self.notes.append(line)
        if self.on_note is not None:
            self.on_note(line)

    def _check(self, step: int, then: str) -> list[Any] | None:
        """``step``'s snapshots if its file is whole, else None (rejected, said)."""
        try:
            snaps = self.read(step)
        except StateFileError as exc:
            self.reject(step, str(exc), then)
        except OSError as exc:
            self.reject(step, f"cannot be read ({exc.strerror or exc})", then)
        else:
            self.whole.add(step)
            return snaps
        return None

    def load_best(self, lo: int, hi: int) -> tuple[int, list[Any]] | None:
        """The latest whole snapshot with ``lo < step <= hi``, or None; each file passed over as
        damaged or mismatched is said once."""
        for step in reversed([s for s in self.steps() if lo < s <= hi]):
            if step in self.damaged:
                continue
            snaps = self._check(step, "replaying")
            if snaps is not None:
                self.loaded += 1
                return step, snaps
        return None

    def save(self, step: int, snapshots: Sequence[Any]) -> None:
        """Write the snapshot of ``step`` unless a whole one is there (any run's snapshot of a
        step is the same); a damaged or mismatched file there is said and rewritten."""
        path = self.path(step)
        if step in self.whole:
            return
        if step not in self.damaged and path.exists() \
                and self._check(step, "rewritten") is not None:
            return
        data = encode(list(snapshots), step, self.key)
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
            write_atomic(path, lambda tmp: tmp.write_bytes(data))
        except OSError as exc:
            raise StateError(f"cannot write {path}: {exc.strerror or exc}") from None
        self.damaged.discard(step)
        self.whole.add(step)
        self.saved += 1


def open_store(root: Path, config: Any, renderer: str, on_note: Note | None = None) -> StateStore:
    """The store of ``config``'s snapshots under ``root`` (created when first written);
    ``on_note`` gets the line of each damaged or mismatched file it meets."""
    if root.exists() and not root.is_dir():
        raise StateError(f"--state-dir {root} exists and is not a folder")
    return StateStore(root, scene_key(config, renderer), on_note)
