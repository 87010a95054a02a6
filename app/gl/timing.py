"""Timing GPU work honestly: wall clock around ``ctx.finish()``.

On llvmpipe GPU timer queries report far less than the work takes, so every benchmark measures
the wall clock after ``ctx.finish()`` and reports the median of several runs.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import moderngl


def time_gpu(ctx: moderngl.Context, work: Callable[[], object], repeats: int = 5,
             warmup: int = 1) -> list[float]:
    """Seconds per call of ``work`` (each call followed by ``ctx.finish()``)."""
    for _ in range(warmup):
        work()
        ctx.finish()
    times = []
    for _ in range(repeats):
        ctx.finish()
        start = time.perf_counter()
        work()
        ctx.finish()
        times.append(time.perf_counter() - start)
    return times

