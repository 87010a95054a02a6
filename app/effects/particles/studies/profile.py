"""``noisefx bench particles-profile``: where a scene's particle step goes, part by part, and
what each cheaper setting of its fixed part saves and costs, measured in one run.

The scene's pool (the showcase's by default: its emitters placed on its ground, its solids)
is stepped as the host steps it, in a standalone build (:class:`~noisefx.effects.particles.
studies.standalone.Standalone`) with the scene's services, once per variant of
:data:`VARIANTS` (the scene's settings first), all variants stepping in turn, step by step,
so the machine's load falls on all of them alike. Each step's parts are timed with wall clock
around ``ctx.finish()``: the grid fluid's step, the vortex bake, the stepper's pass (``spawn +
advect``: the spawn, the advection and the collisions in one transform-feedback vertex pass or
one compute dispatch, ``particles.stepper``); the spawn's share is that pass of the scene's
settings less that of a copy whose step shader takes every spawn at its emitter's centre
(``PARTICLES_PROFILE_NO_SPAWN``: no random numbers, no shape; a profiling variant only, its
pool is not the scene's), the advection the rest. Medians over
the timed steps (the bake's mean: with key bakes only some steps bake); the variants take
turns at going first, so none is always first after the Python work in between.

Each variant's error against the scene's settings: the relative L2 difference of the pools'
densities (every live particle binned on the fluid's box in cells of 4 fluid cells, counts
over the pool) after the same steps. Every variant draws the scene's random numbers (its
seed), so its error is what the setting changes; the same settings with another seed (the
``seed + 1`` row) give the scale of the plume's own variability: an error far below it is
a change no viewer could tell from another run of the same plume.
"""

from __future__ import annotations

import dataclasses
import statistics
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from noisefx.effects.particles.particles import grounded, stepper_of
from noisefx.effects.particles.studies.scaling import scaled
from noisefx.effects.particles.studies.standalone import Standalone
from noisefx.schema.override import Override
from noisefx.study.harness import Bench, BenchResult, Session
from noisefx.study.options import non_negative_int, option, override_arg, positive_int

WARM_STEPS = 150                 # the showcase's frame 150 (its smoke's life is 4 s: all born)
STEPS = 12                       # a multiple of the key bakes' 2 and 4
BIN_CELLS = 4                    # fluid cells per side of a density bin
OTHER_STEPPER = {"feedback": "compute", "compute": "feedback"}


def _fluid(s: Any, **kw: Any) -> Any:
    return dataclasses.replace(s, fluid=dataclasses.replace(s.fluid, **kw))


def _vortex(s: Any, **kw: Any) -> Any:
    return dataclasses.replace(s, vortex=dataclasses.replace(s.vortex, **kw))


