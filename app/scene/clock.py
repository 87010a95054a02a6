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


@dataclass
class FrameAccumulator:
    """Wall time -> whole frames of the fixed clock, for the window.

    Each :meth:`advance` adds the wall time since the last one (at most ``max_step`` seconds,
    so a stall or a slow frame does not turn into a burst of simulation steps) and returns the
    frame to show: ``start + floor(accumulated * fps)``. The window therefore shows exactly the
    frames capture writes, never a time between two of them.
    """

    fps: float
    start: int = 0
    max_step: float = 0.25
    accumulated: float = 0.0

    def advance(self, wall_dt: float) -> int:
        self.accumulated += min(max(wall_dt, 0.0), self.max_step)
        return self.frame

    @property
    def frame(self) -> int:
        return self.start + int(self.accumulated * self.fps + 1e-9)
