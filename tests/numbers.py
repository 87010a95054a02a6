"""Small numeric helpers shared by the tests that compare the GPU with a float64 twin."""

from __future__ import annotations

import numpy as np


def f32(points: np.ndarray) -> np.ndarray:
    """``points`` rounded to float32 (what the GPU gets), back in float64 for the twin."""
    return np.asarray(points, dtype=np.float32).astype(np.float64)
