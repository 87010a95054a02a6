"""The landscape pass: its settings, LOD rules, patch grid and the pass itself."""

from app.passes.landscape.landscape import LandscapePass
from app.passes.landscape.settings import LandscapeSettings
from app.passes.spec import PassSpec, Phase

SPEC = PassSpec("landscape", LandscapeSettings, LandscapePass, Phase.OPAQUE)

__all__ = ["SPEC", "LandscapePass", "LandscapeSettings"]
