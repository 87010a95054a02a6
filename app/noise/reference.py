"""float64 reference ("twin") of every registered noise function.

``evaluate(name, points, **params)`` validates the parameters
(:func:`noisefx.noise.params.normalize`: seed, hash 1/2/3, time, period, weights (up to
16), lacunarity, octaves) and calls the twin registered under ``name``. The twins are also
importable from here by their GLSL names.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from noisefx.noise.params import normalize, twin_kwargs
from noisefx.noise.ref_curl import curl3
from noisefx.noise.ref_fractal import fbm3, fbm4, turbulence3, turbulence4
from noisefx.noise.ref_simplex import simplex2, simplex3, simplex3_grad, simplex4, simplex4_grad
from noisefx.noise.registry import get

__all__ = ["curl3", "evaluate", "fbm3", "fbm4", "simplex2", "simplex3", "simplex3_grad",
           "simplex4", "simplex4_grad", "turbulence3", "turbulence4"]


def evaluate(name: str, points: np.ndarray, **params: Any) -> np.ndarray:
    """The twin of ``name`` at (N, dim) points: (N,) for one component, else (N, out)."""
    fn = get(name)
    p = np.asarray(points, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != fn.dim:
        raise ValueError(f"{name}: points must have shape (N, {fn.dim}), got {p.shape}")
    result = fn.twin(p, **twin_kwargs(fn, normalize(fn, params)))
    return np.asarray(result, dtype=np.float64)
