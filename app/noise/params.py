"""Parameters of a noise evaluation, validated once and shared by the twin and the GPU sampler.

Every value is rounded to what the GPU sees (float32 time, weights, lacunarity and octave count),
so :mod:`noisefx.noise.reference` and :mod:`noisefx.noise.sampler` evaluate exactly the same
function.
Defaults: seed 0, hash back-end :data:`DEFAULT_HASH` (3, pcg), time 0, period 16 per axis, the
paper's / NVIDIA fire sample's five weights 1, 1/2, 1/4, 1/8, 1/16, lacunarity 2, octaves =
number of weights given.

Why pcg (3) by default, for :func:`noisefx.noise.reference.evaluate`, the GPU samplers, noise
images and effects alike (one default, so twin and GPU agree): on llvmpipe (where this project
renders) it is 2-6x faster than the paper's permutation texture (1; texel fetches are dear
there: simplex3 ~240 against ~72 M samples/s per pass) and 1.1-2.6x faster than the mod-289
polynomial (2), with the best statistical quality of the three
(pcg3d/pcg4d, Jarzynski & Olano 2020) and no period below 2^32; the Python path's target
(``NoiseSampler.evaluate`` >= 4x pyfastnoiselite, transfers included) is only reachable with
it (simplex3: ~4.2-5.3x with pcg, ~2.2-2.8x with back-end 1). What it lacks: a lattice period,
so the float64 precision reference (``noisefx bench precision``) cannot reduce points by one
(far origins still work: the cell is kept mod 2^32, exact to |x| ~ 1e8), and back-end 1 with
seed 0 is what reproduces Perlin's 2002 reference values - ask for ``hash=1`` for those.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from noisefx.noise.ref_hash import DEFAULT_HASH  # pcg; see the module docstring for why
from noisefx.noise.registry import NoiseFunction

MAX_OCTAVES = 16     # octaves of a fractal sum; the GLSL gets it as NOISE_MAX_OCTAVES (a multiple
                     # of 4: the NoiseOctaves block packs the weights in vec4s)
MAX_COORD = 2.0**28  # |coordinate| where simplex inputs are clamped (NOISE_MAX_COORD; the twin
                     # clamps at it too): float32 has no fraction bits beyond 2^24, and the int
                     # sums of 4 clamped coordinates stay below 2^31
DEFAULT_WEIGHTS = (1.0, 0.5, 0.25, 0.125, 0.0625)
# Octave i of a fractal sum is shifted by ((i * OCTAVE_SHIFT_STEP) mod 4096) / 256 per axis
# (the GLSL's noise_octave_shift in lib/noise/octaves.glsl): octave 0 not at all, every other by
# a vector of 1/256 units in [0, 16), exact in float32 (a coarser grid, quarter units, put 3D
# simplex octaves on special points of its rational lattice, value exactly 0). Without it every
# octave has its lattice corner 0 at p = 0, with one hash and so one gradient: they line up into
# a spike there.
OCTAVE_SHIFT_STEP = (3093, 2335, 2531, 1565)
DEFAULT_PERIOD = (16, 16, 16)
COMMON = frozenset({"seed", "hash"})


def _f32(x: float) -> float:
    return float(np.float32(x))


@dataclass(frozen=True)
class NoiseParams:
    """Validated parameters; ``weights`` always has :data:`MAX_OCTAVES` entries (zero-padded)."""

    seed: int = 0
    hash: int = DEFAULT_HASH
    time: float = 0.0
    period: tuple[int, int, int] = DEFAULT_PERIOD
    weights: tuple[float, ...] = DEFAULT_WEIGHTS + (0.0,) * (MAX_OCTAVES - 5)
    lacunarity: float = 2.0
    octaves: float = 5.0


def normalize(fn: NoiseFunction, given: Mapping[str, Any]) -> NoiseParams:
    """Check ``given`` against ``fn`` and fill the defaults; raises ``TypeError``/``ValueError``."""
    unknown = set(given) - COMMON - fn.params
    if unknown:
        accepted = ", ".join(sorted(COMMON | fn.params))
        raise TypeError(f"{fn.name}: unexpected parameter(s) {sorted(unknown)}; accepts {accepted}")
    seed = int(given.get("seed", 0))
    if not 0 <= seed < 2**32:
        raise ValueError(f"seed must be in [0, 2**32), got {seed}")
    backend = int(given.get("hash", DEFAULT_HASH))
    if backend not in fn.hashes:
        raise ValueError(f"{fn.name}: hash back-end {backend} not supported (use {fn.hashes})")
    time = _f32(float(given.get("time", 0.0)))
    if not math.isfinite(time):
        raise ValueError("time must be finite")
    weights = _weights(given.get("weights", DEFAULT_WEIGHTS))
    count = len(given.get("weights", DEFAULT_WEIGHTS))
    octaves = _f32(float(given.get("octaves", count)))
    if not 0.0 <= octaves <= MAX_OCTAVES:
        raise ValueError(f"octaves must be in [0, {MAX_OCTAVES}], got {octaves}")
    lacunarity = _f32(float(given.get("lacunarity", 2.0)))
    if not (math.isfinite(lacunarity) and lacunarity > 0.0):
        raise ValueError(f"lacunarity must be finite and > 0, got {lacunarity}")
    return NoiseParams(seed, backend, time, _period(given.get("period", DEFAULT_PERIOD)),
                       weights, lacunarity, octaves)


def _weights(values: Sequence[float]) -> tuple[float, ...]:
    w = [float(v) for v in values]
    if len(w) > MAX_OCTAVES:
        raise ValueError(f"at most {MAX_OCTAVES} weights, got {len(w)}")
    if not all(math.isfinite(v) for v in w):
        raise ValueError("weights must be finite")
    return tuple(_f32(v) for v in w) + (0.0,) * (MAX_OCTAVES - len(w))


def _period(value: int | Sequence[int]) -> tuple[int, int, int]:
    seq = [int(value)] if isinstance(value, int | np.integer) else [int(v) for v in value]
    if not 1 <= len(seq) <= 3 or min(seq) < 1:
        raise ValueError(f"period must be 1 to 3 positive ints, got {value!r}")
    seq += [seq[-1]] * (3 - len(seq))
    return seq[0], seq[1], seq[2]


def octave_shifts(dim: int, octaves: int = MAX_OCTAVES) -> np.ndarray:
    """(octaves, dim) float64: the fixed shift of each octave of a fractal sum (row 0 is zero),
    ``((i * OCTAVE_SHIFT_STEP) mod 4096) / 256``, what ``noise_octave_shift(i)`` gives the GPU."""
    i = np.arange(octaves, dtype=np.int64)[:, None]
    return ((i * np.asarray(OCTAVE_SHIFT_STEP[:dim], dtype=np.int64)) % 4096) / 256.0


def twin_kwargs(fn: NoiseFunction, p: NoiseParams) -> dict[str, Any]:
    """The keyword arguments ``fn.twin`` takes: seed, hash and the params ``fn`` declares."""
    kwargs: dict[str, Any] = {"seed": p.seed, "hash": p.hash}
    for name in sorted(fn.params):
        kwargs[name] = getattr(p, name)
    return kwargs
