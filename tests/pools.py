"""A particle pool a test chooses (positions and ages), as the state buffer holds it: what the
sprite splat's and the voxel renderer's tests hand the particles pass."""

from __future__ import annotations

from typing import Any

import numpy as np

from noisefx.effects.particles.limits import STATE_DTYPE


def pool(positions: Any, ages: Any = 0.0, life: float = 4.0) -> np.ndarray:
    """A state array with these positions (simulation coordinates) and ages."""
    p = np.asarray(positions, dtype=np.float32).reshape(-1, 3)
    state = np.zeros(len(p), dtype=STATE_DTYPE)
    state["pos_age"][:, :3] = p
    state["pos_age"][:, 3] = np.broadcast_to(np.asarray(ages, dtype=np.float32), len(p))
    state["vel_life"][:, 3] = life
    return state
