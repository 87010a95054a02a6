"""The step's parameters, derived once from the settings for the GPU and the twin alike.

:class:`StepParams` is everything one step of ``glsl/particles/step.glsl`` reads besides the
state and the velocity field: the clamped step, the seed, the integrator, the substep limits
and the emitters (their share of the pool and their lifetime from
:class:`~noisefx.effects.particles.emitters.EmitterLayout`, their shape, centre, normal and
radius in simulation coordinates, rounded to the float32 values the GPU gets) and the solids
relative to the simulation origin.
:class:`~noisefx.effects.particles.particles.ParticleSimulation` builds one from its settings
and sets :meth:`StepParams.uniforms` on its step program; the float64 twin
(:func:`noisefx.effects.particles.twin.step.step`) steps with the same object
(:meth:`StepParams.of_simulation`), so there is no second derivation to drift apart.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from noisefx.effects.particles.emitters import EmitterLayout
from noisefx.effects.particles.limits import MAX_EMITTERS, SHAPES
from noisefx.effects.particles.vortex import finest_frequency
from noisefx.passes import solids as geometry
from noisefx.passes.ground import GroundMap


def step_dt(settings: Any, dt: float) -> float:
    """The host's step ``dt`` clamped to ``settings.max_dt`` (``u_dt``, before float32)."""
    return min(float(dt), settings.max_dt)


def step_time(settings: Any, index: int, dt: float) -> float:
    """The particles' clock at the start of step ``index`` of the host's ``dt``: ``index`` x
    the clamped step (:func:`step_dt`), the time the particles have moved by. The vortex's
    flow-noise clock runs on it (the exact field and the bake alike), so with a host step
    above ``max_dt`` the eddies turn no faster than the particles move through them; it
    depends on the step index only (frame N alone is frame N after 0 .. N-1). Without
    clamping it is the host's ``index * dt``, bit for bit."""
    return index * step_dt(settings, dt)


def cfl_length(settings: Any) -> float:
    """cfl / the finest frequency of the field (metres): substeps keep speed * h below it.
    The finest frequency is the vortex's finest octave (1 / its scale) or, with the grid
    fluid, its cell (1 / cell size) if that is finer; 0 when neither moves anything."""
    freqs = [finest_frequency(settings.vortex)]
    if settings.fluid.enabled:
        lo, hi = np.asarray(settings.fluid.lo), np.asarray(settings.fluid.hi)
        cell = float(np.min((hi - lo) / np.asarray(settings.fluid.cells)))
        freqs.append(1.0 / cell)
    f = max(freqs)
    return settings.cfl / f if f > 0 else 0.0


def relative_solids(solids: Sequence[Any] | geometry.SolidArrays, origin: Any
                    ) -> geometry.SolidArrays | None:
    """The solids with their centres relative to ``origin`` (simulation coordinates, as
    ``occluder_uniforms(solids, origin)`` gives the shader), None without any."""
    a = solids if isinstance(solids, geometry.SolidArrays) else geometry.solid_arrays(solids)
    if not len(a):
        return None
    return dataclasses.replace(a, center=a.center - np.asarray(origin, dtype=np.float64))


def _f32(x: Any) -> np.ndarray:
    """float32 values held in float64 (what the GPU gets, exactly)."""
    return np.asarray(x, dtype=np.float32).astype(np.float64)


@dataclass(frozen=True)
class StepParams:
    """Everything one step reads besides the state and the field: the step's uniforms."""

    dt: float                       # u_dt: the host's step clamped to max_dt (float32)
    seed: int                       # u_seed
    integrator: str                 # euler, rk2, rk4
    max_substeps: int
    cfl_length: float               # metres (float32); 0: no substeps
    first: np.ndarray               # (k,) first particle of each emitter
    shape: np.ndarray               # (k,) limits.SHAPES ids
    center: np.ndarray              # (k, 3) simulation coordinates (float32 values)
    normal: np.ndarray              # (k, 3) unit (float32 values)
    radius: np.ndarray              # (k,) (float32 values)
    life: np.ndarray                # (k,) seconds, share / rate (float32 values): what a
                                    # NaN/Inf lifetime is reset to
    solids: geometry.SolidArrays | None = None    # in simulation coordinates
    ground: GroundMap | None = None               # the ground baked, simulation coordinates

    @classmethod
    def of(cls, settings: Any, dt: float = 0.0, seed: int = 0,
           solids: Sequence[Any] = (), ground: GroundMap | None = None) -> StepParams:
        """The parameters of a pass with ``settings`` (:class:`ParticlesSettings`) and the
        world's ``solids`` stepping by ``dt`` (clamped to ``max_dt``: :func:`step_dt`) with
        seed ``seed``."""
        origin = np.asarray(settings.origin, dtype=np.float64)
        em = settings.emitters
        layout = EmitterLayout.of(settings)
        return cls(
            dt=float(np.float32(step_dt(settings, dt))),
            seed=int(seed) & 0xFFFFFFFF,
            integrator=settings.integrator,
            max_substeps=int(settings.max_substeps),
            cfl_length=float(np.float32(cfl_length(settings))),
            first=np.array(layout.first, dtype=np.int64),
            shape=np.array([SHAPES[e.shape] for e in em], dtype=np.int64),
            center=_f32([np.asarray(e.center, dtype=np.float64) - origin for e in em]),
            normal=_f32([np.asarray(e.normal, dtype=np.float64) / np.linalg.norm(e.normal)
                         for e in em]),
            radius=_f32([e.radius for e in em]),
            life=_f32(layout.life),
            solids=relative_solids(solids, origin), ground=ground)

    @classmethod
    def of_simulation(cls, sim: Any, dt: float) -> StepParams:
        """The parameters a :class:`ParticleSimulation` steps with by ``dt`` (its seed after
        reset)."""
        return dataclasses.replace(sim.params, dt=float(np.float32(step_dt(sim.settings, dt))),
                                   seed=sim.seed)

    def with_dt(self, dt: float) -> StepParams:
        return dataclasses.replace(self, dt=float(np.float32(dt)))

    def uniforms(self) -> dict[str, Any]:
        """The step program's uniforms that stay fixed over a run: the emitter arrays
        (padded to MAX_EMITTERS), ``u_max_substeps`` and ``u_cfl_length``."""
        n = len(self.first)

        def pad(values: np.ndarray, fill: Any) -> np.ndarray:
            rows = np.asarray(values).reshape(n, -1)
            extra = np.broadcast_to(np.asarray(fill), (MAX_EMITTERS - n, rows.shape[1]))
            return np.concatenate([rows, extra]).reshape((MAX_EMITTERS, *np.shape(values)[1:]))

        return {
            "u_emitter_count": n,
            "u_emitter_first": [int(v) for v in pad(self.first, 0)],
            "u_emitter_shape": [int(v) for v in pad(self.shape, 0)],
            "u_emitter_center": pad(self.center, (0.0, 0.0, 0.0)).astype(np.float32),
            "u_emitter_normal": pad(self.normal, (0.0, 1.0, 0.0)).astype(np.float32),
            "u_emitter_radius": pad(self.radius, 0.0).astype(np.float32),
            "u_emitter_life": pad(self.life, 0.0).astype(np.float32),
            "u_max_substeps": self.max_substeps,
            "u_cfl_length": self.cfl_length,
        }
