"""The particles pass: transform-feedback particles through a grid fluid and a curl-noise
vortex field, kept out of the occluders (paper section 5)."""

from app.passes.particles.particles import ParticleSimulation, ParticlesPass
from app.passes.particles.settings import ParticlesSettings
from app.passes.spec import PassSpec, Phase

SPEC = PassSpec("particles", ParticlesSettings, ParticlesPass, Phase.TRANSLUCENT)

__all__ = ["SPEC", "ParticleSimulation", "ParticlesPass", "ParticlesSettings"]
