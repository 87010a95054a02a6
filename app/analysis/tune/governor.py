"""Re-tuning while the demo runs (``noisefx demo SCENE --budget-ms B``), from the same tables
as ``noisefx tune``, with hysteresis.

The governor watches the frame times the window actually takes. While their median over the
last ``hold_s`` seconds stays inside the band ``[low x B, B]`` nothing changes (a median: a
hitch of a few frames, a replay after a seek, moves it little). When it has
been above the budget, or below the band's floor, for a whole ``hold_s`` (one second by
default), the tables' prediction is corrected by what was measured (``k`` = measured /
predicted for the current choice: the window's frame has costs the tables do not see, such as
the panel and the swap) and the knapsack is solved again for ``B / k`` (at every render
scale the tables measured: the scale is a knob of the whole frame, ``render.scale``). A
different choice is returned as ``--set`` lines; the next decision waits another ``hold_s``
of frames measured with it. A single slow frame never changes anything (tested).
"""

from __future__ import annotations

import statistics
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass, field

from noisefx.analysis.tune.choose import BudgetError, Choice
from noisefx.analysis.tune.tables import Tables, chosen_overrides
from noisefx.schema.override import Override

BAND_LOW = 0.75
HOLD_S = 1.0


@dataclass
class Governor:
    """See the module. ``budget_ms`` may be changed at any time (the panel's slider)."""

    tables: Tables
    budget_ms: float
    band_low: float = BAND_LOW
    hold_s: float = HOLD_S
    choice: Choice | None = None
    _frames: deque = field(default_factory=deque)      # (time, ms) of the current choice
    _out_since: float | None = None
    _side: int = 0
    changes: int = 0
    last_reason: str = ""

    def __post_init__(self) -> None:
        self.choice = self._choose(self.budget_ms)

    def _choose(self, budget: float) -> Choice | None:
        try:
            return self.tables.choose(budget)
        except BudgetError:
            return None

    def initial_overrides(self) -> list[Override]:
        """The overrides of the choice for the budget as given (applied at start)."""
        return chosen_overrides(self.choice.options) if self.choice is not None else []

    def observe(self, frame_ms: float, now: float) -> Sequence[Override] | None:
        """One frame's wall time (ms) at wall clock ``now`` (s); the overrides of a new choice
        when one is due, else None."""
        self._frames.append((now, frame_ms))
        while self._frames and self._frames[0][0] < now - self.hold_s:
            self._frames.popleft()
        mean = statistics.median(ms for _, ms in self._frames)
        side = 1 if mean > self.budget_ms else -1 if mean < self.band_low * self.budget_ms else 0
        if side == 0 or side != self._side:
            self._side, self._out_since = side, (now if side else None)
            return None
        if self._out_since is None or now - self._out_since < self.hold_s:
            return None
        predicted = self.choice.expected_ms if self.choice is not None else mean
        k = mean / predicted if predicted > 0 else 1.0
        new = self._choose(self.budget_ms / k)
        self._out_since, self._side = now, side            # wait another hold either way
        self._frames.clear()
        if new is None and side > 0:
            new = self.cheapest()
        if new is None or (self.choice is not None and dict(new.options) == dict(
                self.choice.options)):
            return None
        self.choice = new
        self.changes += 1
        self.last_reason = (f"frame {mean:.0f} ms {'over' if side > 0 else 'under'} the "
                            f"budget's band for {self.hold_s:g} s: re-tuned for "
                            f"{self.budget_ms / k:.0f} ms of the tables' time")
        return chosen_overrides(new.options)

    def cheapest(self) -> Choice:
        """Every knob at its cheapest point, at the render scale where that sums least (the
        budget is out of reach)."""
        return self.tables.cheapest(self.budget_ms)
