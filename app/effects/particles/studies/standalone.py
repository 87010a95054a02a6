"""A particle pool outside any scene: what the particles' tests, sweep and benchmark step.

:class:`Standalone` is a :class:`~noisefx.effects.particles.particles.ParticleSimulation` in a
standalone build context the scene layer makes (``session.build_context("particles")`` in a
study, ``noisefx.scene.standalone.standalone_build`` in tests), with a framebuffer bound for
the transform feedback and the host's :class:`~noisefx.passes.api.StepInputs`, plus the
twin's parameters and field for the same step (:mod:`noisefx.effects.particles.twin.step`). The
solids are the caller's (the world's, as the solids service hands them to the pass).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from noisefx.effects.particles.params import StepParams, step_time
from noisefx.effects.particles.particles import ParticleSimulation
from noisefx.effects.particles.twin import field as twin_field
from noisefx.effects.particles.twin import step as twin_step
from noisefx.passes.api import BuildContext, StepInputs


class Standalone:
    """A :class:`~noisefx.effects.particles.particles.ParticleSimulation` built outside a scene.

    The transform feedback needs a complete framebuffer bound (the host binds its targets
    before stepping): without one llvmpipe runs the draw and captures nothing, silently. Each
    :meth:`step` binds this object's 1x1 framebuffer first. It owns ``build`` (a standalone
    build context) and releases it with itself. ``defines``: extra defines of the step shader
    (a study's variants: :class:`~noisefx.effects.particles.particles.ParticleSimulation`).
    """

    def __init__(self, build: BuildContext, settings: Any, solids: Sequence[Any] = (),
                 seed: int = 0, dt: float = 1.0 / 30.0,
                 defines: dict[str, Any] | None = None) -> None:
        self.ctx, self.settings, self.solids, self.dt = build.ctx, settings, tuple(solids), dt
        self.build = build
        try:
            colour = self.build.res.texture("particles/standalone", (1, 1), 4)
            self.fbo = self.build.res.framebuffer("particles/standalone", [colour])
            self.sim = ParticleSimulation(self.build, settings, self.solids, defines)
        except BaseException:
            self.build.res.release()
            raise
        self.index = 0
        self.reset(seed)

    def reset(self, seed: int) -> None:
        """The pool before step 0 with ``seed`` (the host's reset); the next step is 0."""
        self.sim.reset(seed)
        self.index = 0

    def write(self, state: np.ndarray) -> None:
        """Replace the current pool (a :data:`~noisefx.effects.particles.limits.STATE_DTYPE`
        array of ``count``)."""
        if len(state) != self.settings.count:
            raise ValueError(f"{len(state)} particles for a pool of {self.settings.count}")
        self.sim.buffers[self.sim.current].write(np.ascontiguousarray(state).tobytes())

    def step(self, dt: float | None = None, index: int | None = None) -> None:
        """One GPU step ``index`` (default: the next) of ``dt`` (default: the fixed dt),
        starting at ``index * dt`` as the host's clock does (the particles clamp it:
        :func:`~noisefx.effects.particles.params.step_time`)."""
        dt = self.dt if dt is None else dt
        k = self.index if index is None else index
        self.fbo.use()
        self.sim.step(StepInputs(k, k * dt, dt))
        self.index = k + 1

    def state(self) -> np.ndarray:
        """The current pool (:meth:`ParticleSimulation.state`)."""
        return self.sim.state()

    def counters(self) -> dict[str, float]:
        """The step counters since the last call (then zeroed)."""
        return self.sim.take_counters()

    def params(self, dt: float | None = None) -> StepParams:
        """The twin's parameters of a step of ``dt`` (default: the fixed dt)."""
        return StepParams.of_simulation(self.sim, self.dt if dt is None else dt)

    def field(self, index: int, dt: float | None = None) -> twin_field.Field:
        """The twin's field for step ``index`` (the fluid and a baked grid as the GPU step
        sampled them: call after that step, they do not change until the next)."""
        dt = self.dt if dt is None else dt
        return twin_field.simulation_field(self.sim, step_time(self.settings, index, dt))

    def twin_step(self, state: np.ndarray, index: int, dt: float | None = None,
                  **kwargs: Any) -> twin_step.StepResult:
        """The twin of GPU step ``index`` from ``state``."""
        return twin_step.step(state, self.params(dt), self.field(index, dt), **kwargs)

    def release(self) -> None:
        """Release the build context and everything made in it."""
        self.build.res.release()

    def __enter__(self) -> Standalone:
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()
