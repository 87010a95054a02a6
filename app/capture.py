"""Headless frame capture: render frames of a scene and write them as PNGs, atomically.

Each PNG is written to a temporary file in the output folder and renamed into place, so an
interrupted run never leaves a half-written ``frame_NNNNN.png``. The output folder is created
only after the scene validated and a context exists.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from PIL import Image

from app.gl.context import create_headless
from app.scene.config import SceneConfig
from app.scene.host import SceneHost

Progress = Callable[[int, int, Path], None]  # (done, total, last written path)


@dataclass(frozen=True)
class CaptureResult:
    paths: list[Path]
    seconds: float
    backend: str
    renderer: str
    size: tuple[int, int]


def frame_name(index: int) -> str:
    """File name of frame ``index``: ``frame_00042.png``."""
    return f"frame_{index:05d}.png"


def write_png_atomic(path: Path, rgb: np.ndarray) -> None:
    """Write ``rgb`` (H, W, 3|4 uint8) to ``path`` via a temporary file and a rename."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        Image.fromarray(rgb).save(tmp, format="PNG")
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def capture(config: SceneConfig, frames: Sequence[int], out_dir: Path, backend: str = "auto",
            progress: Progress | None = None) -> CaptureResult:
    """Render ``frames`` of ``config`` headless and write one PNG per frame into ``out_dir``."""
    gl = create_headless(backend)
    try:
        host = SceneHost(gl.ctx, config)
        out_dir.mkdir(parents=True, exist_ok=True)
        start = time.perf_counter()
        paths = []
        for n, index in enumerate(frames, start=1):
            host.frame(index)
            path = out_dir / frame_name(index)
            write_png_atomic(path, host.read_rgb())
            paths.append(path)
            if progress:
                progress(n, len(frames), path)
        elapsed = time.perf_counter() - start
        result = CaptureResult(paths, elapsed, gl.backend, gl.renderer, host.size)
        host.release()
        return result
    finally:
        gl.release()
