"""Measuring the tuner's tables: for each effect of a scene with a :class:`Tuning`, its
candidate points' cost (ms per frame) and error (image RMSE against its reference render) on
this renderer, for this scene.

Every render is frame ``frame`` of the scene, reached after a warm-up of the frames before it
(so simulations have run to it), timed over ``repeats`` consecutive frames with the host's
statistics (wall clock around ``ctx.finish()`` per pass): an effect's cost is the median of its
pass's ms plus, if it owns a simulation, the median step time (shared equally when several
passes simulate). The fixed part of the frame (``base_ms``: sky, the other passes, depth copy,
output) is the scene's own frame time minus the effects' own costs. Only one effect's keys
change per point, so its error is the image's 8-bit RMSE against the render with that
effect at its reference point. The render scale is a knob of the whole frame: the scene is
also measured at each scale of :mod:`noisefx.analysis.tune.frame` (``scales``), and
:meth:`Tables.choose` solves for every scale. The tables are cached per renderer, scene
content (with the code digest of the simulations and shaders), frame and candidates.
"""

from __future__ import annotations

import hashlib
import json
import statistics
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from noisefx.analysis.tune.choose import Choice, Option
from noisefx.analysis.tune.frame import (
    ScaleRow,
    cheapest_frame,
    choose_frame,
    measure_scales,
    scale_points,
)
from noisefx.atomic import write_bytes_atomic
from noisefx.scene.config import SceneConfig
from noisefx.scene.host import SceneHost
from noisefx.scene.overrides import apply_overrides
from noisefx.scene.state_store import scene_key
from noisefx.schema.override import Override, parse_key
from noisefx.study.tuning import Tuning

CACHE_VERSION = 2


@dataclass
class EffectTable:
    """One effect's measured points (``options``: errors normalised by ``scale``, the
    largest raw error) and the scene's own point."""

    effect: str
    doc: str
    own: dict[str, Any]
    reference: dict[str, Any]
    scale: float
    options: list[Option] = field(default_factory=list)


@dataclass
class Tables:
    """Everything the chooser needs, with what it was measured on."""

    scene: str
    renderer: str
    size: tuple[int, int]
    frame: int
    frame_ms: float                    # the scene as written
    base_ms: float
    effects: dict[str, EffectTable] = field(default_factory=dict)
    own_ms: dict[str, float] = field(default_factory=dict)    # each effect, as written
    scales: list[ScaleRow] = field(default_factory=list)      # the whole frame per scale

    def options(self) -> dict[str, list[Option]]:
        return {name: t.options for name, t in self.effects.items()}

    def choose(self, budget_ms: float) -> Choice:
        """The least-error choice under ``budget_ms``, the render scale included
        (:func:`noisefx.analysis.tune.frame.choose_frame`; BudgetError when out of reach)."""
        return choose_frame(self.options(), self.base_ms, self.scales, self.own_ms, budget_ms)

    def cheapest(self, budget_ms: float) -> Choice:
        """Every knob at its cheapest, at the render scale where that sums least."""
        return cheapest_frame(self.options(), self.base_ms, self.scales, self.own_ms,
                              budget_ms)

    def as_json(self) -> dict[str, Any]:
        return {"version": CACHE_VERSION, "scene": self.scene, "renderer": self.renderer,
                "size": list(self.size), "frame": self.frame, "frame_ms": self.frame_ms,
                "base_ms": self.base_ms,
                "effects": {n: {"doc": t.doc, "own": t.own, "reference": t.reference,
                                "scale": t.scale,
                                "options": [{"point": dict(o.point), "ms": o.ms,
                                             "error": o.error, "raw_error": o.raw_error}
                                            for o in t.options]}
                            for n, t in self.effects.items()},
                "own_ms": dict(self.own_ms), "scales": [r.as_json() for r in self.scales]}

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> Tables:
        effects = {n: EffectTable(n, e["doc"], dict(e["own"]), dict(e["reference"]),
                                  float(e["scale"]),
                                  [Option(dict(o["point"]), float(o["ms"]), float(o["error"]),
                                          float(o["raw_error"])) for o in e["options"]])
                   for n, e in data["effects"].items()}
        return cls(data["scene"], data["renderer"], tuple(data["size"]), int(data["frame"]),
                   float(data["frame_ms"]), float(data["base_ms"]), effects,
                   {k: float(v) for k, v in data.get("own_ms", {}).items()},
                   [ScaleRow.from_json(r) for r in data.get("scales", ())])


def point_overrides(effect: str, point: Mapping[str, Any]) -> list[Override]:
    """A table point of ``effect`` as overrides of its section's keys (tuples as lists, as a
    scene file holds them); a point's key may name a key of one entry of an array of tables
    (``emitters[0].rate``: the override ``particles.emitters[0].rate``)."""
    return [Override((effect, *parse_key(k)), list(v) if isinstance(v, tuple) else v)
            for k, v in sorted(point.items())]


@dataclass
class Measured:
    ms: dict[str, float]               # per effect: pass ms (+ its share of the step)
    frame_ms: float
    rgb: np.ndarray