def _half_pool(s: Any) -> Any:
    half = scaled(s, s.count // 2)        # the same lifetimes, half the rates
    return dataclasses.replace(half, brightness=2.0 * s.brightness)


def _coarse(s: Any) -> Any:
    cells = tuple(max(4, round(0.75 * c)) for c in s.fluid.cells)
    grid = tuple(max(2, round(0.75 * c)) if c else 0 for c in s.vortex.grid)
    return _vortex(_fluid(s, cells=cells), grid=grid)


# name -> the scene's settings changed; "scene" first (the reference)
VARIANTS: tuple[tuple[str, Callable[[Any], Any]], ...] = (
    ("scene", lambda s: s),
    ("bake_every x2", lambda s: _vortex(s, bake_every=2 * s.vortex.bake_every)),
    ("fluid iterations / 2", lambda s: _fluid(s, iterations=max(1, s.fluid.iterations // 2))),
    ("both of the above", lambda s: _fluid(_vortex(s, bake_every=2 * s.vortex.bake_every),
                                           iterations=max(1, s.fluid.iterations // 2))),
    ("fluid and bake cells x0.75", _coarse),
    ("half the pool (rates / 2, brightness x2)", _half_pool),
)


@dataclass
class Run:
    """One variant's pool and the ms of its timed steps, part by part."""

    name: str
    sa: Standalone
    ms: dict[str, list[float]] = dataclasses.field(default_factory=dict)
    spent: dict[str, float] = dataclasses.field(default_factory=dict)

    def __post_init__(self) -> None:
        sim = self.sa.sim
        for part, owner in (("fluid", sim.fluid), ("bake", sim.bake)):
            self.spent[part] = 0.0
            if owner is not None:
                owner.step = self._timed(part, owner.step)      # type: ignore[method-assign]

    def _timed(self, part: str, work: Callable[..., Any]) -> Callable[..., Any]:
        ctx = self.sa.ctx

        def run(*args: Any, **kwargs: Any) -> Any:
            ctx.finish()
            start = time.perf_counter()
            out = work(*args, **kwargs)
            ctx.finish()
            self.spent[part] += (time.perf_counter() - start) * 1000.0
            return out
        return run

    def step(self, timed: bool = True) -> None:
        """One step; ``timed``: its parts' ms kept."""
        ctx = self.sa.ctx
        for part in self.spent:
            self.spent[part] = 0.0
        ctx.finish()
        start = time.perf_counter()
        self.sa.step()
        ctx.finish()
        whole = (time.perf_counter() - start) * 1000.0
        if not timed:
            return
        parts = {**self.spent, "step": whole,
                 "spawn + advect": whole - sum(self.spent.values())}
        for part, value in parts.items():
            self.ms.setdefault(part, []).append(value)

    def medians(self) -> dict[str, float]:
        """The median ms of each part over the timed steps, but the bake's mean (with key
        bakes most steps only mix and a few bake: its median would hide the bakes)."""
        out = {k: statistics.median(v) for k, v in self.ms.items()}
        out["bake"] = statistics.fmean(self.ms["bake"])
        return out


def density(state: np.ndarray, settings: Any) -> np.ndarray:
    """The live particles binned on ``settings``' fluid box (cells of :data:`BIN_CELLS` of its
    fluid cells; the reference's for every variant), counts over the pool's size."""
    lo, hi = np.asarray(settings.fluid.lo), np.asarray(settings.fluid.hi)
    bins = [max(1, c // BIN_CELLS) for c in settings.fluid.cells]
    pos = state["pos_age"][:, :3].astype(np.float64)
    live = (state["pos_age"][:, 3] >= 0.0) & np.isfinite(pos).all(axis=1)
    hist, _ = np.histogramdd(pos[live], bins=bins, range=list(zip(lo, hi, strict=True)))
    return hist / len(state)


def density_error(a: np.ndarray, b: np.ndarray) -> float:
    """|a - b| / |b| (L2) of two densities."""
    return float(np.linalg.norm(a - b) / max(np.linalg.norm(b), 1e-30))


def scene_pool(session: Session, scene: str, overrides: Sequence[Override]
               ) -> tuple[Any, Any, float]:
    """The scene's particle settings (emitters placed on its ground), services and dt."""
    cfg = session.scene(scene, overrides)
    if "particles" not in cfg.passes:
        raise ValueError(f"scene {scene!r} has no [particles]")
    services = session.need_scenes().services(cfg)
    return grounded(cfg.passes["particles"], services.ground), services, 1.0 / cfg.render.fps


def profile(session: Session, scene: str = "showcase", overrides: Sequence[Override] = (),
            warm: int = WARM_STEPS, steps: int = STEPS,
            variants: Sequence[tuple[str, Callable[[Any], Any]]] = VARIANTS
            ) -> dict[str, Any]:
    """Every variant's parts (medians, ms) and density error, and the spawn's share. Beside
    the variants, the scene's settings with the other stepper than the scene's (``stepper
    compute`` or ``stepper feedback``: the same pool, its pass timed in the same run)."""
    s, services, dt = scene_pool(session, scene, overrides)
    seed = 7
    stepper = stepper_of(s.stepper, session.renderer)
    other = OTHER_STEPPER[stepper]
    cases = [(name, change(s), seed, {}) for name, change in variants]
    cases += [(f"stepper {other}", dataclasses.replace(s, stepper=other), seed, {}),
              ("seed + 1", s, seed + 1, {}),
              ("scene, no spawn", s, seed, {"PARTICLES_PROFILE_NO_SPAWN": 1})]
    runs = []
    for name, settings, case_seed, defines in cases:
        build = session.build_context("particles", seed=0, services=services)
        runs.append(Run(name, Standalone(build, settings, services.solids, seed=case_seed,
                                         dt=dt, defines=defines)))
    try:
        for i in range(warm):
            if i % 25 == 0:
                session.say(f"warm-up: step {i} of {warm}")
            for r in runs:
                r.step(timed=False)
        for i in range(steps):
            session.say(f"timed step {i + 1} of {steps}")
            turn = i % len(runs)                # each variant first as often as the others
            for r in runs[turn:] + runs[:turn]:
                r.step()
        pool = runs[0].sa.state()
        ref = density(pool, s)
        rows = []
        for r, (_, settings, _, _) in zip(runs, cases, strict=True):
            state = r.sa.state()
            rows.append({"variant": r.name, **r.medians(), "count": settings.count,
                         "stepper": r.sa.sim.stepper,
                         "same_pool": state.tobytes() == pool.tobytes(),
                         "density_error": density_error(density(state, s), ref)})
    finally:
        for r in runs:
            r.sa.release()
    scene_row, no_spawn = rows[0], rows[-1]
    spawn = scene_row["spawn + advect"] - no_spawn["spawn + advect"]
    return {"scene": scene, "warm": warm, "steps": steps, "count": s.count, "rows": rows,
            "stepper": stepper,
            "parts": {"fluid": scene_row["fluid"], "bake": scene_row["bake"], "spawn": spawn,
                      "advect": scene_row["spawn + advect"] - spawn,
                      "step": scene_row["step"]}}


def plain_look(settings: Any) -> Any:
    """``settings`` with every emitter's look at its default (no size, growth, fade-in or
    light: the plain sprites)."""
    emitters = tuple(dataclasses.replace(e, size=1.0, grow=0.0, fade_in=0.0,
                                         albedo=(0.0, 0.0, 0.0)) for e in settings.emitters)
    return dataclasses.replace(settings, emitters=emitters)


def look_cost(session: Session, scene: str, overrides: Sequence[Override] = (),
              start: int = WARM_STEPS, frames: int = 6) -> dict[str, float]:
    """The particles pass's ms (the sprites: median over ``frames`` frames from ``start``,
    the scene's own size) with the scene's look and with it off, the two hosts' frames
    interleaved."""
    cfg = session.scene(scene, overrides)
    plain = dataclasses.replace(cfg, passes={**cfg.passes,
                                             "particles": plain_look(cfg.passes["particles"])})
    ms: dict[str, list[float]] = {"look": [], "plain": []}
    with session.host(cfg) as looked, session.host(plain) as bare:
        hosts = {"look": looked, "plain": bare}
        for host in hosts.values():
            host.collect_stats = True
            host.frame(start - 1)
        for i in range(start, start + frames):
            for name, host in hosts.items():
                host.frame(i)
                ms[name] += [p.ms for p in host.stats.passes if p.name == "particles"]
    return {f"{k} ms": statistics.median(v) for k, v in ms.items()}


def table(data: dict[str, Any], renderer: str) -> str:
    """The parts and the variants as Markdown."""
    p = data["parts"]
    lines = [f"Renderer: {renderer}. Scene `{data['scene']}`'s particle step ({data['count']} "
             f"particles, stepper {data['stepper']}), medians of {data['steps']} steps after "
             f"{data['warm']}, every variant stepped in turn; wall clock around ctx.finish() "
             "per part.", "",
             "| part | ms | share |", "|---|---|---|"]
    lines += [f"| {k} | {p[k]:.1f} | {p[k] / p['step']:.0%} |"
              for k in ("fluid", "bake", "spawn", "advect", "step")]
    lines += ["", "advect: the stepper's pass less the spawn (collisions and the ground "
              "included); spawn: the scene's stepper's pass less a copy's whose spawns "
              "skip the random numbers and the shape.", "",
              "| variant | particles | stepper | fluid ms | bake ms | spawn + advect ms | "
              "step ms | density error |", "|---|---|---|---|---|---|---|---|"]
    lines += [f"| {r['variant']} | {r['count']} | {r['stepper']} | {r['fluid']:.1f} | "
              f"{r['bake']:.1f} | {r['spawn + advect']:.1f} | {r['step']:.1f} | "
              f"{r['density_error']:.3f} |" for r in data["rows"]]
    lines += ["", "density error: relative L2 of the pool's density against the scene's "
              "settings after the same steps (the same seed); `seed + 1` (another seed, the "
              "same settings): the plume's own variability, for scale."]
    other = next((r for r in data["rows"] if r["variant"].startswith("stepper ")), None)
    if other is not None:
        same = "the same pool, bit for bit" if other["same_pool"] else "NOT the same pool"
        lines += ["", f"`{other['variant']}`: the scene's settings stepped by the other "
                  f"stepper ({same}): its spawn + advect {other['spawn + advect']:.1f} ms "
                  f"against the scene's {data['rows'][0]['spawn + advect']:.1f} ms."]
    if "look" in data:
        c = data["look"]
        lines += ["", f"The sprites (the particles pass, median of {c['frames']} frames from "
                  f"{data['warm']}, the scene's size), the scene's look against it off (every "
                  "emitter's size, grow, fade_in and albedo at their defaults), frames "
                  f"interleaved: {c['look ms']:.1f} ms against {c['plain ms']:.1f} ms."]
    return "\n".join(lines)


@dataclass(frozen=True)
class ProfileOptions:
    """``noisefx bench particles-profile``'s options."""

    scene: str = option("showcase", "the scene whose particle step is profiled (default "
                        "showcase)", flags=("--scene",), metavar="SCENE")
    sets: tuple[Override, ...] = option([], "override a key of the scene",
                                        flags=("--set",), type=override_arg, action="append",
                                        metavar="SECTION.KEY=V")
    warm: int = option(WARM_STEPS, f"steps before timing (default {WARM_STEPS})",
                       type=non_negative_int, metavar="N")
    steps: int = option(STEPS, f"timed steps per variant (default {STEPS})",
                        type=positive_int, metavar="N")
    frames: int = option(0, "also time the sprites over N frames from --warm, the scene's "
                         "look against it off (default 0: not)", type=non_negative_int,
                         metavar="N")


def _check(session: Session, args: ProfileOptions) -> None:
    scene_pool(session, args.scene, args.sets)                  # before any GL


def _run(session: Session, args: ProfileOptions) -> BenchResult:
    data = profile(session, args.scene, args.sets, args.warm, args.steps)
    data["renderer"] = session.renderer
    if args.frames:
        session.say("the sprites, the look on and off")
        data["look"] = {"frames": args.frames, **look_cost(
            session, args.scene, args.sets, max(args.warm, 1), args.frames)}
    return BenchResult(table(data, session.renderer), data)


BENCHES = (Bench(
    name="particles-profile",
    help="a scene's particle step part by part (fluid, bake, spawn, advect) and cheaper "
    "settings of its fixed part, ms and error, in one run",
    description="Step a scene's particle pool (the showcase's by default) once per variant of "
    "its fixed part (the vortex's key bakes, the fluid's iterations and cells, the pool) and "
    "with the other stepper (particles.stepper), steps interleaved, and print each part's "
    "median ms and each variant's density error against the scene's settings.",
    options=ProfileOptions, check=_check, run=_run),)
