"""Far origins: float64 on the CPU, only small float32 numbers on the GPU.

float32 noise falls apart far from the origin (points land in the wrong simplex near 1e5; only
integers survive near 1e7) and when time is a coordinate after days. The cure has two parts:

1. **Split the origin** (the camera, or a cluster of points) in float64 into a lattice cell and
   a small remainder (:func:`lattice_split`). The GPU adds the cell inside the hash
   (``noise_cell_offset`` in ``glsl/lib/noise/hash.glsl``) and evaluates the noise at
   ``local + remainder``: every float32 it sees is small. Fractal sums split
   ``origin * f_i`` per octave, because octave i sees coordinates ``f_i`` times larger (plus
   the octave's fixed shift, :func:`noisefx.noise.params.octave_shifts`).
   :func:`origin_split` splits an origin alone (a render pass: ``camera / noise_scale`` each
   frame, with camera-relative local coordinates on the GPU); :func:`safe_inputs` also makes
   the local coordinates of a point array (the samplers).
2. **Reduce the cell by a true period** of the hash, so it fits an int32 and stays exact.

True periods (rows of :func:`period_vectors`) for a hash of period ``P`` per lattice axis:
hypercube lattices (Perlin, flow): ``P * e_i``; skewed simplex lattices: the lattice axes in
skewed space are ``e_i``, unskewed ``e_i - G (1, ..., 1)`` with ``G = (1 - 1/sqrt(n+1)) / n``
(G2 = (3 - sqrt 3)/6, G3 = 1/6, G4 = (5 - sqrt 5)/20): shifting x alone by P is *not* a
period of simplex noise. Back-end 1 has P = 256, back-end 2 P = 289; pcg (3) hashes the cell
as a uint, so its cell is kept modulo 2^32.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from noisefx.noise.params import MAX_OCTAVES, octave_shifts
from noisefx.noise.ref_hash import PERIOD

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


def function_periods(fn: Any, hash: int) -> np.ndarray:
    """Period vectors of registry function ``fn`` with back-end ``hash`` (see the module)."""
    return period_vectors(fn.lattice, fn.dim, hash)


def split(points: np.ndarray, origin: np.ndarray) -> np.ndarray:
    """``points - origin`` in float64: the small local coordinates the GPU gets as float32."""
    return np.asarray(points, dtype=np.float64) - np.asarray(origin, dtype=np.float64)


@dataclass(frozen=True)
class OriginSplit:
    """The origin part of the far-origin path: what a program needs besides local points.

    Row i is for octave i of a fractal sum (``origin * f_i``); single-octave functions have one
    row. :meth:`noisefx.noise.bindings.NoiseBindings.bind` sends it as ``u_noise_cell_origin`` /
    ``u_noise_frac_origin`` (one row) or ``u_noise_octave_cell`` / ``u_noise_octave_frac``.
    """

    cells: np.ndarray            # (octaves, dim) int32 lattice cells (hash offsets)
    fracs: np.ndarray            # (octaves, dim) float64 remainders origin * f_i - cell_i


@dataclass(frozen=True)
class SafeInputs:
    """What the GPU needs for the far-origin path of one function, origin and point set."""

    local: np.ndarray            # (N, dim) float64 points - origin (small; sent as float32)
    cells: np.ndarray            # (octaves, dim) int32 lattice cells (hash offsets)
    fracs: np.ndarray            # (octaves, dim) float64 remainders origin * f_i - cell_i

    @property
    def split(self) -> OriginSplit:
        """The origin part alone (what :func:`origin_split` gives)."""
        return OriginSplit(self.cells, self.fracs)


SKEW_F = {n: (math.sqrt(n + 1.0) - 1.0) / n for n in (2, 3, 4)}


def lattice_split(points: np.ndarray, lattice: str, hash: int) -> tuple[np.ndarray, np.ndarray]:
    """Split float64 points into (lattice cell, small remainder), cells wrapped by the period.

    ``points == unskew(cell) + remainder`` (simplex) or ``cell + remainder`` (cube) in float64,
    with the remainder inside one cell (|r| < ~1). The cell is reduced modulo the back-end's
    hash period (256, 289; 2^32 for pcg, stored as int32), which the hash does anyway, so it
    always fits the GPU's int32.
    """
    pts = np.atleast_2d(np.asarray(points, dtype=np.float64))
    dim = pts.shape[1]
    if lattice == "simplex":
        cell = np.floor(pts + SKEW_F[dim] * pts.sum(axis=1, keepdims=True))
        remainder = pts - (cell - SIMPLEX_G[dim] * cell.sum(axis=1, keepdims=True))
    elif lattice == "cube":
        cell = np.floor(pts)
        remainder = pts - cell
    else:
        raise ValueError(f"unknown lattice {lattice!r}")
    if np.any(np.abs(cell) >= 2.0 ** 62):
        raise ValueError("origin too far for a 64-bit lattice cell")
    period = PERIOD.get(hash) or 2 ** 32
    wrapped = np.mod(cell.astype(np.int64), period)
    if period == 2 ** 32:   # pcg hashes uint(c): keep the same bits as an int32
        wrapped = np.where(wrapped >= 2 ** 31, wrapped - 2 ** 32, wrapped)
    return wrapped.astype(np.int32), remainder


def octave_frequencies(lacunarity: float, octaves: int) -> np.ndarray:
    """The GPU's octave frequencies: float32 ``freq *= lacunarity`` from 1, as float64 values."""
    freqs = np.empty(octaves, dtype=np.float64)
    f, lac = np.float32(1.0), np.float32(lacunarity)
    for k in range(octaves):
        freqs[k] = f
        f = np.float32(f * lac)
    return freqs