def measure(ctx: Any, config: SceneConfig, frame: int, repeats: int) -> Measured:
    """Frame ``frame`` of ``config`` after its warm-up; medians over ``repeats`` frames."""
    host = SceneHost(ctx, config)
    try:
        host.collect_stats = True
        first = max(0, frame - repeats)
        host.frame(first)                          # warm-up: compiles, replays the steps
        simulating = [spec.name for spec, p, _ in host.passes
                      if p.simulation is not None]
        per: dict[str, list[float]] = {}
        frames: list[float] = []
        for i in range(first + 1, first + 1 + repeats):
            host.frame(i)
            stats = host.stats
            frames.append(stats.ms)
            share = stats.step_ms / len(simulating) if simulating else 0.0
            for p in stats.passes:
                per.setdefault(p.name, []).append(p.ms + (share if p.name in simulating
                                                          else 0.0))
        return Measured({k: statistics.median(v) for k, v in per.items()},
                        statistics.median(frames), host.read_rgb())
    finally:
        host.release()


def rmse(a: np.ndarray, b: np.ndarray) -> float:
    d = a.astype(np.float64) - b.astype(np.float64)
    return float(np.sqrt(np.mean(d * d)))


def measure_tables(ctx: Any, renderer: str, name: str, config: SceneConfig,
                   tunings: Mapping[str, Tuning], frame: int, repeats: int,
                   say: Callable[[str], None] = lambda text: None) -> Tables:
    """The tables of every effect of ``config`` that has a tuning (see the module)."""
    own = measure(ctx, config, frame, repeats)
    built = [n for n in config.passes if n in tunings]
    base = own.frame_ms - sum(own.ms.get(n, 0.0) for n in built)
    tables = Tables(name, renderer, config.render.size, frame, own.frame_ms, max(base, 0.0),
                    own_ms={n: own.ms.get(n, 0.0) for n in built})
    for effect in built:
        tuning, settings = tunings[effect], config.passes[effect]
        points = [dict(p) for p in tuning.points(settings)]
        reference = dict(tuning.reference(settings))
        say(f"tune: {effect}: reference {reference}")
        ref = measure(ctx, apply_overrides(config, point_overrides(effect, reference)), frame,
                      repeats)
        raw: list[tuple[dict[str, Any], float, float]] = []
        for k, point in enumerate(points, 1):
            got = measure(ctx, apply_overrides(config, point_overrides(effect, point)), frame,
                          repeats)
            err = rmse(got.rgb, ref.rgb)
            raw.append((point, got.ms.get(effect, 0.0), err))
            say(f"tune: {effect} {k}/{len(points)} {point}: {got.ms.get(effect, 0.0):.1f} ms, "
                f"RMSE {err:.2f}")
        scale = max((e for _, _, e in raw), default=0.0) or 1.0
        table = EffectTable(effect, tuning.doc, tuning.own_point(settings), reference, scale,
                            [Option(p, ms, e / scale, e) for p, ms, e in raw])
        tables.effects[effect] = table
    tables.scales = measure_scales(config, built, lambda c: measure(ctx, c, frame, repeats),
                                   say)
    return tables


def cache_key(config: SceneConfig, renderer: str, frame: int, repeats: int,
              tunings: Mapping[str, Tuning]) -> str:
    """What the tables depend on: the scene's content (with the simulations' and shaders'
    code), the renderer, the size, the frame, the repeats and every effect's candidates."""
    candidates = {n: {"points": [dict(p) for p in t.points(config.passes[n])],
                      "reference": dict(t.reference(config.passes[n]))}
                  for n, t in sorted(tunings.items()) if n in config.passes}
    text = json.dumps({"scene": scene_key(config, renderer), "size": list(config.render.size),
                       "scale": config.render.scale, "upscaler": config.render.upscaler,
                       "scales": scale_points(config), "frame": frame, "repeats": repeats,
                       "candidates": candidates, "version": CACHE_VERSION},
                      sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:24]


def cached_tables(cache_dir: Path | None, key: str, make: Callable[[], Tables]
                  ) -> tuple[Tables, bool]:
    """(tables, whether they came from the cache) - measured by ``make()`` when not cached
    (then written, whole or not at all)."""
    path = cache_dir / f"{key}.json" if cache_dir is not None else None
    if path is not None and path.is_file():
        try:
            data = json.loads(path.read_text())
            if data.get("version") == CACHE_VERSION:
                return Tables.from_json(data), True
        except (OSError, ValueError, KeyError, TypeError):
            pass                                        # a bad cache entry is measured again
    tables = make()
    if path is not None:
        path.parent.mkdir(parents=True, exist_ok=True)
        write_bytes_atomic(path, json.dumps(tables.as_json(), indent=1).encode())
    return tables, False


def chosen_overrides(options: Mapping[str, Option]) -> list[Override]:
    """The overrides of a choice (``str()`` of each: its ``--set`` line)."""
    return [s for name, o in sorted(options.items()) for s in point_overrides(name, o.point)]
