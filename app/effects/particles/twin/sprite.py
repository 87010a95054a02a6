"""The float64 twin of the sprites (points and splat alike): what a pool's sprites add to each
pixel, summed exactly.

The same rules as ``glsl/particles/sprite_splat.comp`` (and the GL points it reproduces): a
live particle whose centre lies in the clip volume covers the pixels whose centres lie in the
half-open square of side D = clamp(``size_px`` / w, 1, 64) around its window position, each
with weight (1 - r^2)^2 (r: the distance from the centre over D / 2, 0 beyond 1), where the
opaque depth is behind the particle's; its colour is the emitter's fading to the smoke's by age
(``glsl/particles/sprite.glsl``), with the emitters' look when a scene turns it on (a
diameter growing with age, a fade-in, the light a lit sprite scatters). The projection is done
in float64 from the float32 matrices the GPU gets, so the twin and the GPU differ by float32
rounding only (a pixel on the edge of a footprint, a particle on a surface).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from noisefx.effects.particles.emitters import emitter_of
from noisefx.effects.particles.limits import SPRITE_LIGHT_MAX, SPRITE_PX


def sprite_ages(state: np.ndarray) -> np.ndarray:
    """(n,) age / life of each particle in [0, 1] (``sprite_age``)."""
    age = state["pos_age"][:, 3].astype(np.float64)
    life = np.maximum(state["vel_life"][:, 3].astype(np.float64), 1e-6)
    return np.clip(age / life, 0.0, 1.0)


def smoothstep(edge: float, x: np.ndarray) -> np.ndarray:
    """GLSL's smoothstep(0, edge, x)."""
    t = np.clip(x / edge, 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def sprite_colors(state: np.ndarray, first: Any, colors: Any, smoke: Any,
                  brightness: float, *, fade_in: Any = None, grow: Any = None,
                  albedo: Any = None, light: np.ndarray | None = None) -> np.ndarray:
    """(n, 3) linear colour of each particle's sprite at weight 1 (``sprite_color``).

    ``fade_in``, ``grow``, ``albedo``: per emitter (the emitters' keys; None: 0, 0 and
    black; a grown sprite's colour is divided by its growth squared);
    ``light``: (n, 3) irradiance at each particle (:func:`sprite_light`), used with
    ``albedo``."""
    f = sprite_ages(state)
    s = smoothstep(0.6, f)
    k = emitter_of(np.arange(len(state)), np.asarray(first))
    e = np.asarray(colors, dtype=np.float64)[k]
    mixed = e + (np.asarray(smoke, dtype=np.float64) - e) * s[:, None]
    if albedo is not None and light is not None:
        mixed = mixed + np.asarray(albedo, dtype=np.float64)[k] * np.minimum(
            light, SPRITE_LIGHT_MAX)
    if fade_in is not None:
        edge = np.asarray(fade_in, dtype=np.float64)[k]
        ramp = np.where(edge > 0.0, smoothstep(np.maximum(edge, 1e-30), f), 1.0)
        mixed = mixed * ramp[:, None]
    if grow is not None:                     # the light spread over the grown area
        mixed = mixed / ((1.0 + np.asarray(grow, dtype=np.float64)[k] * f) ** 2)[:, None]
    return float(brightness) * mixed * (1.0 - f * f)[:, None]


def sprite_sizes(state: np.ndarray, first: Any, size_px: float, grow: Any,
                 size: Any = None) -> np.ndarray:
    """(n,) each particle's ``size_px`` before the division by w (``sprite_diameter``):
    ``size_px`` x size_k x (1 + grow_k x age / life); ``grow``, ``size`` per emitter (None:
    1)."""
    k = emitter_of(np.arange(len(state)), np.asarray(first))
    birth = 1.0 if size is None else np.asarray(size, dtype=np.float64)[k]
    return float(size_px) * birth * (1.0 + np.asarray(grow, dtype=np.float64)[k]
                                     * sprite_ages(state))


def sprite_light(rel: np.ndarray, lights: Any, sky: Any) -> np.ndarray:
    """(n, 3) the irradiance at camera-relative points ``rel`` (n, 3): each of ``lights``
    ((position camera-relative, colour, radius) triples) isotropic, colour / (d^2 + r^2),
    plus ``sky`` (the light from above)."""
    out = np.zeros((len(rel), 3)) + np.asarray(sky, dtype=np.float64)
    for position, color, radius in lights:
        d2 = ((np.asarray(position, dtype=np.float64) - rel) ** 2).sum(-1)
        out += np.asarray(color, dtype=np.float64) / (d2 + float(radius) ** 2)[:, None]
    return out


def sprite_image(state: np.ndarray, colors: np.ndarray, view_projection: np.ndarray,
                 offset: Any, size_px: float, size: tuple[int, int], depth: np.ndarray,
                 reversed_z: bool) -> np.ndarray:
    """The sprites' sum per pixel, float64 (h, w, 3), row 0 = the bottom row.

    ``state``: the pool (STATE_DTYPE); ``colors``: :func:`sprite_colors`; ``view_projection``:
    the camera-relative matrix (pyrr layout); ``offset``: origin - camera (as the GPU gets it);
    ``size_px``: diameter x focal length (or (n,) per particle: :func:`sprite_sizes`);
    ``depth``: the opaque window depths (h, w), row 0 = the bottom row; ``reversed_z``: the
    host's convention (near 1, far 0, clip z in [0, w])."""
    w_px, h_px = int(size[0]), int(size[1])
    pos = state["pos_age"][:, :3].astype(np.float32) + np.asarray(offset, dtype=np.float32)
    rel = np.concatenate([pos.astype(np.float64), np.ones((len(pos), 1))], axis=1)
    clip = rel @ np.asarray(view_projection, dtype=np.float64)     # row vectors, as pyrr
    x, y, z, w = clip.T
    z_lo = 0.0 if reversed_z else -1.0
    with np.errstate(invalid="ignore", divide="ignore"):
        live = ((state["pos_age"][:, 3] >= 0.0) & (w > 0.0) & (np.abs(x) <= w)
                & (np.abs(y) <= w) & (z >= z_lo * w) & (z <= w))
    sizes = np.broadcast_to(np.asarray(size_px, dtype=np.float64), live.shape)[live]
    x, y, z, w, col = x[live], y[live], z[live], w[live], colors[live]
    cx, cy = (x / w * 0.5 + 0.5) * w_px, (y / w * 0.5 + 0.5) * h_px
    window_z = z / w if reversed_z else z / w * 0.5 + 0.5
    d = np.clip(sizes / w, *SPRITE_PX)
    x0, y0 = np.ceil(cx - d / 2 - 0.5).astype(int), np.ceil(cy - d / 2 - 0.5).astype(int)
    x1, y1 = np.ceil(cx + d / 2 - 0.5).astype(int) - 1, np.ceil(cy + d / 2 - 0.5).astype(int) - 1
    out = np.zeros((h_px, w_px, 3), dtype=np.float64)
    span = int(max((x1 - x0).max(initial=0), (y1 - y0).max(initial=0))) + 1
    for oy in range(span):
        for ox in range(span):
            px, py = x0 + ox, y0 + oy
            on = (px <= x1) & (py <= y1) & (px >= 0) & (py >= 0) & (px < w_px) & (py < h_px)
            r2 = ((px + 0.5 - cx) ** 2 + (py + 0.5 - cy) ** 2) * (2.0 / d) ** 2
            on &= r2 <= 1.0
            opaque = depth[np.where(on, py, 0), np.where(on, px, 0)]
            on &= (window_z > opaque) if reversed_z else (window_z < opaque)
            weight = (1.0 - r2[on]) ** 2
            np.add.at(out, (py[on], px[on]), col[on] * weight[:, None])
    return out
