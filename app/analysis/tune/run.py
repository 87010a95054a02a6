"""``noisefx tune``: measure (or read the cached) tables, choose, print and write the scene.

With ``verify`` the written scene is rendered over the same frames in the same process and
its measured frame time is printed beside the prediction (a benchmark, not a test: the
report says how close it came).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from noisefx.analysis.studies import tunings
from noisefx.analysis.tune.choose import Choice
from noisefx.analysis.tune.tables import (
    Tables,
    cache_key,
    cached_tables,
    chosen_overrides,
    measure,
    measure_tables,
)
from noisefx.atomic import write_bytes_atomic
from noisefx.scene.config import SceneConfig
from noisefx.scene.overrides import apply_overrides
from noisefx.scene.writer import scene_text


@dataclass
class TuneResult:
    tables: Tables
    cached: bool
    choice: Choice
    config: SceneConfig               # the scene with the chosen values
    measured_ms: float | None = None  # with verify


def tune(ctx: Any, renderer: str, name: str, config: SceneConfig, budget_ms: float,
         frame: int, repeats: int, cache_dir: Path | None, verify: bool = False,
         say: Callable[[str], None] = lambda text: None) -> TuneResult:
    """Tables (cached per renderer and scene), the choice under ``budget_ms``, the scene."""
    known = tunings()
    key = cache_key(config, renderer, frame, repeats, known)
    tables, cached = cached_tables(
        cache_dir, key,
        lambda: measure_tables(ctx, renderer, name, config, known, frame, repeats, say))
    choice = tables.choose(budget_ms)
    chosen = apply_overrides(config, chosen_overrides(choice.options), "tuner")
    result = TuneResult(tables, cached, choice, chosen)
    if verify:
        say("tune: rendering the chosen scene to check the prediction")
        result.measured_ms = measure(ctx, chosen, frame, repeats).frame_ms
    return result


def write_scene(result: TuneResult, out: Path) -> None:
    """The chosen scene as TOML at ``out`` (comments and unchanged lines of the original
    kept; checked to load back to the same scene; written whole or not at all)."""
    source = result.config.source
    original = source.read_text() if source is not None and source.is_file() else None
    text = scene_text(result.config, out, original)
    out.parent.mkdir(parents=True, exist_ok=True)
    write_bytes_atomic(out, text.encode())


def _fmt(point: Any) -> str:
    return ", ".join(f"{k} = {v:g}" if isinstance(v, float) else f"{k} = {v}"
                     for k, v in sorted(point.items()))


def report(result: TuneResult, budget_ms: float) -> str:
    """What was chosen, what it is expected to cost and err, and each effect's front."""
    t, c = result.tables, result.choice
    lines = [f"tune {t.scene} at {t.size[0]}x{t.size[1]}, frame {t.frame}, on {t.renderer} "
             f"({'cached tables' if result.cached else 'measured now'}): budget {budget_ms:g} "
             f"ms, {c.budget_ms * 0.9:.1f} ms after 10 % headroom",
             f"  the scene as written: {t.frame_ms:.1f} ms per frame; fixed part "
             f"{t.base_ms:.1f} ms", ""]
    lines += ["| effect | chosen | ms | error (of the worst) | RMSE levels | front |",
              "|---|---|---|---|---|---|"]
    for name, o in sorted(c.options.items()):
        front = len(c.fronts.get(name, ()))
        of = len(t.effects[name].options) if name in t.effects else len(t.scales)
        lines.append(f"| {name} | {_fmt(o.point)} | {o.ms:.1f} | {o.error:.3f} | "
                     f"{o.raw_error:.2f} | {front} of {of} |")
    lines += ["", f"expected: {c.expected_ms:.1f} ms per frame, summed error {c.error:.3f}"]
    if result.measured_ms is not None:
        ratio = result.measured_ms / c.expected_ms
        lines.append(f"measured: {result.measured_ms:.1f} ms per frame ({ratio:.2f}x the "
                     "prediction)")
    return "\n".join(lines)


def record(result: TuneResult, budget_ms: float) -> dict[str, Any]:
    """The run as data (``noisefx tune --json``): the tables' scene, size and frame, the
    budget, each effect's choice, the expected (and with verify the measured) ms, the
    cheapest choice the tables allow and the report's text."""
    t, c = result.tables, result.choice
    cheapest = t.cheapest(budget_ms).expected_ms
    measured = result.measured_ms
    return {"scene": t.scene, "size": list(t.size), "frame": t.frame,
            "budget_ms": budget_ms, "scene_ms": t.frame_ms, "base_ms": t.base_ms,
            "cached_tables": result.cached,
            "chosen": {name: {"point": dict(o.point), "ms": o.ms, "error": o.error}
                       for name, o in sorted(c.options.items())},
            "expected_ms": c.expected_ms, "measured_ms": measured,
            "ratio": None if measured is None else measured / c.expected_ms,
            "cheapest_ms": cheapest, "table": report(result, budget_ms)}


def sets_text(result: TuneResult) -> Sequence[str]:
    """The choice as ``--set`` lines (what the command line prints)."""
    return [str(o) for o in chosen_overrides(result.choice.options)]
