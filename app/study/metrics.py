"""Image comparison metrics on numpy arrays: RMSE, PSNR and SSIM (numpy only, float64).

* :func:`rmse` - root mean square difference over every element, or over the pixels of a
  ``mask`` (all channels of those pixels).
* :func:`psnr` - ``20 log10(peak / rmse)`` in dB; ``inf`` for ``rmse == 0``.
* :func:`ssim_map` / :func:`ssim` - the structural similarity of Wang, Bovik, Sheikh and
  Simoncelli (IEEE TIP 2004) on one channel, as their reference implementation computes it:
  an 11x11 circular-symmetric Gaussian window with sigma 1.5 (normalised to sum 1), K1 = 0.01,
  K2 = 0.03, C1 = (K1 L)^2, C2 = (K2 L)^2 for a dynamic range L, local statistics by the
  window and the map of the "valid" window positions only (``radius`` pixels shorter on every
  side); :func:`ssim` is the map's mean, over a ``mask`` if given (cropped like the map).
* :func:`luma` - the grey value their code compares: 0.2989 R + 0.5870 G + 0.1140 B of the
  encoded (display) values, as MATLAB's ``rgb2gray``.
* :func:`levels_apart` - two 8-bit images' largest difference, pixels off by more than 2
  levels, mean shift and RMS, in levels (the figures the golden comparison judges).
"""

from __future__ import annotations

import math

import numpy as np

K1, K2 = 0.01, 0.03
SIGMA, RADIUS = 1.5, 5             # the 11x11 window of the paper
LUMA = (0.2989, 0.5870, 0.1140)    # rgb2gray (Rec. 601)


def _pair(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    x, y = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    if x.shape != y.shape:
        raise ValueError(f"images differ in shape: {x.shape} vs {y.shape}")
    return x, y


def rmse(a: np.ndarray, b: np.ndarray, mask: np.ndarray | None = None) -> float:
    """RMS of ``a - b`` over every element, or over the pixels where ``mask`` (the leading
    (H, W) axes) is true, every channel of them; ``nan`` for an empty mask."""
    x, y = _pair(a, b)
    d = x - y
    if mask is not None:
        m = np.asarray(mask, dtype=bool)
        if m.shape != d.shape[: m.ndim]:
            raise ValueError(f"mask {m.shape} does not match the images {d.shape}")
        d = d[m]
    if d.size == 0:
        return math.nan
    return float(np.sqrt(np.mean(d * d)))


def psnr(peak: float, error: float) -> float:
    """Peak signal-to-noise ratio in dB of an RMS ``error`` against ``peak``."""
    if error == 0.0:
        return math.inf
    return 20.0 * math.log10(peak / error)


def luma(rgb: np.ndarray) -> np.ndarray:
    """(H, W) grey values of an (H, W, 3) image, in its own units (8-bit in, 0..255 out)."""
    x = np.asarray(rgb, dtype=np.float64)
    return x[..., 0] * LUMA[0] + x[..., 1] * LUMA[1] + x[..., 2] * LUMA[2]


def gaussian_window(sigma: float = SIGMA, radius: int = RADIUS) -> np.ndarray:
    """The 1D factor of the separable window: exp(-k^2 / 2 sigma^2), k = -radius..radius,
    normalised to sum 1 (the 2D window is its outer product, also of sum 1)."""
    k = np.arange(-radius, radius + 1, dtype=np.float64)
    g = np.exp(-(k * k) / (2.0 * sigma * sigma))
    return g / g.sum()


def _filter_valid(x: np.ndarray, g: np.ndarray) -> np.ndarray:
    """Separable correlation of (H, W) ``x`` with ``g`` along both axes, valid part only."""
    n = len(g)
    h, w = x.shape
    rows = sum(g[k] * x[k:h - n + 1 + k, :] for k in range(n))
    return sum(g[k] * rows[:, k:w - n + 1 + k] for k in range(n))


def ssim_map(a: np.ndarray, b: np.ndarray, data_range: float = 255.0,
             sigma: float = SIGMA, radius: int = RADIUS) -> np.ndarray:
    """The local SSIM of two (H, W) single-channel images, (H - 2r, W - 2r)."""
    x, y = _pair(a, b)
    if x.ndim != 2:
        raise ValueError(f"SSIM compares single-channel (H, W) images, got {x.shape}")
    if min(x.shape) < 2 * radius + 1:
        raise ValueError(f"images of {x.shape} are smaller than the {2 * radius + 1}-px window")
    g = gaussian_window(sigma, radius)
    c1, c2 = (K1 * data_range) ** 2, (K2 * data_range) ** 2
    mx, my = _filter_valid(x, g), _filter_valid(y, g)
    sxx = _filter_valid(x * x, g) - mx * mx
    syy = _filter_valid(y * y, g) - my * my
    sxy = _filter_valid(x * y, g) - mx * my
    return ((2.0 * mx * my + c1) * (2.0 * sxy + c2)) / \
        ((mx * mx + my * my + c1) * (sxx + syy + c2))


def ssim(a: np.ndarray, b: np.ndarray, data_range: float = 255.0,
         mask: np.ndarray | None = None, sigma: float = SIGMA, radius: int = RADIUS) -> float:
    """Mean SSIM (see the module): over the whole map, or over the window centres where the
    (H, W) ``mask`` is true; ``nan`` if none is."""
    m = ssim_map(a, b, data_range, sigma, radius)
    if mask is None:
        return float(m.mean())
    inner = np.asarray(mask, dtype=bool)[radius:-radius, radius:-radius]
    return float(m[inner].mean()) if inner.any() else math.nan


def levels_apart(a: np.ndarray, b: np.ndarray, atol: int = 2) -> dict[str, float]:
    """How far two 8-bit images (same-shape (H, W, C) uint8) are apart, in levels of 255:
    ``max`` the largest channel difference, ``off`` the pixels with a channel more than
    ``atol`` off (the golden comparison's rule, noisefx.testing), ``bias`` the largest mean
    signed difference of a channel, ``rms`` over every channel."""
    signed = a.astype(np.int16) - b.astype(np.int16)
    if signed.ndim == 2:
        signed = signed[..., None]
    diff = np.abs(signed)
    return {"max": float(diff.max(initial=0)), "off": float((diff.max(-1) > atol).sum()),
            "bias": float(np.abs(signed.reshape(-1, signed.shape[-1]).mean(axis=0)).max()),
            "rms": float(np.sqrt(np.mean(diff.astype(np.float64) ** 2)))}
