"""``noisefx bench particles``: ms per step of a particle pool through transform feedback
against the same step vectorised in numpy (:mod:`noisefx.effects.particles.twin.step`) on the same
machine, in one run.

Both sides step the same pool in the same field with the same integrator: the scene
``particles`` pool (200,000 particles on its disk emitter, RK2, up to 4 CFL substeps, its ball
and ground), in three fields (:data:`ROWS`): the scene's own (vortex + grid fluid baked on a
grid once per step, one trilinear fetch per RK stage; the twin bakes the same grid from the
exact float64 field), the exact vortex + the grid fluid (its velocity texture read back once
for the twin), and the exact vortex alone. The grid fluid's own step is timed on neither
side (the same work for both; ``noisefx report particles`` has its ms). Each side starts from
the same state: the pool after ``warm`` GPU steps (every particle born and moving). GPU: wall
clock around ``ctx.finish()`` per step, median; numpy: wall clock per twin step
(:func:`noisefx.effects.particles.twin.step.step`, after
:func:`noisefx.effects.particles.twin.field.bake` for the baked field), median (float64,
single-threaded numpy).

Both sides step a :class:`~noisefx.effects.particles.studies.standalone.Standalone` pool. With the
fluid, a second table says where the scene's own step goes (:func:`step_parts`: the fluid's
step, the bake, the transform feedback).
"""

from __future__ import annotations

import dataclasses
import statistics
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from noisefx.effects.particles.params import step_time
from noisefx.effects.particles.particles import stepper_of
from noisefx.effects.particles.studies import scaling
from noisefx.effects.particles.studies.standalone import Standalone
from noisefx.effects.particles.twin import field as twin_field
from noisefx.effects.particles.twin import step as twin_step
from noisefx.passes.api import BuildContext
from noisefx.schema.override import Override
from noisefx.study.harness import Bench, BenchResult, Session
from noisefx.study.options import non_negative_int, option, override_arg, positive_int

WARM_STEPS = 150                 # GPU steps before timing: 5 s at 30 fps, the particles
                                 # scene's pool (200,000 at 50,000/s) all born (at 40 steps,
                                 # the value before, a third of it was)
GPU_STEPS = 20
NUMPY_STEPS = 3
GOAL_RATIO = 5.0
# the pool's own share of the step keeps its saved key, "transform feedback", whichever stepper
# ran it (particles.stepper: a compute kernel on llvmpipe); the tables call it what it is
PART_LABELS = {"transform feedback": "spawn + advect"}


# -- the benchmark -------------------------------------------------------------------------------

@dataclass
class BenchRow:
    name: str
    count: int
    integrator: str
    gpu_ms: float
    numpy_ms: float
    substeps: float              # mean substeps per moving particle (the twin's count)

    @property
    def ratio(self) -> float:
        return self.numpy_ms / self.gpu_ms if self.gpu_ms > 0 else float("inf")

    def as_json(self) -> dict[str, Any]:
        return {**dataclasses.asdict(self), "ratio": self.ratio}


@dataclass
class BenchReport:
    renderer: str
    rows: list[BenchRow]
    warm: int = WARM_STEPS           # GPU steps before timing
    steps: int = GPU_STEPS           # timed GPU steps per row (numpy: NUMPY_STEPS at most)
    stepper: str = "feedback"        # the GPU stepper the rows ran (particles.stepper, resolved)

    @property
    def numpy_steps(self) -> int:
        return min(NUMPY_STEPS, self.steps)

    def as_json(self) -> dict[str, Any]:
        return {"renderer": self.renderer, "goal_ratio": GOAL_RATIO, "warm_steps": self.warm,
                "gpu_steps": self.steps, "numpy_steps": self.numpy_steps,
                "stepper": self.stepper, "rows": [r.as_json() for r in self.rows]}


ROWS = (("scene: baked vortex + fluid", True, True),     # (name, fluid, baked)
        ("exact vortex + fluid", True, False),
        ("exact vortex", False, False))


def scene_settings(session: Session, count: int | None = None, fluid: bool = True,
                   baked: bool | None = None, overrides: Sequence[Override] = ()
                   ) -> tuple[Any, tuple[Any, ...], float]:
    """The bundled ``particles`` scene's (settings, solids, dt) with ``count`` particles, the
    fluid on or off, the vortex baked on its grid or exact (None: as the scene says)."""
    cfg = session.with_overrides(session.need_scenes().load("particles"), list(overrides))
    s = cfg.passes["particles"]
    if count is not None:
        s = dataclasses.replace(s, count=int(count))
    if not fluid:
        s = dataclasses.replace(s, fluid=dataclasses.replace(s.fluid, enabled=False))
    if baked is False:
        s = dataclasses.replace(s, vortex=dataclasses.replace(s.vortex, grid=(0, 0, 0)))
    solids = session.need_scenes().services(cfg).solids
    return s, tuple(solids), 1.0 / cfg.render.fps


def _median_ms(work: Callable[[], object], repeats: int, finish: Callable[[], None]) -> float:
    times = []
    for _ in range(repeats):
        finish()
        start = time.perf_counter()
        work()
        finish()
        times.append((time.perf_counter() - start) * 1000.0)
    return statistics.median(times)


