"""Numerical bounds behind the simplex normalization constants (``ref_simplex.SCALE``).

For a point p the largest value any gradient assignment can give is
``K(p) = sum_k t_k^4 max_g (g . x_k)`` over the n+1 corners of p's simplex (each corner picks its
own gradient; the sets are symmetric, so the same bounds the minimum). The noise bound is
``B = max_p K(p)``, and ``SCALE = 1 / B`` makes |noise| <= 1.

Method (:func:`simplex_bound`): K on a seeded uniform sample of the skewed unit cell, then a
shrinking-step random local search from the best candidates (K is piecewise smooth; its maxima
sit inside simplices, away from the kinks of max_g). Results (2e6 samples, see ref_simplex):
B2 = 0.0100802045 (16 unit gradients), B3 = 0.0130071572 (12 cube edges), B4 = 0.0159292215
(32 4-cube edges); REFERENCES.md quotes ~76.9 for 3D and ~62.8 for 4D, which matches.
"""

from __future__ import annotations

import numpy as np

from noisefx.noise.ref_simplex import RADIUS2, SKEW, UNSKEW, simplex_corners


def kernel_sum(points: np.ndarray, grads: np.ndarray) -> np.ndarray:
    """``K(p) = sum_k t_k^4 max_g (g . x_k)`` for (N, n) points and an (M, n) gradient set."""
    p = np.asarray(points, dtype=np.float64)
    n = p.shape[1]
    skewed = p + SKEW[n] * p.sum(axis=1, keepdims=True)
    u = skewed - np.floor(skewed)
    x0 = u - UNSKEW[n] * u.sum(axis=1, keepdims=True)
    total = np.zeros(len(p))
    for k, o in enumerate(simplex_corners(u)):
        xk = x0 - o + k * UNSKEW[n]
        t = np.maximum(RADIUS2 - np.einsum("ij,ij->i", xk, xk), 0.0)
        total += t**4 * (xk @ np.asarray(grads, dtype=np.float64).T).max(axis=1)
    return total


def simplex_bound(grads: np.ndarray, samples: int = 200_000, seed: int = 0, starts: int = 16,
                  rounds: int = 300) -> tuple[float, np.ndarray]:
    """``(B, argmax p)``: the numerically maximized :func:`kernel_sum` for ``grads`` (M, n)."""
    grads = np.asarray(grads, dtype=np.float64)
    n = grads.shape[1]
    rng = np.random.default_rng(seed)
    # coarse: uniform sample of a region covering a whole skewed cell
    pts = rng.random((samples, n)) * 2.0
    values = kernel_sum(pts, grads)
    order = np.argsort(values)[-starts:]
    best, best_v = pts[order], values[order]
    # refine: random steps around each candidate, shrinking when no step improves
    step = np.full(starts, 0.02)
    for _ in range(rounds):
        trial = best[:, None, :] + rng.normal(size=(starts, 32, n)) * step[:, None, None]
        tv = kernel_sum(trial.reshape(-1, n), grads).reshape(starts, 32)
        j = tv.argmax(axis=1)
        top = tv[np.arange(starts), j]
        improved = top > best_v
        best[improved] = trial[np.arange(starts), j][improved]
        best_v[improved] = top[improved]
        step = np.where(improved, step, step * 0.8)
    i = int(best_v.argmax())
    return float(best_v[i]), best[i]
