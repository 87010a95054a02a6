"""What a program that includes ``glsl/particles/vortex.glsl`` needs to evaluate the
particles' vortex field (:mod:`noisefx.effects.particles.vortex`): its defines, the noise
parameters and far-origin split bound through the noise bindings, and its own uniforms. The
particles' step program and the vortex bake (:mod:`.vortex_bake`) bind it.

Coordinates: the GLSL gets simulation coordinates p (metres from ``origin``) and, per octave,
the noise library's far-origin split of ``origin * f_k``
(:func:`~noisefx.effects.particles.vortex.noise_split`:
:func:`noisefx.noise.origin.origin_split`) into a lattice cell (added inside the hash,
``noise_cell_offset``) and a fraction, bound by :class:`noisefx.noise.bindings.NoiseBindings`
as ``u_noise_octave_cell`` / ``u_noise_octave_frac`` (``glsl/lib/noise/octaves.glsl``) with
the octave count, lacunarity and weights (its NoiseOctaves block), the flow clock
(``u_noise_time``) and the seed (``u_noise_seed``; hash back-end ``hash``, pcg by default):
the field is fixed in the world and no float32 value is large (:func:`bind_vortex`).
"""

from __future__ import annotations

from typing import Any

from noisefx.effects.particles.vortex import (
    LACUNARITY,
    MAX_OCTAVES,
    NOISE,
    OCTAVE_WEIGHTS,
    VORTEX_GAIN,
    VortexSettings,
    frequency,
    noise_split,
)
from noisefx.noise.bindings import NoiseBindings
from noisefx.noise.bindings import noise_params as noise_params_of
from noisefx.noise.params import NoiseParams
from noisefx.passes.api import set_uniforms


def vortex_defines(settings: VortexSettings) -> dict[str, int]:
    """Defines for a program including ``particles/vortex.glsl``: ``VORTEX`` 1 (on) or 0 (off:
    ``vortex_velocity`` returns 0 and no noise is compiled), ``VORTEX_MAX_OCTAVES``
    (:data:`MAX_OCTAVES`, the octave loop's bound) and the noise library's
    (:meth:`NoiseBindings.defines`: ``NOISE_HASH`` 3, pcg, and when on ``NOISE_ORIGIN``, the
    far-origin path the octaves are evaluated through)."""
    return {"VORTEX": int(settings.active), "VORTEX_MAX_OCTAVES": MAX_OCTAVES,
            **NoiseBindings.defines(noise_params(settings, 0.0, 0), origin=settings.active)}


def noise_params(settings: VortexSettings, t: float, seed: int) -> NoiseParams:
    """The noise parameters of the step starting at ``t`` seconds: seed (mod 2^32), the hash,
    the flow clock ``speed t`` wrapped mod 256 s in float64 (then float32: ``u_noise_time``),
    the octave count, lacunarity 2 and the weights 2^-k (the NoiseOctaves block)."""
    return noise_params_of(NOISE, {"seed": int(seed) & 0xFFFFFFFF, "hash": settings.hash,
                                   "time": settings.speed * float(t),
                                   "octaves": settings.octaves, "lacunarity": LACUNARITY,
                                   "weights": OCTAVE_WEIGHTS}, far=True)


def vortex_uniforms(settings: VortexSettings) -> dict[str, Any]:
    """The vortex's own uniforms (``particles/vortex.glsl``): the clock's speed, octave 0's
    frequency and gain, the ramp distance. The rest - the clock, the octaves, the far-origin
    split, the seed - is the noise library's (:func:`bind_vortex`)."""
    s = settings
    return {
        "u_vortex_speed": float(s.speed),
        "u_vortex_frequency": frequency(s),
        "u_vortex_gain": float(s.amplitude * VORTEX_GAIN),
        "u_vortex_ramp": float(s.ramp_distance),
    }


def bind_vortex(noise: NoiseBindings, program: Any, settings: VortexSettings, t: float,
                seed: int, origin: Any = (0.0, 0.0, 0.0)) -> None:
    """Set what ``program`` (compiled with :func:`vortex_defines`) needs for the step starting
    at ``t`` seconds: :func:`vortex_uniforms`, and through the noise bindings the clock, the
    seed, the octaves and the far-origin split of the simulation's ``origin`` (world metres,
    so the field is fixed in the world)."""
    set_uniforms(program, vortex_uniforms(settings))
    noise.bind(program, NOISE, noise_params(settings, t, seed), noise_split(settings, origin))