def bench_row(build: BuildContext, name: str, settings: Any, solids: Sequence[Any], dt: float,
              gpu_steps: int = GPU_STEPS, numpy_steps: int = NUMPY_STEPS,
              warm: int = WARM_STEPS) -> BenchRow:
    """GPU and numpy ms per step of ``settings``' pool, from the state after ``warm`` steps.

    Both sides do the particles' step: with a baked grid that includes the bake (the GPU's
    compute pass; the twin's exact field at the cell centres,
    :func:`~noisefx.effects.particles.twin.field.bake`); the grid fluid's own step is left out of
    both (its texture is read once for the twin)."""
    ctx = build.ctx
    with Standalone(build, settings, solids, seed=7, dt=dt) as sa:
        for _ in range(warm):
            sa.step()
        ctx.finish()
        start, index = sa.state(), sa.index
        sim = sa.sim
        fluid = sim.fluid
        if fluid is not None:                      # the grid's step is not what is compared
            fluid_step = fluid.step
            fluid.step = lambda *a, **k: None      # type: ignore[method-assign]
        try:
            gpu = _median_ms(lambda: sa.step(index=index), gpu_steps, ctx.finish)
        finally:
            if fluid is not None:
                fluid.step = fluid_step            # type: ignore[method-assign]
        params = sa.params()
        t = step_time(settings, index, dt)
        sampler = twin_field.FluidSampler.of(fluid) if fluid is not None else None
        results: list[twin_step.StepResult] = []

        def numpy_step() -> None:
            if sim.bake is not None:
                grid = twin_field.bake(settings, t, sim.seed, solids, fluid=sampler)
                drift = np.asarray(settings.drift, dtype=np.float64)
                field: twin_field.Field = lambda p, off: drift + grid(p)  # noqa: E731
            else:
                field = twin_field.scene_field(settings, t, sim.seed, solids, fluid=sampler)
            results.append(twin_step.step(start, params, field))

        cpu = _median_ms(numpy_step, numpy_steps, lambda: None)
        counts = results[-1].substep_counts
        moving = counts[counts > 0]
        return BenchRow(name, settings.count, settings.integrator, gpu, cpu,
                        float(moving.mean()) if len(moving) else 0.0)


def step_parts(build: BuildContext, settings: Any, solids: Sequence[Any], dt: float,
               steps: int = 2 * GPU_STEPS, warm: int = WARM_STEPS) -> dict[str, float]:
    """Where the scene's step goes: mean ms per step (wall clock, ``ctx.finish()`` around
    each part) of the grid fluid's step, the vortex bake and the rest (uniforms and the
    transform feedback of the pool), over ``steps`` steps of the running pool after ``warm``.
    Means, not medians: with key bakes (``bake_every``) most steps only mix, a few bake."""
    ctx = build.ctx
    spent = {"fluid": 0.0, "bake": 0.0, "step": 0.0}

    def timed(part: str, work: Callable[..., Any]) -> Callable[..., Any]:
        def run(*args: Any, **kwargs: Any) -> Any:
            ctx.finish()
            start = time.perf_counter()
            out = work(*args, **kwargs)
            ctx.finish()
            spent[part] += (time.perf_counter() - start) * 1000.0
            return out
        return run

    with Standalone(build, settings, solids, seed=7, dt=dt) as sa:
        for _ in range(warm):
            sa.step()
        sim = sa.sim
        for part, owner in (("fluid", sim.fluid), ("bake", sim.bake)):
            if owner is not None:
                owner.step = timed(part, owner.step)       # type: ignore[method-assign]
        whole = timed("step", sa.step)
        for _ in range(steps):
            whole()
    means = {k: v / steps for k, v in spent.items()}
    means["transform feedback"] = means["step"] - means["fluid"] - means["bake"]
    return means


def parts_table(parts: dict[str, float], count: int, steps: int,
                warm: int = WARM_STEPS) -> str:
    """The step's parts as a Markdown table (ms and share of the step)."""
    total = parts["step"]
    lines = [f"The scene's step, part by part: mean ms per step over {steps} steps of the "
             f"running pool ({count} particles, after {warm} steps), wall clock around "
             "ctx.finish() per part.", "", "| part | ms | share |", "|---|---|---|"]
    for part in ("fluid", "bake", "transform feedback", "step"):
        share = parts[part] / total if total > 0 else float("nan")
        lines.append(f"| {PART_LABELS.get(part, part)} | {parts[part]:.1f} | {share:.0%} |")
    return "\n".join(lines)


