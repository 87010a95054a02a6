"""What the particles sweep's studies share: the pools they step, their start states, the
fields they step in and how errors and goals are recorded.

Every run steps a :class:`~noisefx.effects.particles.studies.standalone.Standalone` pool by
transform feedback in a standalone build context the session makes (``Builds``: a fresh one
per call), never a scene. The pools are vortex-only (:func:`pool_settings`: no drift, no fluid, no
solids, lifetimes :data:`LIFE` far beyond any run, so nobody respawns); the fields are
:func:`field_settings`.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from typing import Any

import numpy as np

from noisefx.effects.particles.fluid_settings import FluidSettings
from noisefx.effects.particles.limits import STATE_DTYPE
from noisefx.effects.particles.settings import Emitter, ParticlesSettings
from noisefx.effects.particles.studies.standalone import Standalone
from noisefx.effects.particles.vortex import VortexSettings
from noisefx.passes.api import BuildContext
from noisefx.passes.study import Case, Row, Session

Builds = Callable[[], BuildContext]     # a fresh standalone build context per call

T = 2.0                                      # seconds of every convergence run
LIFE = 100.0                                 # lifetimes (s): nobody respawns within T
FRAME_DT = 1.0 / 30.0


def field_settings(name: str, scene_vortex: Any = None) -> Any:
    """The vortex of each study: ``scene`` (``scene_vortex``: the bundled particles scene's,
    exact: not baked), ``turning``, ``stiff``."""
    if name == "scene":
        return dataclasses.replace(scene_vortex, grid=(0, 0, 0))
    return {"turning": VortexSettings(scale=1.0, amplitude=0.3, octaves=2, speed=8.0),
            "stiff": VortexSettings(scale=0.2, amplitude=2.0, octaves=2, speed=1.0)}[name]


def pool_settings(vortex: Any, integrator: str, count: int, max_substeps: int = 1,
                  cfl: float = 0.5) -> Any:
    """A vortex-only pool: one point emitter (never used: lifetimes are LIFE), no drift, no
    fluid, no solids, dt clamped only beyond 10 s."""
    return ParticlesSettings(count=count, emitters=(Emitter(rate=count / LIFE),),
                             integrator=integrator, max_substeps=max_substeps, cfl=cfl,
                             max_dt=10.0, drift=(0.0, 0.0, 0.0),
                             fluid=FluidSettings(enabled=False), vortex=vortex)


def start_state(count: int, half: float = 1.0, seed: int = 3) -> np.ndarray:
    """``count`` particles uniform in [-half, half]^3, alive (age 1 s), lifetime LIFE."""
    rng = np.random.default_rng(seed)
    state = np.zeros(count, dtype=STATE_DTYPE)
    state["pos_age"][:, :3] = rng.uniform(-half, half, (count, 3))
    state["pos_age"][:, 3] = 1.0
    state["vel_life"][:, 3] = LIFE
    return state


def integrate(sa: Standalone, start: np.ndarray, dt: float, duration: float = T) -> np.ndarray:
    """The GPU positions (float64 (N, 3)) after ``duration`` / dt steps from ``start``, the
    clock from t = 0."""
    sa.write(start)
    for k in range(round(duration / dt)):
        sa.step(dt, index=k)
    return sa.state()["pos_age"][:, :3].astype(np.float64)


def position_error(x: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """|x - ref| per particle (metres)."""
    return np.linalg.norm(x - ref, axis=1)


def builds(session: Session) -> Builds:
    """Fresh standalone build contexts on the session's context."""
    return lambda: session.build_context("particles")


def goal_row(case: Case, goal: str, met: bool | None, **extra: Any) -> Row:
    """A GOAL row: what was wanted and measured (``goal``) and whether it was ``met``."""
    return Row(case.label, dict(case.settings), math.nan, math.nan,
               {**extra, "goal": goal, "met": met})


def rows_of_kind(session: Session, kind: str) -> list[Row]:
    """The rows of ``kind`` this run has measured so far (the goals read them)."""
    return [r for r in session.state.get("rows", []) if r.settings.get("kind") == kind]
