"""The demo's clock: which frame of the fixed clock the window shows next.

Playing in real time it turns wall time into whole frames (at most ``max_step`` seconds per
drawn frame, so a stall does not become a burst of simulation steps), times a speed factor,
and moves at most ``max_steps`` frames per drawn frame: each frame it moves is a simulation
step, so a scene slower than real time would otherwise get slower still (every drawn frame
paying for more steps). Past the cap scene time slows instead, and ``pace`` says how much
(scene seconds per wall second over the last drawn frames, 1 at real time);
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
MAX_STEPS = 2           # frames (simulation steps) per drawn frame, playing in real time
PACE_SMOOTHING = 0.2    # weight of the newest drawn frame in ``pace``


@dataclass
class Timeline:
    fps: float
    frame: int = 0
    playing: bool = True
    speed: float = 1.0
    scripted: bool = False
    max_step: float = 0.25
    max_steps: int = MAX_STEPS    # frames per drawn frame in real time (0: no cap)
    pace: float = 1.0             # scene time over wall time, smoothed (1: real time)
    frozen: bool = False          # --frame I: time stands still at I (a viewer of one frame)
    hold: bool = False            # show ``frame`` as it is on the next advance (after a seek
                                  # or a step; the window starts so, showing its first frame)
    _acc: float = 0.0             # fractional frames not yet shown
    _shown: float = 0.0           # frames moved per drawn frame, smoothed (for ``pace``)
    _wanted: float = 0.0          # frames real time asked for per drawn frame, smoothed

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
            whole = int(self._acc + 1e-9)
            self._acc -= whole
        else:
            whole = self._real_time(max(wall_dt, 0.0))
        self.frame = min(self.frame + whole, MAX_FRAME)
        return self.frame

    def _real_time(self, wall_dt: float) -> int:
        """Whole frames for ``wall_dt`` of wall time at ``speed``, at most ``max_steps`` (the
        time past it is dropped: scene time slows), and ``pace`` updated."""
        wanted = wall_dt * self.fps * self.speed
        self._acc += min(wall_dt, self.max_step) * self.fps * self.speed
        whole = int(self._acc + 1e-9)
        if self.max_steps and whole > self.max_steps:
            whole, self._acc = self.max_steps, 0.0
        else:
            self._acc -= whole
        self._shown += PACE_SMOOTHING * (whole - self._shown)
        self._wanted += PACE_SMOOTHING * (wanted - self._wanted)
        if self._wanted > 0.0:
            self.pace = min(1.0, self._shown / self._wanted)
        return whole

    @property
    def slowed(self) -> bool:
        """Scene time runs visibly slower than real time (the step cap or a stall)."""
        return self.playing and not self.scripted and not self.frozen and self.pace < 0.95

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
