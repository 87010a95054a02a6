"""Frame statistics: per pass wall time, primitives generated and the pass's own counters.

With statistics on, the host finishes the GPU around every pass (``ctx.finish()`` + wall
clock: GPU timer queries do not measure execution on llvmpipe), so timings are honest but the
frame runs a little slower than without. Primitives come from a ``GL_PRIMITIVES_GENERATED``
query per pass; counters from the pass's optional ``counters()`` (culled patches, respawned
particles, ...). Each frame also says how many simulation snapshots the host holds in memory
and their bytes (bounded by ``render.snapshot_memory_mb``).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any


@dataclass(frozen=True)
class PassStats:
    name: str
    ms: float
    primitives: int
    counters: dict[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class FrameStats:
    index: int
    time: float
    ms: float                        # the whole frame: steps, passes, depth copy, output
    steps: int                       # simulation steps run for this frame
    step_ms: float
    passes: tuple[PassStats, ...] = ()
    snapshots: int = 0               # simulation snapshots held in memory after the frame
    snapshot_bytes: int = 0          # what they hold (within render.snapshot_memory_mb)

    def as_json(self) -> dict[str, Any]:
        return asdict(self)

    def slowest(self) -> PassStats | None:
        return max(self.passes, key=lambda p: p.ms, default=None)
