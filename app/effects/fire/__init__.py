"""The fire pass: revolved flame profiles ray marched through 4D turbulence (paper section 4)."""

from noisefx.effects.fire.fire import FirePass
from noisefx.effects.fire.settings import FireSettings, FireUnit
from noisefx.passes.spec import PassSpec, Phase

SPEC = PassSpec("fire", FireSettings, FirePass, Phase.TRANSLUCENT, scene="fire_campfire",
                point_lights=lambda s: s.light_count(), studies="noisefx.effects.fire.studies",
                extremes="noisefx.effects.fire.studies.extremes")

__all__ = ["SPEC", "FirePass", "FireSettings", "FireUnit"]
