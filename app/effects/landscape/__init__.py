"""The landscape pass: its settings, patch grid, ground service and the pass itself."""

from noisefx.effects.landscape.ground import landscape_ground
from noisefx.effects.landscape.landscape import LandscapePass
from noisefx.effects.landscape.settings import LandscapeSettings
from noisefx.passes.spec import PassSpec, Phase

SPEC = PassSpec("landscape", LandscapeSettings, LandscapePass, Phase.OPAQUE,
                ground=landscape_ground, studies="noisefx.effects.landscape.studies",
                extremes="noisefx.effects.landscape.studies.extremes")

__all__ = ["SPEC", "LandscapePass", "LandscapeSettings"]
