"""float64 twin of ``glsl/lib/noise/curl.glsl``: curl noise (Bridson et al. 2007).

``curl3(p) = curl psi`` with the potential ``psi = (N_0, N_A, N_B)``: three simplex3 fields whose
lattices are shifted by the integer cell vectors 0, :data:`SHIFT_A`, :data:`SHIFT_B` before
hashing (the same as offsetting p by the unskewed shift, but without rounding a shifted float32
point). From the analytic gradients: ``(dN_B/dy - dN_A/dz, dN_0/dz - dN_B/dx, dN_A/dx - dN_0/dy)``,
divergence-free by construction. Each component lies in [-2 G, 2 G], G = max |dN/dx_i|.
"""

from __future__ import annotations

import numpy as np

from noisefx.noise.ref_hash import DEFAULT_HASH
from noisefx.noise.ref_simplex import simplex_value_grad
from noisefx.noise.registry import NoiseFunction

# Arbitrary lattice shifts; not multiples of the hash periods 256 / 289 so the fields differ.
SHIFT_A = (137, 59, -211)
SHIFT_B = (-83, 191, 47)


def curl3(points: np.ndarray, seed: int = 0, hash: int = DEFAULT_HASH) -> np.ndarray:
    """Curl noise of (N, 3) points -> (N, 3)."""
    _, g0 = simplex_value_grad(points, seed, hash, 3)
    _, ga = simplex_value_grad(points, seed, hash, 3, shift=SHIFT_A)
    _, gb = simplex_value_grad(points, seed, hash, 3, shift=SHIFT_B)
    return np.column_stack([gb[:, 1] - ga[:, 2], g0[:, 2] - gb[:, 0], ga[:, 0] - g0[:, 1]])


ENTRIES: list[NoiseFunction] = [
    NoiseFunction("curl3", 3, 3, "lib/noise/curl.glsl", "curl3(p)", curl3,
                  doc="divergence-free curl of three shifted simplex3 fields"),
]
