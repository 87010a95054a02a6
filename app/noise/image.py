"""Noise images: sample a registry function over a pixel grid on the GPU, encode as PNG.

Pixel (i, j) (column i, row j from the top) samples the point
``((i + 0.5) / W * scale, (j + 0.5) / H * scale)`` in the first two coordinates (through
:class:`noisefx.noise.grid.GridSampler`, points made on the GPU); further
coordinates come from ``z`` and ``w`` (``w`` is also the time of time-dependent functions).
Scalar functions are mapped to grey with a fixed range (signed noise: -1..1, turbulence: 0..1)
or stretched to the image's own min..max (``normalize``); 3- and 4-component results (curl,
gradients) become RGB, each channel mapped -1..1 (gradients are divided by their max first).
With ``tile`` the function's periodic variant is used with the period = ``scale`` on both axes,
so the image repeats seamlessly.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from noisefx.noise.registry import REGISTRY


class NoiseImageError(ValueError):
    """A bad request for a noise image (unknown name, period not an integer, ...)."""


@dataclass(frozen=True)
class ImageRequest:
    name: str
    size: tuple[int, int]
    scale: float = 8.0
    z: float = 0.0
    w: float = 0.0
    tile: bool = False
    normalize: bool = False
    params: Mapping[str, Any] | None = None   # seed, hash, octaves, lacunarity, weights, time


# the tileable function to use for --tile with a name (the periodic variants use the 2002 fade)
TILEABLE = {"perlin3_improved": "perlin3_periodic", "perlin3_periodic": "perlin3_periodic",
            "perlin2_periodic": "perlin2_periodic"}


def grid_layout(request: ImageRequest) -> tuple[tuple[float, ...], tuple[float, float]]:
    """(start, step) of the pixel grid: pixel centres spanning ``scale`` on each axis."""
    width, height = request.size
    step = (request.scale / width, request.scale / height)
    return (0.5 * step[0], 0.5 * step[1], request.z, request.w), step


def render_noise(grids: Any, request: ImageRequest) -> np.ndarray:
    """Values in [0, 1]: (H, W) for scalar functions, (H, W, 3) for vector ones.

    ``grids`` is a :class:`noisefx.noise.grid.GridSampler`.
    """
    if request.name not in REGISTRY:
        raise NoiseImageError(f"unknown noise {request.name!r}; one of: "
                              f"{', '.join(sorted(REGISTRY))}")
    name = request.name
    params = dict(request.params or {})
    if request.tile:
        variant = TILEABLE.get(name)
        if variant is None:
            raise NoiseImageError(f"--tile needs a periodic function; {name} has none (use "
                                  f"one of {', '.join(sorted(TILEABLE))})")
        if abs(request.scale - round(request.scale)) > 1e-9 or round(request.scale) < 1:
            raise NoiseImageError(f"--tile needs an integer --scale >= 1 (the period), "
                                  f"got {request.scale}")
        name = variant
        period = round(request.scale)
        params["period"] = (period, period, period)
    fn = REGISTRY[name]
    if "time" in fn.params and "time" not in params:
        params["time"] = request.w
    params = {k: v for k, v in params.items()
              if k in fn.params or k in ("seed", "hash")}
    start, step = grid_layout(request)
    values = grids.evaluate(name, request.size, start, step, **params)
    if fn.out == 1:
        return _map_scalar(values, name, request.normalize)
    vec = values[..., -3:]
    peak = float(np.max(np.abs(vec))) or 1.0
    if request.normalize or peak > 1.0:
        vec = vec / peak
    return np.clip(vec * 0.5 + 0.5, 0.0, 1.0)


def _map_scalar(image: np.ndarray, name: str, normalize: bool) -> np.ndarray:
    if normalize:
        lo, hi = float(image.min()), float(image.max())
        return (image - lo) / (hi - lo) if hi > lo else np.zeros_like(image)
    if REGISTRY[name].unsigned:     # abs-sum turbulence: 0..1, not -1..1
        return np.clip(image, 0.0, 1.0)
    return np.clip(image * 0.5 + 0.5, 0.0, 1.0)


def encode(values: np.ndarray, bits: int) -> np.ndarray:
    """[0, 1] floats -> uint8 or uint16 with round-to-nearest."""
    if bits not in (8, 16):
        raise NoiseImageError(f"bits must be 8 or 16, got {bits}")
    top = 255 if bits == 8 else 65535
    dtype = np.uint8 if bits == 8 else np.uint16
    return np.round(np.clip(values, 0.0, 1.0) * top).astype(dtype)
