"""Write the shipped flame profiles: assets/fire/flame.png, candle.png and blaze.png.

Usage: .venv/bin/python tools/make_fire_profiles.py [OUT_DIR]   (default assets/fire)

A profile is half a flame's cross-section (app/effects/fire/profile.py): column 0 = the axis,
the right edge = radius 1, the bottom row = the base; colour in RGB (sRGB), density in alpha.
Each profile here is a smooth closed form, no randomness (the same bytes on every run):

- a silhouette radius ``R(y)`` (fraction of the box radius at height y) and the normalised
  radius ``e = r / R(y)``;
- density ``alpha(e, y)`` falling smoothly to 0 at the silhouette, towards the top and in the
  outer part of the base;
- a temperature ``t(e, y)`` in [0, 1] mapped through a black-body-like ramp (deep red, orange,
  yellow, white-yellow); the colour is defined everywhere (also where alpha is 0), so bilinear
  filtering at the fringe blends towards deep red, not black.

The right-most column and the top row are exactly alpha 0 (the march treats radius > 1 and
height > 1 as empty); :func:`main` checks it.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from PIL import Image

ROOT = Path(__file__).resolve().parents[1]
WIDTH, HEIGHT = 128, 256
HEADROOM = 0.62     # the undisplaced flame's share of the height (the box's top is headroom)

# sRGB colour ramp over temperature t in [0, 1] (stops, colours)
FIRE_RAMP = (
    (0.00, (0.30, 0.015, 0.00)),    # deep red (cool soot at the edge and top)
    (0.22, (0.70, 0.08, 0.01)),     # red
    (0.45, (0.98, 0.34, 0.03)),     # orange
    (0.65, (1.00, 0.62, 0.12)),     # orange-yellow
    (0.82, (1.00, 0.86, 0.38)),     # yellow
    (1.00, (1.00, 0.98, 0.86)),     # white-yellow core
)
BLUE = np.array((0.25, 0.42, 1.00))   # the blue base of a candle (sRGB)


def smoothstep(e0: float, e1: float, x: np.ndarray) -> np.ndarray:
    """Hermite step from 0 at e0 to 1 at e1 (e0 > e1 allowed: a falling step)."""
    t = np.clip((x - e0) / (e1 - e0), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def ramp(t: np.ndarray, stops: tuple = FIRE_RAMP) -> np.ndarray:
    """Piecewise-linear colour ramp: t (...,) -> sRGB (..., 3)."""
    xs = np.array([s for s, _ in stops])
    cs = np.array([c for _, c in stops])
    t = np.clip(t, 0.0, 1.0)
    return np.stack([np.interp(t, xs, cs[:, k]) for k in range(3)], axis=-1)


def grid() -> tuple[np.ndarray, np.ndarray]:
    """Texel-centre coordinates (r, y), shape (HEIGHT, WIDTH), row 0 = the BASE (y ~ 0)."""
    r = (np.arange(WIDTH) + 0.5) / WIDTH
    y = (np.arange(HEIGHT) + 0.5) / HEIGHT
    return np.meshgrid(r, y)


def teardrop(y: np.ndarray, r_max: float, tip: float, bottom: float, power: float
             ) -> np.ndarray:
    """Silhouette radius ``C sqrt(u) (1 - u)^power`` with u = (y - bottom) / (tip - bottom):
    a rounded bowl at the bottom (vertical tangent), a pointed tip at y = ``tip``, widest
    (= r_max) at u = 1 / (1 + 2 power)."""
    u = np.clip((y - bottom) / (tip - bottom), 0.0, 1.0)
    u_max = 1.0 / (1.0 + 2.0 * power)
    c = r_max / (np.sqrt(u_max) * (1.0 - u_max) ** power)
    return np.maximum(c * np.sqrt(u) * (1.0 - u) ** power, 1e-6)


@dataclass(frozen=True)
class Profile:
    """One flame: its silhouette, density and colour as functions of (r, y, e)."""

    name: str
    radius: Callable[[np.ndarray], np.ndarray]
    alpha: Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]
    colour: Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]
    top: float = HEADROOM

    def render(self) -> np.ndarray:
        """RGBA uint8 image (HEIGHT, WIDTH, 4), top row first (as PNG stores it); the flame
        fills the lower ``top`` of the height, the rest is headroom for the turbulence to pull
        tongues into."""
        r, y = grid()
        y = y / self.top
        e = r / self.radius(y)
        alpha = np.clip(self.alpha(r, y, e), 0.0, 1.0)
        rgb = np.clip(self.colour(r, y, e), 0.0, 1.0)
        rgba = np.concatenate([rgb, alpha[..., None]], axis=-1)
        return np.round(rgba[::-1] * 255.0).astype(np.uint8)


# flame: the classic match / candle teardrop --------------------------------------------------

def _flame_radius(y: np.ndarray) -> np.ndarray:
    return teardrop(y, r_max=0.6, tip=0.975, bottom=-0.025, power=1.6)


def _flame_alpha(r: np.ndarray, y: np.ndarray, e: np.ndarray) -> np.ndarray:
    body = smoothstep(1.0, 0.25, e)
    top = smoothstep(0.97, 0.5, y) * 0.6 + 0.4
    return body * top


def _flame_colour(r: np.ndarray, y: np.ndarray, e: np.ndarray) -> np.ndarray:
    radial = smoothstep(1.0, 0.0, e)
    height = np.exp(-(((y - 0.2) / np.where(y < 0.2, 0.22, 0.5)) ** 2))   # hottest low
    return ramp(radial ** 0.8 * height)


# candle: narrower, taller, a blue-ish base, a bright yellow body -----------------------------

def _candle_radius(y: np.ndarray) -> np.ndarray:
    return teardrop(y, r_max=0.4, tip=0.985, bottom=-0.03, power=1.8)


def _candle_alpha(r: np.ndarray, y: np.ndarray, e: np.ndarray) -> np.ndarray:
    body = smoothstep(1.0, 0.3, e)
    top = smoothstep(0.98, 0.55, y) * 0.5 + 0.5
    base = 0.6 + 0.4 * smoothstep(0.03, 0.16, y)                      # thin blue base
    return body * top * base


def _candle_colour(r: np.ndarray, y: np.ndarray, e: np.ndarray) -> np.ndarray:
    radial = smoothstep(1.0, 0.1, e)
    height = np.exp(-(((y - 0.3) / np.where(y < 0.3, 0.3, 0.75)) ** 2))
    rgb = ramp(0.25 + 0.72 * radial ** 0.6 * height)
    blue = smoothstep(0.18, 0.05, y) * (0.35 + 0.65 * smoothstep(0.1, 0.6, e))
    return rgb * (1.0 - blue[..., None]) + BLUE * blue[..., None]


# blaze: a broad campfire / house fire, mostly orange and red ---------------------------------

def _blaze_radius(y: np.ndarray) -> np.ndarray:
    return teardrop(y, r_max=0.86, tip=0.985, bottom=-0.012, power=0.95)


def _blaze_alpha(r: np.ndarray, y: np.ndarray, e: np.ndarray) -> np.ndarray:
    body = smoothstep(1.0, 0.2, e)
    top = smoothstep(0.985, 0.45, y) * 0.7 + 0.3
    return body * top


def _blaze_colour(r: np.ndarray, y: np.ndarray, e: np.ndarray) -> np.ndarray:
    radial = smoothstep(1.05, 0.0, e)
    height = np.exp(-(((y - 0.12) / np.where(y < 0.12, 0.3, 0.62)) ** 2))
    return ramp(0.82 * radial ** 0.9 * height)


PROFILES = (
    Profile("flame", _flame_radius, _flame_alpha, _flame_colour),
    Profile("candle", _candle_radius, _candle_alpha, _candle_colour),
    Profile("blaze", _blaze_radius, _blaze_alpha, _blaze_colour),
)


def main(out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    for profile in PROFILES:
        img = profile.render()
        if img[:, -1, 3].any() or img[0, :, 3].any():
            raise SystemExit(f"{profile.name}: the right column and the top row must be "
                             "alpha 0")
        path = out / f"{profile.name}.png"
        Image.fromarray(img, "RGBA").save(path, optimize=False, compress_level=9)
        print(f"wrote {path}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "assets" / "fire")
