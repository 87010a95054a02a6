"""The render scale as a knob of the whole frame (``render.scale``, with the scene's upscaler).

Unlike an effect's knobs it changes every pass's cost at once, so it is not one more additive
column of the knapsack. The tables measure the scene (every effect at its own point) at each
scale of :data:`SCALES` (:class:`ScaleRow`: the frame's ms, each effect's ms, the fixed part,
and the image's 8-bit RMSE against scale 1); :func:`choose_frame` then solves the effects'
knapsack once per scale, each effect's points costed at that scale by the ratio its own point
measured there (``ms x effect_ms(s) / effect_ms(own)``: a pixel-bound pass scales with the
pixels, a simulation does not), under the fixed part measured there, with the scale's own
error (normalised like an effect's: by the largest) added; the least summed error wins, the
larger scale on a tie. The choice names the scale as the option of a pseudo-effect
``render`` (``{"scale": s}``, its ms the change of the fixed part at that scale), so its
override is ``render.scale=s``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from noisefx.analysis.tune.choose import HEADROOM, BudgetError, Choice, Option, choose
from noisefx.scene.config import SceneConfig
from noisefx.scene.overrides import apply_overrides
from noisefx.schema.override import Override
from noisefx.study.metrics import rmse

SCALES = (1.0, 0.75, 0.5)
RENDER = "render"          # the pseudo-effect the scale is chosen as (its section's name)


@dataclass(frozen=True)
class ScaleRow:
    """The scene at one render scale, every effect at its own point."""

    scale: float
    frame_ms: float
    effect_ms: Mapping[str, float]
    base_ms: float
    raw_error: float             # 8-bit RMSE of the image against scale 1
    error: float = 0.0           # raw_error / the largest of the rows

    def as_json(self) -> dict[str, Any]:
        """The row as JSON data (the tables' cache)."""
        return {"scale": self.scale, "frame_ms": self.frame_ms,
                "effect_ms": dict(self.effect_ms), "base_ms": self.base_ms,
                "raw_error": self.raw_error, "error": self.error}

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> ScaleRow:
        """The row :meth:`as_json` wrote."""
        return cls(float(data["scale"]), float(data["frame_ms"]),
                   {k: float(v) for k, v in data["effect_ms"].items()},
                   float(data["base_ms"]), float(data["raw_error"]), float(data["error"]))


def scale_points(config: SceneConfig) -> list[float]:
    """The scales measured: :data:`SCALES` and the scene's own."""
    return sorted({*SCALES, float(config.render.scale)}, reverse=True)


def measure_scales(config: SceneConfig, effects: Sequence[str],
                   measure: Callable[[SceneConfig], Any],
                   say: Callable[[str], None] = lambda text: None) -> list[ScaleRow]:
    """One :class:`ScaleRow` per :func:`scale_points` (``measure(config)`` renders and times
    a scene: :func:`noisefx.analysis.tune.tables.measure` on the tables' context)."""
    got = {}
    for s in scale_points(config):
        got[s] = measure(apply_overrides(config, [Override.at("render.scale", s)], "tuner"))
        say(f"tune: render scale {s:g}: {got[s].frame_ms:.1f} ms")
    reference = got[1.0].rgb
    raw = {s: rmse(m.rgb, reference) for s, m in got.items()}
    worst = max(raw.values()) or 1.0
    rows = []
    for s, m in got.items():
        base = m.frame_ms - sum(m.ms.get(n, 0.0) for n in effects)
        rows.append(ScaleRow(s, m.frame_ms, {n: m.ms.get(n, 0.0) for n in effects},
                             max(base, 0.0), raw[s], raw[s] / worst))
    return rows


def scaled_options(options: Mapping[str, Sequence[Option]], own_ms: Mapping[str, float],
                   row: ScaleRow) -> dict[str, list[Option]]:
    """Each effect's points costed at ``row``'s scale (see the module)."""
    out = {}
    for name, opts in options.items():
        own = own_ms.get(name, 0.0)
        ratio = row.effect_ms.get(name, own) / own if own > 0 else 1.0
        out[name] = [Option(o.point, o.ms * ratio, o.error, o.raw_error) for o in opts]
    return out


def _render_option(row: ScaleRow, base_ms: float) -> Option:
    """The scale as the pseudo-effect's option: its ms is what the fixed part changes by."""
    return Option({"scale": row.scale}, row.base_ms - base_ms, row.error, row.raw_error)


def choose_frame(options: Mapping[str, Sequence[Option]], base_ms: float,
                 rows: Sequence[ScaleRow], own_ms: Mapping[str, float], budget_ms: float
                 ) -> Choice:
    """The least-error choice over every scale of ``rows`` (without rows: the effects'
    knapsack alone, :func:`~noisefx.analysis.tune.choose.choose`); raises
    :class:`~noisefx.analysis.tune.choose.BudgetError` when no scale fits. The choice's
    ``base_ms`` stays the scene's own fixed part; the ``render`` option's ms is what the
    fixed part changes by at its scale (the expected ms is their sum, as without a scale)."""
    if not rows:
        return choose(options, base_ms, budget_ms)
    best: Choice | None = None
    for row in sorted(rows, key=lambda r: -r.scale):
        try:
            got = choose(scaled_options(options, own_ms, row), row.base_ms, budget_ms)
        except BudgetError:
            continue
        render = _render_option(row, base_ms)
        total = got.error + render.error
        if best is None or total < best.error - 1e-12:
            best = Choice({**got.options, RENDER: render}, base_ms, budget_ms,
                          got.expected_ms, total, {**got.fronts, RENDER: [render]})
    if best is None:
        floor = cheapest_frame(options, base_ms, rows, own_ms, budget_ms)
        scale = floor.options[RENDER].point["scale"]
        raise BudgetError(f"budget {budget_ms:g} ms is below the cheapest choice: "
                          f"{floor.expected_ms:.1f} ms per frame at render scale "
                          f"{scale:g} on this renderer, "
                          f"{floor.expected_ms / HEADROOM:.1f} ms with the "
                          f"{round((1 - HEADROOM) * 100)} % headroom")
    return best


def cheapest_frame(options: Mapping[str, Sequence[Option]], base_ms: float,
                   rows: Sequence[ScaleRow], own_ms: Mapping[str, float],
                   budget_ms: float) -> Choice:
    """Every effect at its cheapest point at the scale where that sums least (the budget is
    out of reach). Not always the smallest scale: where the passes are cheap, the upscaler's
    own pass can cost more than the pixels it saves; the larger scale on a tie."""
    def at(row: ScaleRow | None) -> Choice:
        tables = scaled_options(options, own_ms, row) if row is not None else dict(options)
        picked = {n: min(opts, key=lambda o: o.ms) for n, opts in tables.items() if opts}
        if row is not None:
            picked[RENDER] = _render_option(row, base_ms)
        expected = base_ms + sum(o.ms for o in picked.values())
        return Choice(picked, base_ms, budget_ms, expected,
                      sum(o.error for o in picked.values()))
    if not rows:
        return at(None)
    return min((at(r) for r in sorted(rows, key=lambda r: -r.scale)),
               key=lambda c: c.expected_ms)
