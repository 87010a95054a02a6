"""Precision-safe coordinates: move the origin by true lattice periods in double on the CPU.

float32 noise falls apart far from the origin (points land in the wrong simplex near 1e5; only
integers survive near 1e7) and when time is a coordinate after days. The cure: in float64 on
the CPU, subtract from each point (or from the camera origin) an integer combination of the
lattice's *true period vectors*, so the GPU sees a small coordinate with the same noise value.

Period vectors (rows of the matrices below) for a hash of period ``P`` per lattice axis:

* hypercube lattices (classic/improved Perlin): ``P * e_i``.
* skewed simplex lattices: the lattice axes in *skewed* space are ``e_i``; unskewed they are
  ``e_i - G * (1, ..., 1)`` with ``G = (1 - 1/sqrt(n+1)) / n`` (G2 = (3 - sqrt 3)/6, G3 = 1/6,
  G4 = (5 - sqrt 5)/20). Shifting x alone by P is *not* a period of simplex noise.

Back-ends 1 (permutation texture, P = 256) and 2 (mod 289, P = 289) have such periods;
back-end 3 (pcg) hashes all 2^32 lattice cells and has none, so it has no safe path here.

Fractal sums multiply the coordinate by the lacunarity per octave, so each octave needs its own
wrapped origin (:func:`octave_origins`); the GPU adds it to ``local * lacunarity^k``.
"""

from __future__ import annotations

import math

import numpy as np

from app.noise.ref_hash import PERIOD

SIMPLEX_G = {n: (1.0 - 1.0 / math.sqrt(n + 1.0)) / n for n in (2, 3, 4)}


def period_vectors(lattice: str, dim: int, hash: int) -> np.ndarray:
    """(dim, dim) float64 rows: true periods of a ``lattice`` ("cube" | "simplex") noise."""
    period = PERIOD.get(hash)
    if period is None:
        raise ValueError(f"hash back-end {hash} has no lattice period; the precision-safe "
                         "path needs back-end 1 (permutation texture) or 2 (mod 289)")
    eye = np.eye(dim)
    if lattice == "cube":
        return period * eye
    if lattice == "simplex":
        return period * (eye - SIMPLEX_G[dim])
    raise ValueError(f"unknown lattice {lattice!r}")


def wrap(points: np.ndarray, periods: np.ndarray) -> np.ndarray:
    """``points`` minus the integer combination of ``periods`` that leaves them in one cell.

    Exactly the same noise value (up to float64 rounding of the subtraction), and every
    coordinate of the result lies in the parallelepiped spanned by the period vectors.
    """
    pts = np.asarray(points, dtype=np.float64)
    coeff = np.linalg.solve(periods.T, pts.T).T        # points = coeff @ periods
    return pts - np.floor(coeff) @ periods


def octave_origins(origin: np.ndarray, periods: np.ndarray, lacunarity: float,
                   octaves: int) -> np.ndarray:
    """(octaves, dim) wrapped ``origin * lacunarity**k``, k = 0..octaves-1, in float64."""
    o = np.asarray(origin, dtype=np.float64)
    scaled = np.stack([o * lacunarity ** k for k in range(octaves)])
    return wrap(scaled, periods)


def split(points: np.ndarray, origin: np.ndarray) -> np.ndarray:
    """``points - origin`` in float64: the small local coordinates the GPU gets as float32."""
    return np.asarray(points, dtype=np.float64) - np.asarray(origin, dtype=np.float64)