def bench(session: Session, count: int = 200_000, overrides: Sequence[Override] = (),
          fluid: bool = True, progress: Callable[[str], None] | None = None,
          warm: int = WARM_STEPS, steps: int = GPU_STEPS) -> BenchReport:
    """The rows of :data:`ROWS` (``fluid`` False: only those without the fluid), each timed
    over ``steps`` GPU steps (numpy: at most NUMPY_STEPS) after ``warm``."""
    report = BenchReport(session.renderer, [], warm, steps)
    rows = report.rows
    for name, with_fluid, baked in ROWS:
        if with_fluid and not fluid:
            continue
        if progress:
            progress(name)
        s, solids, dt = scene_settings(session, count, with_fluid, None if baked else False,
                                       overrides)
        if baked and not s.vortex.baked:
            continue                                # the scene (or --set) does not bake
        report.stepper = stepper_of(s.stepper, session.renderer)
        rows.append(bench_row(session.build_context("particles"), name, s, solids, dt,
                              gpu_steps=steps, numpy_steps=report.numpy_steps, warm=warm))
    return report


def table(report: BenchReport) -> str:
    lines = [f"Renderer: {report.renderer}; ms per step (median): the GPU step by "
             f"{report.stepper} (`particles.stepper`; wall clock around ctx.finish(), "
             f"{report.steps} steps) vs the float64 numpy "
             f"twin of the same step ({report.numpy_steps} steps), the same pool, field and "
             f"integrator (scene `particles`, after {report.warm} steps); goal: numpy / GPU >= "
             f"{GOAL_RATIO:g}.", "",
             "| field | particles | integrator | substeps | GPU ms | numpy ms "
             "| numpy / GPU | goal |", "|---|---|---|---|---|---|---|---|"]
    for r in report.rows:
        lines.append(f"| {r.name} | {r.count} | {r.integrator} | {r.substeps:.2f} | "
                     f"{r.gpu_ms:.1f} | {r.numpy_ms:.0f} | {r.ratio:.1f}x | "
                     f"{'met' if r.ratio >= GOAL_RATIO else 'not met'} |")
    return "\n".join(lines)


# -- the command: noisefx bench particles ---------------------------------------------------------

@dataclass(frozen=True)
class ParticlesOptions:
    """``noisefx bench particles``'s options."""

    count: int = option(200_000, "particles in the pool (default 200000)", type=positive_int)
    fluid: bool = option(True, "only the exact vortex row (no rows with the grid fluid)",
                         flags=("--no-fluid",), action="store_false")
    sets: tuple[Override, ...] = option([], "override a key of the particles scene",
                                        flags=("--set",), type=override_arg, action="append",
                                        metavar="SECTION.KEY=V")
    scaling: bool = option(False, "instead: the scene's step at COUNT / 8, / 4, / 2 and COUNT "
                           "particles (rates scaled with the pool) and the line through them "
                           "(ms per 100,000 particles; e.g. --count 1000000 --scaling)",
                           action="store_true")
    warm: int = option(WARM_STEPS, f"GPU steps before timing (default {WARM_STEPS}: the "
                       "scene's pool all born)", type=non_negative_int, metavar="N")
    steps: int = option(GPU_STEPS, f"timed GPU steps per row (default {GPU_STEPS}; the numpy "
                        f"twin at most {NUMPY_STEPS}, the part-by-part table twice N)",
                        type=positive_int, metavar="N")


def _check(session: Session, args: ParticlesOptions) -> None:
    scene_settings(session, args.count, args.fluid, overrides=args.sets)   # before any GL


def _run(session: Session, args: ParticlesOptions) -> BenchResult:
    if args.scaling:
        return _scaling(session, args)
    report = bench(session, args.count, args.sets, args.fluid, progress=session.say,
                   warm=args.warm, steps=args.steps)
    text, data = table(report), report.as_json()
    if args.fluid:
        session.say("the scene's step, part by part")
        s, solids, dt = scene_settings(session, args.count, overrides=args.sets)
        parts = step_parts(session.build_context("particles"), s, solids, dt,
                           steps=2 * args.steps, warm=args.warm)
        text += "\n\n" + parts_table(parts, s.count, 2 * args.steps, args.warm)
        data["step_parts"] = parts
    return BenchResult(text, data)


def _scaling(session: Session, args: ParticlesOptions) -> BenchResult:
    """``--scaling``: the step's parts at fractions of ``--count`` and the fitted line."""

    s, solids, dt = scene_settings(session, overrides=args.sets)

    def parts(settings: Any) -> dict[str, float]:
        return step_parts(session.build_context("particles"), settings, solids, dt,
                          steps=args.steps, warm=args.warm)

    rows = scaling.scaling_rows(parts, s, args.count, progress=session.say)
    text, data = scaling.table(rows, args.steps, args.warm)
    stepper = stepper_of(s.stepper, session.renderer)
    return BenchResult(f"Renderer: {session.renderer}; the pool stepped by {stepper} "
                       f"(`particles.stepper`).\n\n{text}",
                       {"renderer": session.renderer, "warm_steps": args.warm,
                        "gpu_steps": args.steps, "stepper": stepper, "scaling": data})


BENCHES = (Bench(
    name="particles",
    help="ms per step of the particle pool: the GPU step vs the numpy twin",
    description="Step the particles scene's pool on the GPU (particles.stepper: transform "
    "feedback, or a compute kernel: auto picks compute on llvmpipe) and through the "
    "same step vectorised in numpy (noisefx.effects.particles.twin.step: same field, same "
    "integrator) and print both ms per step and their ratio.",
    options=ParticlesOptions, check=_check, run=_run),)
