"""Animated GIF and WebP from frames, through Pillow: looping, at the capture's fixed fps.

GIF: each frame gets its own adaptive 256-colour palette (median cut, no dithering, so a
still background does not shimmer); GIF stores frame durations in whole centiseconds, so
30 fps becomes 30 ms per frame (33.3 fps) - :func:`gif_frame_ms` says what is stored. WebP:
lossy at ``quality`` (default 80; 100 = near lossless), millisecond durations. Both read the
frames one at a time from their PNG files.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from pathlib import Path

from PIL import Image


def gif_frame_ms(fps: float) -> int:
    """The per-frame duration a GIF stores for ``fps`` (whole centiseconds, at least 2)."""
    return max(2, round(100.0 / fps)) * 10


def webp_frame_ms(fps: float) -> int:
    return max(1, round(1000.0 / fps))


def _frames(paths: Sequence[Path], mode: str) -> Iterator[Image.Image]:
    for path in paths:
        with Image.open(path) as im:
            rgb = im.convert("RGB")
        yield rgb.quantize(colors=256, method=Image.Quantize.MEDIANCUT,
                           dither=Image.Dither.NONE) if mode == "P" else rgb


def write_gif(paths: Sequence[Path], out: Path, fps: float) -> None:
    frames = _frames(paths, "P")
    first = next(frames)
    first.save(out, format="GIF", save_all=True, append_images=frames, loop=0,
               duration=gif_frame_ms(fps), disposal=1, optimize=False)


def write_webp(paths: Sequence[Path], out: Path, fps: float, quality: int = 80) -> None:
    frames = _frames(paths, "RGB")
    first = next(frames)
    first.save(out, format="WEBP", save_all=True, append_images=frames, loop=0,
               duration=webp_frame_ms(fps), quality=quality, method=4)