def origin_split(fn: Any, origin: np.ndarray, hash: int, lacunarity: float = 2.0,
                 octaves: int = MAX_OCTAVES) -> OriginSplit:
    """Split a float64 ``origin`` (e.g. ``camera_position / noise_scale``) for function ``fn``.

    Single-octave functions get one (cell, remainder); fractal sums one per octave, from
    ``origin * f_i + shift_i`` in float64 (each octave would otherwise see ``f_i`` times larger
    numbers; ``shift_i``: :func:`~noisefx.noise.params.octave_shifts`, unless the function has
    its own, ``fn.octave_shifts`` false);
    ``octaves`` rows are made (:data:`~noisefx.noise.params.MAX_OCTAVES` covers every count).
    The caller sends the GPU local coordinates ``point - origin`` (small, float32), e.g.
    camera-relative ones in a render pass.
    """
    o = np.asarray(origin, dtype=np.float64).reshape(-1)
    if o.shape != (fn.dim,):
        raise ValueError(f"{fn.name}: origin must have {fn.dim} components, got {o.shape[0]}")
    if not np.all(np.isfinite(o)):
        raise ValueError(f"{fn.name}: origin must be finite")
    if "period" in fn.params:
        raise ValueError(f"{fn.name}: periodic variants tile a small domain; they take no origin")
    fractal = "octaves" in fn.params
    freqs = octave_frequencies(lacunarity, octaves) if fractal else np.ones(1)
    points = o[None, :] * freqs[:, None]
    if fractal and fn.octave_shifts:
        points = points + octave_shifts(fn.dim, octaves)
    cells, fracs = lattice_split(points, fn.lattice, hash)
    return OriginSplit(cells, fracs)


def safe_inputs(fn: Any, points: np.ndarray, origin: np.ndarray, hash: int,
                lacunarity: float = 2.0, octaves: int = MAX_OCTAVES) -> SafeInputs:
    """Split ``points`` (float64, possibly huge) into small local coordinates + origin cells
    (:func:`origin_split`, whose checks apply)."""
    part = origin_split(fn, origin, hash, lacunarity, octaves)
    local = split(points, np.asarray(origin, dtype=np.float64).reshape(-1))
    return SafeInputs(local, part.cells, part.fracs)
