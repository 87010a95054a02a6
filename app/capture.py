"""Headless frame capture: render frames of a scene and write them as PNGs, atomically.

Each PNG is written to a temporary file in the output folder and renamed into place, with
SIGINT/SIGTERM held off for those few milliseconds (:mod:`noisefx.atomic`), so an interrupted
run (Ctrl-C, ``timeout``, a scheduler's SIGTERM: :func:`terminate_as_interrupt`) leaves only
complete ``frame_NNNNN.png`` files and no temporary ones. The output folder is created only
after the scene validated and a context exists. ``stats_path`` gets the frame statistics of
every frame written (also when interrupted).
"""

from __future__ import annotations

import contextlib
import json
import signal
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from noisefx.atomic import write_atomic, write_png_atomic
from noisefx.gl.context import create_headless
from noisefx.scene.config import SceneConfig
from noisefx.scene.host import SceneHost

Progress = Callable[[int, int, Path], None]  # (done, total, last written path)
class CaptureError(Exception):
    """The output cannot be written (a file in the way, no permission, disk full): one line."""


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised like Ctrl-C so every cleanup path runs."""


@dataclass(frozen=True)
class CaptureResult:
    paths: list[Path]
    seconds: float
    backend: str
    renderer: str
    size: tuple[int, int]
    stats: list[dict[str, Any]] = field(default_factory=list)


def frame_name(index: int) -> str:
    """File name of frame ``index``: ``frame_00042.png``."""
    return f"frame_{index:05d}.png"


def write_json_atomic(path: Path, data: object) -> None:
    write_atomic(path, lambda tmp: tmp.write_text(json.dumps(data, indent=1) + "\n"))


@contextlib.contextmanager
def terminate_as_interrupt() -> Iterator[None]:
    """Within the block SIGTERM raises :class:`Terminated` (a KeyboardInterrupt)."""

    def handler(signum: int, frame: object) -> None:
        raise Terminated()

    try:
        previous = signal.signal(signal.SIGTERM, handler)
    except ValueError:      # not the main thread: leave signals alone
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _make_folder(out_dir: Path) -> None:
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise CaptureError(f"cannot create the output folder {out_dir}: "
                           f"{exc.strerror or exc}") from None
    if not out_dir.is_dir():
        raise CaptureError(f"{out_dir} exists and is not a folder")


def capture(config: SceneConfig, frames: Sequence[int], out_dir: Path, backend: str = "auto",
            progress: Progress | None = None, stats_path: Path | None = None) -> CaptureResult:
    """Render ``frames`` of ``config`` headless and write one PNG per frame into ``out_dir``."""
    gl = create_headless(backend)
    stats: list[dict[str, Any]] = []
    try:
        host = SceneHost(gl.ctx, config)
        host.collect_stats = stats_path is not None
        _make_folder(out_dir)
        start = time.perf_counter()
        paths = []
        try:
            for n, index in enumerate(frames, start=1):
                host.frame(index)
                path = out_dir / frame_name(index)
                try:
                    write_png_atomic(path, host.read_rgb())
                except OSError as exc:
                    raise CaptureError(f"cannot write {path}: {exc.strerror or exc}") from None
                paths.append(path)
                if host.stats is not None:
                    stats.append(host.stats.as_json())
                if progress:
                    progress(n, len(frames), path)
        finally:
            if stats_path is not None:
                _write_stats(stats_path, config, gl.renderer, stats)
        elapsed = time.perf_counter() - start
        result = CaptureResult(paths, elapsed, gl.backend, gl.renderer, host.size, stats)
        host.release()
        return result
    finally:
        gl.release()


def _write_stats(path: Path, config: SceneConfig, renderer: str,
                 frames: list[dict[str, Any]]) -> None:
    data = {"scene": str(config.source), "renderer": renderer,
            "size": list(config.render.size), "frames": frames}
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        write_json_atomic(path, data)
    except OSError as exc:
        raise CaptureError(f"cannot write {path}: {exc.strerror or exc}") from None
