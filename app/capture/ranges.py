"""Frame ranges: ``N`` (frames 0..N-1) or ``A:B`` (frames A..B-1, a shard of a longer run).

A frame depends only on (scene, seed, frame index), so the frames of ``0:10`` and ``10:20``
together are the frames of ``20``, pixel for pixel, simulations included.
"""

from __future__ import annotations

import argparse

from noisefx.scene.sections import MAX_FRAME


def parse_frames(text: str) -> range:
    """``"N"`` -> range(N) (N >= 1); ``"A:B"`` -> range(A, B) (0 <= A < B); the last frame
    at most :data:`~noisefx.scene.sections.MAX_FRAME`."""
    a, sep, b = text.partition(":")
    try:
        if not sep:
            n = int(text)
            if n < 1:
                raise argparse.ArgumentTypeError(f"expected a frame count >= 1, got {text}")
            start, stop = 0, n
        else:
            start, stop = int(a), int(b)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected N (frames 0..N-1) or A:B (frames A..B-1), got {text!r}") from None
    if start < 0 or stop <= start:
        raise argparse.ArgumentTypeError(f"expected A:B with 0 <= A < B, got {text!r}")
    if stop - 1 > MAX_FRAME:
        raise argparse.ArgumentTypeError(f"the last frame index is {MAX_FRAME:,}, got {text}")
    return range(start, stop)
