"""MP4 (H.264) and WebM (VP9) from frames, through PyAV: the optional ``video`` extra.

PyAV's wheel bundles the FFmpeg libraries, so no system ffmpeg is needed. Frames are encoded
as yuv420p, which needs even dimensions: an odd width or height is padded by repeating the
last column or row (:func:`even_size` says so beforehand). The frame rate is the capture's
fixed fps, exactly (a rational time base).
"""

from __future__ import annotations

from collections.abc import Sequence
from fractions import Fraction
from pathlib import Path

import numpy as np
from PIL import Image

CODECS = {"mp4": ("mp4", "libx264"), "webm": ("webm", "libvpx-vp9")}
EXTRA_HINT = "install the video extra: pip install 'noisefx[video]'"


class VideoUnavailableError(Exception):
    """PyAV (the ``video`` extra) or its encoder is missing: one line."""


def even_size(width: int, height: int) -> tuple[int, int]:
    """The size a yuv420p video of a ``width`` x ``height`` capture has (padded to even)."""
    return width + width % 2, height + height % 2


def _pad_even(rgb: np.ndarray) -> np.ndarray:
    h, w = rgb.shape[:2]
    if h % 2 == 0 and w % 2 == 0:
        return rgb
    return np.pad(rgb, ((0, h % 2), (0, w % 2), (0, 0)), mode="edge")


def check_available(fmt: str) -> None:
    """Raise :class:`VideoUnavailableError` unless ``fmt`` can be written here."""
    try:
        import av
    except ImportError:
        raise VideoUnavailableError(f"--{fmt} needs PyAV: {EXTRA_HINT}") from None
    codec = CODECS[fmt][1]
    if codec not in av.codecs_available:
        raise VideoUnavailableError(f"--{fmt}: this PyAV has no {codec} encoder")


def write_video(paths: Sequence[Path], out: Path, fps: float, fmt: str) -> None:
    """Encode the PNG frames ``paths`` into ``out`` (container ``fmt``: mp4 or webm)."""
    check_available(fmt)
    import av

    container_format, codec = CODECS[fmt]
    rate = Fraction(fps).limit_denominator(1001)
    with av.open(str(out), mode="w", format=container_format) as container:
        stream = None
        for path in paths:
            with Image.open(path) as im:
                rgb = _pad_even(np.asarray(im.convert("RGB")))
            if stream is None:
                stream = container.add_stream(codec, rate=rate)
                stream.height, stream.width = rgb.shape[:2]
                stream.pix_fmt = "yuv420p"
                if codec == "libx264":
                    stream.options = {"crf": "18", "preset": "medium"}
                else:
                    stream.options = {"crf": "30", "b": "0", "row-mt": "1"}
            frame = av.VideoFrame.from_ndarray(rgb, format="rgb24")
            container.mux(stream.encode(frame))
        if stream is not None:
            container.mux(stream.encode(None))
