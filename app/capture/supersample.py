"""``capture --supersample K``: render at K times the size, then average K x K blocks.

The averaging happens in linear light (sRGB decoded, box-filtered, encoded again and rounded),
so a bright thin edge keeps its brightness instead of darkening, as averaging sRGB codes would.
"""

from __future__ import annotations

import numpy as np

MAX_SUPERSAMPLE = 8


def _decode_table() -> np.ndarray:
    c = np.arange(256, dtype=np.float64) / 255.0
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


_TO_LINEAR = _decode_table()


def _encode(linear: np.ndarray) -> np.ndarray:
    x = np.clip(linear, 0.0, 1.0)
    srgb = np.where(x <= 0.0031308, x * 12.92, 1.055 * np.power(x, 1.0 / 2.4) - 0.055)
    return np.rint(srgb * 255.0).astype(np.uint8)


def downsample(rgb: np.ndarray, k: int) -> np.ndarray:
    """(H*k, W*k, C) uint8 sRGB -> (H, W, C), each pixel the linear mean of its k x k block."""
    if k == 1:
        return rgb
    h, w, c = rgb.shape
    if h % k or w % k:
        raise ValueError(f"a {w}x{h} image is not a multiple of {k}")
    blocks = _TO_LINEAR[rgb].reshape(h // k, k, w // k, k, c)
    return _encode(blocks.mean(axis=(1, 3)))
