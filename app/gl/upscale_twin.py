"""Float64 twins of the upscale passes (``glsl/upscale/*.frag``, :mod:`noisefx.gl.upscale`),
numpy only: the same taps, weights and clamps per output pixel, vectorised over the image.

Images are (H, W, 3) display values in 0..1, top row first (the GPU's texture rows run bottom
up: the twins flip in and out so their offsets are the shaders' ``y`` up the texture). The GPU
result matches within float32 rounding (the tests state the bound), the sharpen too: the twin
rounds the RGBA8 intermediate the GPU keeps between the two passes.
"""

from __future__ import annotations

import numpy as np

EPS = 1.0 / 65025.0
EASU_C2_EDGE, EASU_C2_FLAT, EASU_ALONG = 1.0, 1.75, 0.6   # easu.frag's (the reasons are there)
LUMA = np.array([0.2126, 0.7152, 0.0722])
OFFSETS = ((0, -1), (1, -1), (-1, 0), (0, 0), (1, 0), (2, 0), (-1, 1), (0, 1), (1, 1),
           (2, 1), (0, 2), (1, 2))


def _centres(n_out: int, n_in: int) -> np.ndarray:
    """Each output pixel's centre in source texel units (``gl_FragCoord * ratio - 0.5``)."""
    return (np.arange(n_out, dtype=np.float64) + 0.5) * (n_in / n_out) - 0.5


def _grid(image: np.ndarray, size: tuple[int, int]) -> tuple[np.ndarray, ...]:
    src = np.asarray(image, dtype=np.float64)[::-1]
    h, w = src.shape[:2]
    py, px = np.meshgrid(_centres(size[1], h), _centres(size[0], w), indexing="ij")
    by, bx = np.floor(py), np.floor(px)
    return src, bx.astype(int), by.astype(int), px - bx, py - by


def _tap(src: np.ndarray, bx: np.ndarray, by: np.ndarray, dx: int, dy: int) -> np.ndarray:
    h, w = src.shape[:2]
    return src[np.clip(by + dy, 0, h - 1), np.clip(bx + dx, 0, w - 1)]


def _edge(c: np.ndarray, left: np.ndarray, right: np.ndarray, up: np.ndarray,
          down: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    gx, gy = right - left, down - up
    mx = np.maximum(np.abs(right - c), np.abs(c - left))
    my = np.maximum(np.abs(down - c), np.abs(c - up))
    sx = np.clip(np.abs(gx) / np.maximum(mx, EPS), 0.0, 1.0)
    sy = np.clip(np.abs(gy) / np.maximum(my, EPS), 0.0, 1.0)
    g2 = gx * gx + gy * gy
    clarity = np.where(g2 > EPS, (sx * sx * gx * gx + sy * sy * gy * gy)
                       / np.maximum(g2, 1e-300), 0.0)
    return gx, gy, clarity


def easu(image: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """``glsl/upscale/easu.frag``: ``image`` upscaled to ``size`` (width, height)."""
    src, bx, by, fx, fy = _grid(image, size)
    taps = [_tap(src, bx, by, dx, dy) for dx, dy in OFFSETS]
    lum = [t @ LUMA for t in taps]
    b, c, e, f, g, h, i, j, k, l_, n, o = lum
    wts = ((1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy)
    edges = (_edge(f, e, g, b, j), _edge(g, f, h, c, k), _edge(j, i, k, f, n),
             _edge(k, j, l_, g, o))
    dx = sum(w * ed[0] for w, ed in zip(wts, edges, strict=True))
    dy = sum(w * ed[1] for w, ed in zip(wts, edges, strict=True))
    clarity = sum(w * ed[2] for w, ed in zip(wts, edges, strict=True))
    d2 = dx * dx + dy * dy
    ok = d2 > EPS * EPS
    norm = np.where(ok, 1.0 / np.sqrt(np.where(ok, d2, 1.0)), 0.0)
    dx, dy = np.where(ok, dx * norm, 1.0), np.where(ok, dy * norm, 0.0)
    stretch = 1.0 / np.maximum(np.abs(dx), np.abs(dy))
    ax, ay = 1.0 + (stretch - 1.0) * clarity, 1.0 - EASU_ALONG * clarity
    c2 = EASU_C2_FLAT + (EASU_C2_EDGE - EASU_C2_FLAT) * clarity
    total, wsum = np.zeros((*fx.shape, 3)), np.zeros(fx.shape)
    for (ox, oy), col in zip(OFFSETS, taps, strict=True):
        vx, vy = ox - fx, oy - fy
        rx, ry = (vx * dx + vy * dy) * ax, (-vx * dy + vy * dx) * ay
        t = rx * rx + ry * ry
        win = np.maximum(1.0 - 0.25 * t, 0.0) ** 4
        w = win * (1.0 - t / c2)
        total += col * w[..., None]
        wsum += w
    out = total / np.maximum(wsum, 1e-4)[..., None]
    centre = taps[3:5] + taps[7:9]
    lo, hi = np.minimum.reduce(centre), np.maximum.reduce(centre)
    return np.clip(out, lo, hi)[::-1]


def rcas(image: np.ndarray, strength: float) -> np.ndarray:
    """``glsl/upscale/rcas.frag`` on an image at the output size."""
    src = np.asarray(image, dtype=np.float64)
    p = np.pad(src, ((1, 1), (1, 1), (0, 0)), mode="edge")
    c = p[1:-1, 1:-1]
    n, s, e, w = p[:-2, 1:-1], p[2:, 1:-1], p[1:-1, 2:], p[1:-1, :-2]
    lo = np.minimum.reduce([c, n, s, e, w])
    hi = np.maximum.reduce([c, n, s, e, w])
    d = c - 0.25 * (n + s + e + w)
    room = np.where(d >= 0.0, hi - c, c - lo)
    flat = np.abs(d) < EPS
    limit = np.where(flat, strength, room / np.maximum(np.abs(d), EPS))
    k = np.minimum(strength, limit.min(axis=2))[..., None]
    return np.clip(c + k * d, lo, hi)


def bilinear(image: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """``glsl/upscale/bilinear.frag``: LINEAR filtering at each output centre, edges clamped."""
    src, bx, by, fx, fy = _grid(image, size)
    fx, fy = fx[..., None], fy[..., None]
    out = ((1 - fx) * (1 - fy) * _tap(src, bx, by, 0, 0) + fx * (1 - fy) * _tap(src, bx, by, 1, 0)
           + (1 - fx) * fy * _tap(src, bx, by, 0, 1) + fx * fy * _tap(src, bx, by, 1, 1))
    return out[::-1]


def upscale(image: np.ndarray, size: tuple[int, int], upscaler: str,
            strength: float) -> np.ndarray:
    """The twin of :meth:`noisefx.gl.upscale.Upscaler.upscale` (``strength``: the sharpen's).
    The GPU keeps the upscale in an RGBA8 intermediate before the sharpen: the twin rounds it
    to 8 bits there too (to the nearest level)."""
    if upscaler == "bilinear":
        return bilinear(image, size)
    up = easu(image, size)
    return rcas(unorm8(up), strength) if upscaler == "easu_rcas" else up


def unorm8(x: np.ndarray) -> np.ndarray:
    """``x`` as an RGBA8 target stores it: clamped to 0..1, rounded to the nearest of 255."""
    return np.round(np.clip(np.asarray(x, dtype=np.float64), 0.0, 1.0) * 255.0) / 255.0
