"""The demo's clock: which frame of the fixed clock the window shows next.

Playing in real time it turns wall time into whole frames (at most ``max_step`` seconds per
drawn frame, so a stall does not become a burst of simulation steps), times a speed factor;
paused it stays; ``step`` and ``seek`` move it by hand, and the frame they set is the one shown
next, playing or paused (the clock moves on from there). Scripted (``--script``) it advances
exactly ``speed`` frames per drawn frame, whatever the wall clock says, so a run is
reproducible. The frame is always a whole frame index of the fixed clock, so the window shows
exactly what ``capture --frame N`` writes.
"""

from __future__ import annotations

from dataclasses import dataclass

from noisefx.scene.sections import MAX_FRAME

MAX_SPEED = 16.0


@dataclass
class Timeline:
    fps: float
    frame: int = 0
    playing: bool = True
    speed: float = 1.0
    scripted: bool = False
    max_step: float = 0.25
    frozen: bool = False          # --frame I: time stands still at I (a viewer of one frame)
    hold: bool = False            # show ``frame`` as it is on the next advance (after a seek
                                  # or a step; the window starts so, showing its first frame)
    _acc: float = 0.0             # fractional frames not yet shown

    def advance(self, wall_dt: float) -> int:
        """Move on by one drawn frame's worth of time; returns the frame to show (after a seek
        or a step: the frame it set)."""
        if self.hold:
            self.hold = False
            return self.frame
        if self.frozen or not self.playing:
            return self.frame
        if self.scripted:
            self._acc += self.speed
        else:
            self._acc += min(max(wall_dt, 0.0), self.max_step) * self.fps * self.speed
        whole = int(self._acc + 1e-9)
        self._acc -= whole
        self.frame += whole
        return self.frame

    def seek(self, frame: int) -> None:
        """Show ``frame`` next, playing or paused (the simulations follow: snapshots, or a
        replay); clamped to 0..:data:`~noisefx.scene.sections.MAX_FRAME`."""
        self.frame, self._acc = min(max(0, int(frame)), MAX_FRAME), 0.0
        self.hold = True

    def step(self, frames: int = 1) -> None:
        """``frames`` whole frames forward (or back, negative), paused or not."""
        self.seek(self.frame + frames)

    def toggle(self) -> None:
        self.playing = not self.playing
        self._acc = 0.0

    def set_speed(self, speed: float) -> None:
        if not 0.0 < speed <= MAX_SPEED:
            raise ValueError(f"speed must be in (0, {MAX_SPEED:g}], got {speed:g}")
        self.speed = speed

    @property
    def time(self) -> float:
        return self.frame / self.fps
