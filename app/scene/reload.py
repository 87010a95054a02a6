"""Hot reload: the files a running scene was made from are watched, and a change applies at the
least cost, never at the price of the picture.

* **The scene file** is loaded and validated again (with the command line's overrides); a bad
  value keeps the last good scene and reports the one-line scene error. A good one goes through
  :func:`noisefx.scene.live.apply_config` (a uniform, one pass built again, or a new host).
* **A shader** (any file a pass's programs were compiled from, includes included): only the
  passes that use it are built again, with their programs compiled from the files. A compile
  error keeps the last good program drawing and reports ``file:line: message``; fixing the file
  recovers.
* **An asset** (a fire profile PNG, a sky gradient): the passes whose settings name it are built
  again; a bad image keeps the last good one and reports why.

Files are polled (modification time and size) at most every ``interval`` seconds: nothing to
install, and an editor's save-by-rename is seen like any write.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from noisefx.scene.config import SceneConfig
from noisefx.scene.host import SceneHost
from noisefx.scene.live import apply_config
from noisefx.schema.kinds import SceneError

Stamp = tuple[int, int] | None


def _stamp(path: Path) -> Stamp:
    try:
        st = path.stat()
    except OSError:
        return None
    return st.st_mtime_ns, st.st_size


@dataclass
class FileWatch:
    """Which of a set of files changed since the last look."""

    stamps: dict[Path, Stamp] = field(default_factory=dict)

    def watch(self, paths: Iterable[Path]) -> None:
        """Watch exactly ``paths`` (files already watched keep their last stamp)."""
        self.stamps = {p: self.stamps[p] if p in self.stamps else _stamp(p) for p in paths}

    def changed(self) -> set[Path]:
        out = set()
        for path, old in self.stamps.items():
            new = _stamp(path)
            if new != old:
                self.stamps[path] = new
                out.add(path)
        return out


def asset_paths(settings: Any) -> set[Path]:
    """Every file path in a section's values (asset keys, also inside tables)."""
    out: set[Path] = set()

    def walk(v: Any) -> None:
        if isinstance(v, Path):
            out.add(v.resolve())
        elif dataclasses.is_dataclass(v) and not isinstance(v, type):
            for f in dataclasses.fields(v):
                walk(getattr(v, f.name))
        elif isinstance(v, list | tuple):
            for x in v:
                walk(x)

    walk(settings)
    return out


def one_line(exc: BaseException) -> str:
    text = str(exc).strip().split("\n")[0] or type(exc).__name__
    return text if isinstance(exc, SceneError) else f"{type(exc).__name__}: {text}"


@dataclass
class Reloader:
    """Polls the files of a scene and applies their changes; :meth:`poll` once per frame.

    ``load`` reads and validates the scene file again (the demo's overrides included).
    ``messages`` gets every report (also printed by the caller); ``error`` is the last
    unresolved one (None once every file loads), for the panel.
    """

    source: Path | None
    load: Callable[[], SceneConfig]
    interval: float = 0.25
    watch: FileWatch = field(default_factory=FileWatch)
    error: str | None = None
    _stale: list[Any] = field(default_factory=list)       # evicted programs, not yet released
    _failed: dict[str, frozenset[Path]] = field(default_factory=dict)   # pass -> its files
    _last: float = 0.0

    def files(self, host: SceneHost) -> set[Path]:
        paths = {p for files in host.shader_files().values() for p in files}
        for files in self._failed.values():      # still watched: fixing them recovers
            paths |= files
        for settings in host.config.passes.values():
            paths |= asset_paths(settings)
        if self.source is not None:
            paths.add(self.source.resolve())
        return paths

    def start(self, host: SceneHost) -> None:
        self.watch.watch(self.files(host))

    def poll(self, host: SceneHost, now: float | None = None) -> tuple[SceneHost, list[str]]:
        """Apply what changed since the last poll; returns the host (maybe a new one) and
        what happened, one line each."""
        now = time.monotonic() if now is None else now
        if now - self._last < self.interval:
            return host, []
        self._last = now
        changed = self.watch.changed()
        if not changed:
            return host, []
        host, messages = self.apply(host, changed)
        self.watch.watch(self.files(host))
        return host, messages

    def apply(self, host: SceneHost, changed: set[Path]) -> tuple[SceneHost, list[str]]:
        messages: list[str] = []
        errors: list[str] = []
        if self.source is not None and self.source.resolve() in changed:
            try:
                config = self.load()
            except SceneError as exc:
                errors.append(f"scene not reloaded, keeping the last good one: {one_line(exc)}")
            else:
                try:
                    host, applied = apply_config(host, config)
                except Exception as exc:
                    errors.append(f"scene not applied: {one_line(exc)}")
                else:
                    messages.append(f"{self.source.name}: {applied.summary()}")
        shaders = host.shader_files()
        self._stale += host.res.shaders.evict(changed)
        for name, settings in host.config.passes.items():
            files = shaders.get(name, frozenset()) | self._failed.get(name, frozenset())
            if not (files & changed or asset_paths(settings) & changed or name in self._failed):
                continue
            try:
                host.rebuild_pass(name, settings)
            except Exception as exc:
                self._failed[name] = files
                errors.append(f"{name}: kept the last good build: {one_line(exc)}")
            else:
                self._failed.pop(name, None)
                what = ", ".join(sorted(p.name for p in changed))
                messages.append(f"{name} rebuilt ({what})")
        if not self._failed and self._stale:     # nothing draws with the old programs now
            host.res.release_objects(self._stale)
            self._stale = []
        self.error = errors[-1] if errors else None
        return host, messages + errors
