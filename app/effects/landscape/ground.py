"""The landscape's ground service: the height field its shaders displace the grid by (every
octave, as near the camera), as a :class:`~noisefx.passes.ground.Ground` for other passes."""

from __future__ import annotations

from noisefx.effects.landscape.settings import LandscapeSettings
from noisefx.passes.ground import Ground


def landscape_ground(settings: LandscapeSettings, seed: int) -> Ground:
    """The ground of a landscape with ``settings`` and its pass seed ``seed``."""
    s = settings
    return Ground(s.noise.function, s.noise.params(seed, octaves=s.octaves), s.noise.scale,
                  s.height_scale)
