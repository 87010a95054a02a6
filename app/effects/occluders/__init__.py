"""The occluders pass: opaque spheres, boxes and capsules ray cast exactly. It only draws the
solids; their float64 geometry (SDF twin, ray casts, the uniforms of glsl/lib/occluders.glsl)
is the scene's solids service (:mod:`noisefx.passes.solids`), offered to every pass."""

from noisefx.effects.occluders.occluders import OccludersPass
from noisefx.effects.occluders.settings import OccludersSettings
from noisefx.passes.spec import PassSpec, Phase

SPEC = PassSpec("occluders", OccludersSettings, OccludersPass, Phase.OPAQUE,
                solids=lambda settings: settings.solids,
                extremes="noisefx.effects.occluders.studies.extremes")

__all__ = ["SPEC", "OccludersPass", "OccludersSettings"]
