"""``noisefx bench particles --count N --scaling``: how the scene's step grows with the pool.

The particles scene's step (:func:`noisefx.effects.particles.studies.bench.step_parts`: the
fluid, the bake, the transform feedback) at N / 8, N / 4, N / 2 and N particles, each pool with its
emitters' rates scaled with it (the same lifetimes, so every pool is all born after the same
warm-up), then a least-squares line through the step's ms against the count: the slope (ms
per 100,000 particles: what a particle costs), the intercept (the fixed part: fluid and bake
do not depend on the count) and the largest residual relative to the step's ms, which says
whether the growth is linear; the table also gives each row's transform feedback over the
row before (2x for twice the particles is linear).
"""

from __future__ import annotations

import dataclasses
import itertools
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

FRACTIONS = (0.125, 0.25, 0.5, 1.0)
PER = 100_000                    # the slope's unit: ms per this many particles


def scaled(settings: Any, count: int) -> Any:
    """``settings`` with ``count`` particles and every emitter's rate scaled by ``count /
    settings.count`` (lifetimes unchanged)."""
    f = count / settings.count
    emitters = tuple(dataclasses.replace(e, rate=e.rate * f) for e in settings.emitters)
    return dataclasses.replace(settings, count=int(count), emitters=emitters)


def fit(counts: Sequence[int], ms: Sequence[float]) -> dict[str, float]:
    """The least-squares line ms = intercept + slope * count: slope per :data:`PER`
    particles, intercept, and the largest |residual| / ms."""
    x, y = np.asarray(counts, dtype=np.float64), np.asarray(ms, dtype=np.float64)
    slope, intercept = np.polyfit(x, y, 1)
    residual = np.abs(y - (intercept + slope * x)) / y
    return {"slope_ms_per_100k": float(slope * PER), "intercept_ms": float(intercept),
            "max_rel_residual": float(residual.max())}


def scaling_rows(parts: Callable[[Any], dict[str, float]], settings: Any, top: int,
                 fractions: Sequence[float] = FRACTIONS,
                 progress: Callable[[str], None] | None = None) -> list[dict[str, Any]]:
    """``parts(settings)`` (the step's parts, ms) at each fraction of ``top`` particles."""
    rows = []
    for f in fractions:
        n = max(1, round(top * f))
        if progress:
            progress(f"scaling: {n} particles")
        rows.append({"count": n, **parts(scaled(settings, n))})
    return rows


def table(rows: Sequence[dict[str, Any]], steps: int, warm: int) -> tuple[str, dict[str, Any]]:
    """The rows and both fits (the whole step, the pool's spawn + advect alone: its data key
    stays "transform feedback", whichever stepper ran it) as Markdown, and the same as data."""
    counts = [r["count"] for r in rows]
    fits = {"step": fit(counts, [r["step"] for r in rows]),
            "transform feedback": fit(counts, [r["transform feedback"] for r in rows])}
    lines = [f"The scene's step against the pool (the emitters' rates scaled with it), mean "
             f"ms over {steps} steps after {warm}, wall clock around ctx.finish() per part.",
             "", "| particles | fluid ms | bake ms | spawn + advect ms | step ms | "
             "spawn + advect / the row before |", "|---|---|---|---|---|---|"]
    tf = [r["transform feedback"] for r in rows]
    growth = ["-", *(f"{b / a:.2f}x for {n / m:g}x the particles"
                     for (a, b), (m, n) in zip(itertools.pairwise(tf),
                                               itertools.pairwise(counts), strict=True))]
    lines += [f"| {r['count']} | {r['fluid']:.1f} | {r['bake']:.1f} | "
              f"{r['transform feedback']:.1f} | {r['step']:.1f} | {g} |"
              for r, g in zip(rows, growth, strict=True)]
    lines.append("")
    for name, f in fits.items():
        label = "spawn + advect" if name == "transform feedback" else name
        lines.append(f"{label}: {f['slope_ms_per_100k']:.2f} ms per 100,000 particles + "
                     f"{f['intercept_ms']:.1f} ms; largest residual "
                     f"{f['max_rel_residual']:.1%} of its ms.")
    return "\n".join(lines), {"rows": list(rows), "fits": fits}
