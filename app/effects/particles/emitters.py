"""Which particles belong to which emitter, and when they are born.

Emitter k gets a share of the pool in proportion to its ``rate`` (the remainder one each, in
order) and owns the particles ``first[k] .. first[k] + count[k] - 1``; its particle j is born
at ``j / rate`` seconds and lives ``share / rate`` seconds (:class:`EmitterLayout`).
:func:`emitter_of` is the twin of ``particle_emitter`` (``glsl/particles/emitters.glsl``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from noisefx.effects.particles.limits import STATE_DTYPE


@dataclass(frozen=True)
class EmitterLayout:
    """Which particles belong to which emitter, and their lifetimes."""

    first: tuple[int, ...]      # first particle index of each emitter
    count: tuple[int, ...]
    life: tuple[float, ...]     # seconds: share / rate

    @classmethod
    def of(cls, settings: Any) -> EmitterLayout:
        """The layout of a :class:`~noisefx.effects.particles.settings.ParticlesSettings`
        pool."""
        rates = np.array([e.rate for e in settings.emitters], dtype=np.float64)
        n = settings.count
        shares = np.floor(n * rates / rates.sum()).astype(int)
        shares[: n - shares.sum()] += 1                  # the remainder, one each, in order
        first = np.concatenate([[0], np.cumsum(shares)[:-1]]).astype(int)
        life = shares / rates
        return cls(tuple(int(f) for f in first), tuple(int(c) for c in shares),
                   tuple(float(v) for v in life))

    def initial_state(self, rates: tuple[float, ...]) -> np.ndarray:
        """The pool before step 0: every particle unborn, particle j of emitter k born at
        j / rate_k (age = -j / rate_k), at the origin, generation 0."""
        total = sum(self.count)
        state = np.zeros(total, dtype=STATE_DTYPE)
        for first, count, life, rate in zip(self.first, self.count, self.life, rates,
                                            strict=True):
            j = np.arange(count, dtype=np.float64)
            state["pos_age"][first:first + count, 3] = -np.maximum(j / rate, 1e-30)  # not -0.0
            state["vel_life"][first:first + count, 3] = life
        return state


def emitter_of(index: np.ndarray, first: np.ndarray) -> np.ndarray:
    """``particle_emitter``: the last emitter whose first index is <= the particle's."""
    k = np.zeros(index.shape, dtype=np.int64)
    for e in range(1, len(first)):
        k = np.where(index >= first[e], e, k)
    return k
