"""Animations and videos from numbered frames: the formats ``capture --gif/--webp/--mp4/--webm``
and ``noisefx encode`` write, each atomically (a temporary file renamed at the end, so an
interrupted encode leaves nothing)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from noisefx.atomic import atomic_path
from noisefx.capture.animation import write_gif, write_webp
from noisefx.capture.video import VideoUnavailableError, check_available, write_video

FORMATS = ("gif", "webp", "mp4", "webm")
__all__ = ["FORMATS", "VideoUnavailableError", "check_format", "encode_frames"]


def check_format(fmt: str) -> None:
    """Raise :class:`VideoUnavailableError` unless ``fmt`` can be written here (checked
    before rendering)."""
    if fmt in ("mp4", "webm"):
        check_available(fmt)


def encode_frames(paths: Sequence[Path], out: Path, fps: float, fmt: str) -> Path:
    """Write the PNG frames ``paths`` (in order) as one ``fmt`` file ``out`` (its missing
    folders made)."""
    if not paths:
        raise ValueError("no frames to encode")
    out.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(out) as tmp:
        if fmt == "gif":
            write_gif(paths, tmp, fps)
        elif fmt == "webp":
            write_webp(paths, tmp, fps)
        elif fmt in ("mp4", "webm"):
            write_video(paths, tmp, fps, fmt)
        else:
            raise ValueError(f"unknown format {fmt!r} (one of {', '.join(FORMATS)})")
    return out
