"""The twin of ``glsl/particles/random.glsl``: the particles' PCG hash in numpy
uint32 arithmetic (wrap-around), bit-exact.

A particle's random numbers are ``particles_random(seed, index, generation, stream)``: the
PCG step (O'Neill; RXS-M-XS output of a 32-bit LCG step) chained over the pass's seed, the
particle's index, how often it was born and the stream (0, 1, 2: the spawn position's three
numbers), so a respawn depends only on who the particle is. Tested bit for bit against the
GPU in ``tests/test_particles_step.py``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

_U32 = np.uint32


def pcg(v: Any) -> np.ndarray:
    """``particles_pcg``: one PCG step with the RXS-M-XS output, uint32 in, uint32 out."""
    with np.errstate(over="ignore"):
        state = np.asarray(v, dtype=_U32) * _U32(747796405) + _U32(2891336453)
        word = ((state >> ((state >> _U32(28)) + _U32(4))) ^ state) * _U32(277803737)
    return (word >> _U32(22)) ^ word


def random_bits(seed: Any, index: Any, generation: Any, stream: Any) -> np.ndarray:
    """The 32-bit hash ``particles_random`` draws from: pcg(seed ^ pcg(index ^ pcg(gen ^
    pcg(stream)))) (uint32, broadcast over the arguments)."""
    u = lambda x: np.asarray(x, dtype=np.uint64).astype(_U32)  # noqa: E731 (mod 2^32)
    return pcg(u(seed) ^ pcg(u(index) ^ pcg(u(generation) ^ pcg(u(stream)))))


def particles_random(seed: Any, index: Any, generation: Any, stream: Any) -> np.ndarray:
    """``particles_random``: the hash's top 24 bits / 2^24, in [0, 1) (exact in float32)."""
    return (random_bits(seed, index, generation, stream) >> _U32(8)).astype(np.float64) \
        / 16777216.0
