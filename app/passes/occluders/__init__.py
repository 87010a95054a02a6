"""The occluders pass: its settings, the solids' float64 geometry (SDF twin, ray casts, the
uniforms of glsl/lib/occluders.glsl) and the pass itself."""

from app.passes.occluders.occluders import OccludersPass
from app.passes.occluders.settings import MAX_OCCLUDERS, OccludersSettings, Solid
from app.passes.spec import PassSpec, Phase

SPEC = PassSpec("occluders", OccludersSettings, OccludersPass, Phase.OPAQUE)

__all__ = ["MAX_OCCLUDERS", "SPEC", "OccludersPass", "OccludersSettings", "Solid"]
