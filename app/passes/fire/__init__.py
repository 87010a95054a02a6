"""The fire pass: revolved flame profiles ray marched through 4D turbulence (paper section 4)."""

from app.passes.fire.fire import FirePass
from app.passes.fire.settings import FireSettings, FireUnit
from app.passes.spec import PassSpec, Phase

SPEC = PassSpec("fire", FireSettings, FirePass, Phase.TRANSLUCENT, scene="fire_campfire",
                point_lights=lambda s: s.light_count())

__all__ = ["SPEC", "FirePass", "FireSettings", "FireUnit"]
