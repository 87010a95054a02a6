"""The particles pass: transform-feedback particles through a grid fluid and a curl-noise
vortex field, kept out of the occluders (paper section 5)."""

from noisefx.effects.particles.particles import GL_NEED, ParticleSimulation, ParticlesPass
from noisefx.effects.particles.settings import ParticlesSettings
from noisefx.passes.spec import PassSpec, Phase

SPEC = PassSpec("particles", ParticlesSettings, ParticlesPass, Phase.TRANSLUCENT,
                studies="noisefx.effects.particles.studies",
                extremes="noisefx.effects.particles.studies.extremes", requires=(GL_NEED,))

__all__ = ["SPEC", "ParticleSimulation", "ParticlesPass", "ParticlesSettings"]
