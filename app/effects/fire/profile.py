"""Flame profiles: the artist's image of half a flame, revolved into a fire unit.

A profile is an 8-bit PNG with alpha: colour in RGB (sRGB), density in alpha. Column 0 (left) is
the flame's vertical axis and the right edge radius 1; the bottom row is the flame's base
(height 0), the top row height 1. :func:`load_profile` returns it as float32 (H, W, 4) with
row 0 = the image's bottom row (ready for a GL texture upload), RGB decoded to linear light
with gamma 2.2 (as :func:`noisefx.passes.api.linear_rgb`) and alpha / 255 (linear).

Accepted: RGBA, LA and palette images with transparency (converted to RGBA). Rejected with a
one-line :class:`ProfileError`: unreadable or not a PNG, no alpha channel, 16 bits per channel
(Pillow would silently drop the low byte), fewer than 2 or more than 4096 pixels a side.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

MIN_SIDE = 2
MAX_SIDE = 4096
GAMMA = 2.2
_PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
_ALPHA_MODES = ("RGBA", "LA", "PA")


class ProfileError(ValueError):
    """A file that cannot be used as a flame profile; the message is one line."""


def _png_bit_depth(path: Path) -> int:
    """Bits per channel from the PNG header (IHDR); raises ProfileError if not a PNG."""
    try:
        with path.open("rb") as f:
            head = f.read(26)
    except OSError as exc:
        raise ProfileError(f"cannot read {path.name}: {exc.strerror or exc}") from None
    if len(head) < 26 or head[:8] != _PNG_SIGNATURE or head[12:16] != b"IHDR":
        raise ProfileError(f"{path.name} is not a PNG file")
    return head[24]


def _open_rgba(path: Path) -> Image.Image:
    """The profile as a loaded RGBA image, or ProfileError with the reason."""
    depth = _png_bit_depth(path)
    try:
        im = Image.open(path)
    except (OSError, ValueError, Image.DecompressionBombError) as exc:
        raise ProfileError(f"cannot read {path.name} as a PNG: {exc}") from None
    with im:
        mode = im.mode
        if depth == 16 or mode.startswith("I") or mode == "F":
            raise ProfileError(f"{path.name}: 16-bit or float PNG ({mode}); save it with "
                               "8 bits per channel")
        w, h = im.size
        if min(w, h) < MIN_SIDE or max(w, h) > MAX_SIDE:
            raise ProfileError(f"{path.name} is {w}x{h}: a profile is {MIN_SIDE} to "
                               f"{MAX_SIDE} pixels a side")
        if mode == "P":
            if "transparency" not in im.info:
                raise ProfileError(f"{path.name}: palette image without transparency has no "
                                   "alpha channel: density goes in alpha")
        elif mode not in _ALPHA_MODES:
            raise ProfileError(f"{path.name}: {mode} has no alpha channel: density goes in "
                               "alpha")
        try:
            im.load()
            return im.convert("RGBA")
        except (OSError, ValueError, SyntaxError) as exc:
            raise ProfileError(f"cannot decode {path.name} (truncated or corrupt PNG: "
                               f"{exc})") from None


def load_profile(path: str | Path) -> np.ndarray:
    """Load a flame profile: float32 (H, W, 4), row 0 = the image's bottom row (the base),
    RGB linear (sRGB decoded with gamma 2.2), alpha in [0, 1]. Raises ProfileError."""
    rgba = np.asarray(_open_rgba(Path(path)), dtype=np.float64) / 255.0
    out = np.empty(rgba.shape, dtype=np.float32)
    out[..., :3] = rgba[..., :3] ** GAMMA
    out[..., 3] = rgba[..., 3]
    return np.ascontiguousarray(out[::-1])


def check_profile(path: str | Path) -> str | None:
    """Why ``path`` cannot be a flame profile (one line), or None if it loads."""
    try:
        _open_rgba(Path(path))
    except ProfileError as exc:
        return str(exc)
    return None


def profile_stats(profile: np.ndarray, *, revolved: bool = False
                  ) -> tuple[tuple[float, float, float], float]:
    """(mean linear RGB weighted by alpha, mean alpha) of a loaded profile.

    The fire's light colour comes from the first. With ``revolved`` every texel is also weighted
    by its radius (the volume it sweeps when the profile is revolved: column i at radius
    (i + 0.5) / W); otherwise each texel counts once. A profile with no density gives black.
    """
    arr = np.asarray(profile, dtype=np.float64)
    alpha = arr[..., 3]
    weight = np.ones_like(alpha)
    if revolved:
        weight = np.broadcast_to((np.arange(arr.shape[1]) + 0.5) / arr.shape[1], alpha.shape)
    mass = float(np.sum(alpha * weight))
    mean_alpha = mass / float(np.sum(weight))
    if mass <= 0.0:
        return (0.0, 0.0, 0.0), mean_alpha
    rgb = np.sum(arr[..., :3] * (alpha * weight)[..., None], axis=(0, 1)) / mass
    r, g, b = (float(c) for c in rgb)
    return (r, g, b), mean_alpha
