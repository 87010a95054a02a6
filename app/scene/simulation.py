"""The host's fixed-step clock for simulations: frame ``i`` shows the state after ``i`` steps.

Every simulation of a scene advances together, one step of ``dt = 1 / fps`` at a time, from a
reset with its pass's seed. :meth:`Stepper.advance_to` brings them to any frame: forward by
stepping; backward by restoring the latest snapshot at or before it (taken every
``snapshot_every`` steps, when that is > 0; also forward, past one) or by resetting and
replaying. So a frame's state never depends on which frames were rendered before it, nor on
the camera or the wall clock.

``snapshot_budget`` (bytes; ``render.snapshot_memory_mb``, or the demo's own when the scene
sets none) bounds the snapshots' memory. Snapshots lie at multiples of the interval ``E`` (the
scene's ``snapshot_every`` at first); whenever they exceed the budget (checked as each is
taken), ``E`` doubles and the snapshots off its new multiples go (every other one). So the
snapshots held stay evenly spaced and within the budget, and:

- a seek to any frame of a stretch already stepped through restores the multiple of ``E`` at or
  before it and replays fewer than ``E`` steps (the multiples of ``E`` were all taken on the way:
  each was a multiple of the interval of its time, which divides ``E``);
- ``E`` only doubles when ``H / (E/2)`` snapshots of ``s`` bytes each exceed the budget ``B``,
  so ``E <= max(snapshot_every, 2 H s / B)`` with ``H`` the farthest frame reached: for a fixed
  budget the seek cost grows with the reach (it must: ``B / s`` snapshots cannot be spaced
  closer than ``H s / B``), never beyond twice that even spacing;
- a budget below one snapshot keeps none: seeks then replay from a reset.

With a :class:`~noisefx.scene.state_store.StateStore` (``capture --state-dir``) it also starts
from the latest snapshot on disk that lies between where it is and where it goes, and writes one
every ``disk_every`` steps it runs (and whenever :meth:`Stepper.save` is called). A file on disk
is used only when it reads back whole with its step and key and fits the simulations; any other
is rejected by the store (one line), the next earlier one is tried, and the step is run and its
file rewritten when reached.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

from noisefx.passes.api import Simulation, StepInputs
from noisefx.scene.state_store import StateStore

StepProgress = Callable[[int, int], None]    # (steps done, steps to run)


@dataclass
class StepReport:
    """What the last :meth:`Stepper.advance_to` did (for the frame statistics)."""

    steps: int = 0            # steps run
    restored: int | None = None   # the snapshot step it rewound to, if any
    loaded: int | None = None     # the step of the snapshot it read from disk, if any
    reset: bool = False
    seconds: float = 0.0      # wall time (the caller finishes the GPU when it measures)


@dataclass
class Stepper:
    sims: Sequence[tuple[Simulation, int]]   # (simulation, seed to reset it with)
    dt: float
    snapshot_every: int = 0
    step: int | None = None                  # current state index; None before the first reset
    snapshots: dict[int, list[Any]] = field(default_factory=dict)
    last: StepReport = field(default_factory=StepReport)
    store: StateStore | None = None
    disk_every: int = 0
    total_steps: int = 0                     # every step run since it was made
    snapshot_budget: int = 0                 # bytes the snapshots may hold (0: no bound)

    def advance_to(self, frame: int, on_step: StepProgress | None = None) -> StepReport:
        """Bring every simulation to the state of ``frame`` (after ``frame`` steps);
        ``on_step(done, total)`` after each step run."""
        if frame < 0:
            raise ValueError(f"frame index must be >= 0, got {frame}")
        report = StepReport()
        start = time.perf_counter()
        if self.sims:
            if self.step is None or frame < self.step:
                self._rewind(frame, report)
            ahead = [k for k in self.snapshots if self.step < k <= frame]
            if ahead:                             # a jump forward past a snapshot
                self._restore(max(ahead), report)
            if self.store is not None and self.step < frame:
                self._load(frame, report)
            total = frame - self.step
            while self.step < frame:
                k = self.step
                for sim, _ in self.sims:
                    sim.step(StepInputs(k, k * self.dt, self.dt))
                self.step = k + 1
                report.steps += 1
                self.total_steps += 1
                if self.snapshot_every > 0 and self.step % self.snapshot_every == 0 \
                        and self.step not in self.snapshots:
                    self.snapshots[self.step] = [sim.snapshot() for sim, _ in self.sims]
                    self._bound()
                if self.disk_every > 0 and self.step % self.disk_every == 0:
                    self.save()
                if on_step is not None:
                    on_step(report.steps, total)
        report.seconds = time.perf_counter() - start
        self.last = report
        return report

    def snapshot_bytes(self) -> int:
        """What the snapshots in memory hold."""
        return sum(_size(snap) for snap in self.snapshots.values())

    def configure(self, every: int, budget: int) -> None:
        """Take a new snapshot interval and budget (bytes, 0: no bound); the snapshots held are
        thinned at once when over the new budget."""
        self.snapshot_every, self.snapshot_budget = every, budget
        self._bound()

    def _bound(self) -> None:
        """Keep the snapshots within :attr:`snapshot_budget`: when over, the interval doubles
        and every snapshot off its multiples goes (see the module docstring); one snapshot alone
        over the budget goes too."""
        if self.snapshot_budget <= 0:
            return
        if not self.snapshots:
            return
        interval = self.snapshot_every or min(self.snapshots)   # 0: none taken from now on
        while self.snapshot_bytes() > self.snapshot_budget:
            if len(self.snapshots) == 1:
                self.snapshots.clear()
                return
            interval *= 2
            for k in [k for k in self.snapshots if k % interval]:
                del self.snapshots[k]
        if self.snapshot_every:
            self.snapshot_every = interval

    def steps_to(self, frame: int) -> int:
        """How many steps :meth:`advance_to` would run to reach ``frame`` (memory snapshots
        counted; the disk's are not)."""
        if not self.sims:
            return 0
        start = self.step if self.step is not None and self.step <= frame else None
        near = [k for k in self.snapshots if k <= frame and (start is None or k > start)]
        if near:
            start = max(near)
        return frame - (start or 0)

    def save(self) -> None:
        """Write the current state to the store (if any, and not already there)."""
        if self.store is not None and self.sims and self.step is not None:
            self.store.save(self.step, [sim.snapshot() for sim, _ in self.sims])

    def _load(self, frame: int, report: StepReport) -> None:
        """Restore the latest whole snapshot on disk after the current step and at or before
        ``frame``; one that does not fit the simulations is rejected (said, rewritten when
        reached) and the next earlier one tried."""
        assert self.store is not None and self.step is not None
        while (found := self.store.load_best(self.step, frame)) is not None:
            step, snaps = found
            why = self._restore_all(snaps, report)
            if why is None:
                self.step, report.loaded = step, step
                return
            self.store.reject(step, why)

    def _restore_all(self, snaps: list[Any], report: StepReport) -> str | None:
        """Restore each simulation from ``snaps``; why not, when they do not fit (after a
        partial restore the simulations start over from a reset)."""
        if len(snaps) != len(self.sims):
            return f"holds {len(snaps)} simulation(s), not {len(self.sims)}"
        try:
            for (sim, _), snap in zip(self.sims, snaps, strict=True):
                sim.restore(snap)
        except (ValueError, TypeError):       # not this scene's state after all: start over
            for sim, seed in self.sims:
                sim.reset(seed)
            self.step, report.reset = 0, True
            return "does not fit this scene's simulations"
        return None

    def _restore(self, k: int, report: StepReport) -> None:
        for (sim, _), snap in zip(self.sims, self.snapshots[k], strict=True):
            sim.restore(snap)
        self.step, report.restored = k, k

    def _rewind(self, frame: int, report: StepReport) -> None:
        usable = [k for k in self.snapshots if k <= frame]
        if usable:
            self._restore(max(usable), report)
            return
        for sim, seed in self.sims:
            sim.reset(seed)
        self.step, report.reset = 0, True


def _size(value: Any) -> int:
    if isinstance(value, bytes | bytearray):
        return len(value)
    if isinstance(value, list | tuple):
        return sum(_size(v) for v in value)
    return 0


class OwnedSimulation:
    """A pass's simulation whose GL objects (made lazily in a step, e.g. a noise block bound
    for the first time) are recorded as that pass's in ``res`` - like everything the pass
    makes while it is built or drawn."""

    def __init__(self, sim: Simulation, res: Any, owner: str) -> None:
        self.sim, self.res, self.owner = sim, res, owner

    def reset(self, seed: int) -> None:
        with self.res.owned_by(self.owner):
            self.sim.reset(seed)

    def step(self, step: StepInputs) -> None:
        with self.res.owned_by(self.owner):
            self.sim.step(step)

    def snapshot(self) -> Any:
        return self.sim.snapshot()

    def restore(self, snapshot: Any) -> None:
        with self.res.owned_by(self.owner):
            self.sim.restore(snapshot)
