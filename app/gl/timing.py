"""Timing GPU work honestly: wall clock around ``ctx.finish()``.

On llvmpipe GPU timer queries report far less than the work takes, so every benchmark measures
the wall clock after ``ctx.finish()`` and reports the median of several runs.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import moderngl

# warm-up before measured passes (see time_gpu): long enough for the llvmpipe threads to ramp up
WARMUP_S = 0.25


def time_gpu(ctx: moderngl.Context, work: Callable[[], object], repeats: int = 5,
             warmup: int = 1, warmup_s: float = 0.0) -> list[float]:
    """Seconds per call of ``work`` (each call followed by ``ctx.finish()``).

    Runs ``work`` ``warmup`` times first, and on until ``warmup_s`` seconds have passed: on
    llvmpipe the first passes after an idle spell (e.g. a single-threaded CPU peer) run up to
    2x slower while the second core wakes up.
    """
    start = time.perf_counter()
    done = 0
    while done < warmup or time.perf_counter() - start < warmup_s:
        work()
        ctx.finish()
        done += 1
    times = []
    for _ in range(repeats):
        ctx.finish()
        start = time.perf_counter()
        work()
        ctx.finish()
        times.append(time.perf_counter() - start)
    return times
