"""The fixed-step clock: frame ``i`` is at ``t = i / fps`` seconds, in double precision.

Capture never looks at the wall clock, so a frame index always renders the same image.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class FixedClock:
    fps: float

    def time(self, frame: int) -> float:
        """Scene time of ``frame`` in seconds."""
        if frame < 0:
            raise ValueError(f"frame index must be >= 0, got {frame}")
        return frame / self.fps

    def frame_at(self, t: float) -> int:
        """The last frame whose time is <= ``t``."""
        return int(t * self.fps + 1e-9)
