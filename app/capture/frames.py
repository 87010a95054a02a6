"""Headless frame capture: render frames of a scene and write them as PNGs, atomically.

Each PNG is written to a temporary file in the output folder and renamed into place, with
SIGINT/SIGTERM held off for those few milliseconds (:mod:`noisefx.atomic`), so an interrupted
run (Ctrl-C, ``timeout``, a scheduler's SIGTERM: :func:`terminate_as_interrupt`) leaves only
complete ``frame_NNNNN.png`` files and no temporary ones. The output folder is created only
after the scene validated and a context exists. ``stats_path`` gets the frame statistics of
every frame written (also when interrupted).

Frames are named by their index, so the shards ``A:B`` of a run write disjoint files that
together are the whole run. Before the first frame the simulations are replayed to it (with
progress); with a :class:`~noisefx.scene.state_store.StateStore` folder they start from the
latest snapshot on disk instead and write one at the first frame (when they had to replay to
it), every ``state_every`` steps (:data:`DISK_EVERY` by default), and one for the frame after
the last (where the next shard starts). A snapshot there that is damaged or not this scene's
is never used: it is said to ``on_state`` (one line), replayed and rewritten.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from time import perf_counter
from typing import Any, Protocol

from noisefx.atomic import signals_held, write_atomic, write_png_atomic
from noisefx.capture.supersample import downsample
from noisefx.gl.context import create_headless
from noisefx.scene.config import SceneConfig
from noisefx.scene.host import SceneHost
from noisefx.scene.overrides import with_overrides
from noisefx.scene.simulation import StepReport
from noisefx.scene.state_store import open_store

DISK_EVERY = 100     # steps between snapshots written to a state folder


class Progress(Protocol):
    """What a capture reports as it goes (the CLI draws it: :class:`noisefx.progress.Display`).
    ``seconds`` are the capture's own measurements, the ones :class:`CaptureResult` keeps, so a
    bar and a summary made from them show the same rates."""

    def replay(self, done: int, total: int, seconds: float) -> None:
        """After each simulation step replayed before the first frame; ``seconds`` since the
        replay began (the context and the scene's programs are built by then)."""

    def frame(self, done: int, total: int, path: Path, seconds: float) -> None:
        """After each frame written; ``seconds`` since the first frame's start. Called with
        SIGINT/SIGTERM held off, so a frame on disk is a frame reported: keep it quick."""


class CaptureError(Exception):
    """The output cannot be written (a file in the way, no permission, disk full): one line."""


@dataclass(frozen=True)
class CaptureResult:
    paths: list[Path]
    seconds: float
    backend: str
    renderer: str
    size: tuple[int, int]
    stats: list[dict[str, Any]] = field(default_factory=list)
    steps: int = 0                  # simulation steps run (replay included)
    replay_steps: int = 0           # of those, the steps run before the first frame
    replay_seconds: float = 0.0     # their time (the last step's report)
    frame_seconds: float = 0.0      # first frame's start to the last frame written: ms/frame
    loaded: int | None = None       # the step of the disk snapshot it started from, if any
    saved: int = 0                  # snapshots written to the state folder
    state_notes: tuple[str, ...] = ()   # a line per damaged or mismatched snapshot met


def frame_name(index: int) -> str:
    """File name of frame ``index``: ``frame_00042.png``."""
    return f"frame_{index:05d}.png"


def write_json_atomic(path: Path, data: object) -> None:
    write_atomic(path, lambda tmp: tmp.write_text(json.dumps(data, indent=1) + "\n"))


def _make_folder(out_dir: Path) -> None:
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise CaptureError(f"cannot create the output folder {out_dir}: "
                           f"{exc.strerror or exc}") from None
    if not out_dir.is_dir():
        raise CaptureError(f"{out_dir} exists and is not a folder")


def supersampled(config: SceneConfig, k: int) -> SceneConfig:
    """``config`` rendered at ``k`` times its size (simulations do not see the size)."""
    if k == 1:
        return config
    w, h = config.render.size
    return with_overrides(config, size=(w * k, h * k))


def capture(config: SceneConfig, frames: Sequence[int], out_dir: Path, backend: str = "auto",
            progress: Progress | None = None, stats_path: Path | None = None,
            state_dir: Path | None = None, supersample: int = 1,
            state_every: int = DISK_EVERY,
            on_state: Callable[[str], None] | None = None) -> CaptureResult:
    """Render ``frames`` (ascending) of ``config`` headless and write one PNG per frame into
    ``out_dir``; ``state_dir`` keeps simulation snapshots for later shards and runs, and
    ``on_state`` gets a line for each snapshot there that is damaged or not this scene's
    (never used: replayed and rewritten; also in :attr:`CaptureResult.state_notes`)."""
    gl = create_headless(backend)
    stats: list[dict[str, Any]] = []
    try:
        host = SceneHost(gl.ctx, supersampled(config, supersample))
        host.collect_stats = stats_path is not None
        store = None
        if state_dir is not None and host.stepper.sims:
            version = gl.ctx.info.get("GL_VERSION", "?")
            store = open_store(state_dir, config, f"{gl.renderer} | {version}", on_state)
            host.stepper.store, host.stepper.disk_every = store, state_every
        _make_folder(out_dir)
        start = perf_counter()
        try:
            replay, replay_seconds = _replay(host, frames[0], progress)
            if store is not None and replay.steps:      # a rerun of this shard starts here
                host.stepper.save()
            paths, frame_seconds = _write_frames(host, frames, out_dir, supersample, progress,
                                                 stats)
            if store is not None:       # where the next shard starts
                host.advance_to(frames[-1] + 1)
                host.stepper.save()
        finally:
            if stats_path is not None:
                _write_stats(stats_path, config, gl.renderer, stats)
        elapsed = perf_counter() - start
        w, h = host.size
        result = CaptureResult(paths, elapsed, gl.backend, gl.renderer,
                               (w // supersample, h // supersample), stats,
                               steps=host.stepper.total_steps, loaded=replay.loaded,
                               saved=store.saved if store else 0, replay_steps=replay.steps,
                               replay_seconds=replay_seconds, frame_seconds=frame_seconds,
                               state_notes=tuple(store.notes) if store else ())
        host.release()
        return result
    finally:
        gl.release()


def _replay(host: SceneHost, first: int, progress: Progress | None) -> tuple[StepReport, float]:
    """The simulations advanced to frame ``first``, each step reported; (what it did, its
    seconds: as the last step reported them)."""
    start = perf_counter()
    seconds: float | None = None

    def on_step(done: int, total: int) -> None:
        nonlocal seconds
        seconds = perf_counter() - start
        if progress is not None:
            progress.replay(done, total, seconds)

    report = host.advance_to(first, on_step)
    return report, seconds if seconds is not None else perf_counter() - start


def _write_frames(host: SceneHost, frames: Sequence[int], out_dir: Path, supersample: int,
                  progress: Progress | None, stats: list[dict[str, Any]]
                  ) -> tuple[list[Path], float]:
    """Render and write each of ``frames``; (the paths, seconds from the first frame's start
    to the last one written)."""
    paths: list[Path] = []
    start = perf_counter()
    seconds = 0.0
    for n, index in enumerate(frames, start=1):
        host.frame(index)
        path = out_dir / frame_name(index)
        rgb = downsample(host.read_rgb(), supersample)
        with signals_held():        # written, counted and reported as one
            try:
                write_png_atomic(path, rgb)
            except OSError as exc:
                raise CaptureError(f"cannot write {path}: {exc.strerror or exc}") from None
            paths.append(path)
            if host.stats is not None:
                stats.append(host.stats.as_json())
            seconds = perf_counter() - start
            if progress:
                progress.frame(n, len(frames), path, seconds)
    return paths, seconds


def _write_stats(path: Path, config: SceneConfig, renderer: str,
                 frames: list[dict[str, Any]]) -> None:
    data = {"scene": str(config.source), "renderer": renderer,
            "size": list(config.render.size), "frames": frames}
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        write_json_atomic(path, data)
    except OSError as exc:
        raise CaptureError(f"cannot write {path}: {exc.strerror or exc}") from None
