"""``noisefx bench scenes``: milliseconds per frame of whole scenes on this renderer.

Each scene is rendered offscreen at its own size (or ``--size``) for ``warmup`` frames, then
``frames`` more; every frame is timed with the host's statistics (wall clock around
``ctx.finish()`` per pass: GPU timer queries do not measure llvmpipe's work). The table gives
the median frame time, the fps it allows, and each pass's median - docs/benchmarks.md's per-preset
figures come from here.
"""

from __future__ import annotations

import statistics
from dataclasses import dataclass, field
from typing import Any

from noisefx.scene.config import SceneConfig
from noisefx.scene.host import SceneHost


@dataclass
class SceneTiming:
    scene: str
    size: tuple[int, int]
    frames: int
    frame_ms: float                                   # median
    passes: dict[str, float] = field(default_factory=dict)   # median per pass

    @property
    def fps(self) -> float:
        return 1000.0 / self.frame_ms if self.frame_ms > 0 else float("inf")

    def as_json(self) -> dict[str, Any]:
        return {"scene": self.scene, "size": list(self.size), "frames": self.frames,
                "frame_ms": self.frame_ms, "fps": self.fps, "passes": self.passes}


def bench_scene(ctx: Any, name: str, config: SceneConfig, frames: int = 30, warmup: int = 3,
                size: tuple[int, int] | None = None, start: int = 0) -> SceneTiming:
    """Median frame and pass times of ``config`` over frames ``start + warmup ..``."""
    host = SceneHost(ctx, config, size)
    try:
        host.collect_stats = True
        totals: list[float] = []
        per_pass: dict[str, list[float]] = {}
        for i in range(start, start + warmup + frames):
            host.frame(i)
            if i < start + warmup or host.stats is None:
                continue
            totals.append(host.stats.ms)
            for p in host.stats.passes:
                per_pass.setdefault(p.name, []).append(p.ms)
        return SceneTiming(name, host.size, frames, statistics.median(totals),
                           {k: statistics.median(v) for k, v in per_pass.items()})
    finally:
        host.release()


def table(timings: list[SceneTiming], renderer: str) -> str:
    """A Markdown table of the timings."""
    names = sorted({p for t in timings for p in t.passes})
    head = ["scene", "size", "frame ms", "fps", *[f"{n} ms" for n in names]]
    lines = [f"Renderer: {renderer}; median of {timings[0].frames if timings else 0} frames "
             "after a warm-up, wall clock around ctx.finish().", "",
             "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for t in timings:
        cells = [t.scene, f"{t.size[0]}x{t.size[1]}", f"{t.frame_ms:.1f}", f"{t.fps:.1f}",
                 *[f"{t.passes[n]:.1f}" if n in t.passes else "-" for n in names]]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)
