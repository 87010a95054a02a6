"""The particles' vortex field (``[particles.vortex]``): its settings, the constants the GPU
and the float64 twin share (octaves, gain, lattice shifts), its description for the noise
library (:data:`NOISE`) and the far-origin split both evaluate it through.

Paper section 5: "curl noise from the noise library (three noise potentials, analytic
gradients), modulated over time by flow noise". The velocity is the curl of a vector potential
psi whose three components are flow noise (``flow3_grad_at``, three lattice shifts per octave),
so it is divergence-free and its eddies turn with the flow-noise clock instead of sliding.
Octave k has scale ``scale / 2^k`` and amplitude ``amplitude / 2^k``::

    psi_c(p) = sum_k (a_k / f_k) flow3(f_k (origin + p); shift_kc, clock)
    f_k = 2^k / scale,  a_k = amplitude * VORTEX_GAIN / 2^k,  v = curl psi

so octave k's velocity is ``a_k curl N(x)`` with the dimensionless curl of unit-lattice noise;
:data:`VORTEX_GAIN` = 1 / its RMS length makes ``amplitude`` the RMS speed of octave 0 far
from solids. The flow-noise clock is ``speed * t``, wrapped mod 256 s in float64
(:func:`noisefx.noise.ref_flow.wrap_time`, exact: every rotation rate is a whole number of turns
per 256 s), so t = 1e6 s animates as smoothly as t = 0.

What a program needs to evaluate it (defines, the noise bindings, uniforms) is
:mod:`noisefx.effects.particles.vortex_program`; its float64 twin, with the ramp near the
solids, is :mod:`noisefx.effects.particles.twin.vortex` (of ``glsl/particles/vortex.glsl``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from noisefx.noise.origin import OriginSplit, origin_split
from noisefx.noise.registry import NoiseFunction
from noisefx.schema.fields import setting
from noisefx.schema.kinds import Bool, Float, Int, Vec

MAX_OCTAVES = 4                  # VORTEX_MAX_OCTAVES of glsl/particles/vortex.glsl
VORTEX_HASH = 3                  # pcg: the effects' hash back-end (the default)
VORTEX_HASHES = (2, 3)           # 2: the mod-289 polynomial, periodic (far-origin proofs)
LACUNARITY = 2.0                 # octave k: frequency 2^k / scale ...
OCTAVE_WEIGHTS = tuple(0.5 ** k for k in range(MAX_OCTAVES))   # ... amplitude 2^-k
# 1 / RMS |curl N| of the unit-lattice flow-noise potential (three shifted flow3 fields):
# 6 E[(dN/dx)^2] = 1.4083^2, measured over 8e5 twin samples at four clock times (stationary in
# time within 0.2 %); tests/test_particles_vortex.py recomputes it.
VORTEX_GAIN = 0.7101
# lattice shifts (octave k, component c) = SHIFTS[3 k + c]; octave 0's are curl3's
SHIFTS = ((0, 0, 0), (137, 59, -211), (-83, 191, 47),
          (-1013, 419, 733), (577, -887, 1291), (311, 1163, -659),
          (-1427, -271, 983), (853, 1549, -1117), (1699, -523, -1861),
          (-1979, 1237, 389), (2113, -1619, 677), (-601, -2237, 1523))


@dataclass(frozen=True)
class VortexSettings:
    """The particles' curl-noise vortex field (`[particles.vortex]`): the curl of three flow
    noise potentials (divergence-free, eddies turning with the flow-noise clock), ramped near
    the occluders (Bridson et al. 2007) so the flow goes around the solids."""

    enabled: bool = setting(True, Bool(), "add the vortex field to the particles' velocity "
                            "(false: not compiled)")
    scale: float = setting(0.5, Float(0.0, 1e5, lo_open=True),
                           "metres per noise lattice unit of the first octave (the size of "
                           "the largest eddies)")
    amplitude: float = setting(0.4, Float(0.0, 1e4),
                               "RMS speed of the first octave far from solids, m/s (0: no "
                               "vortex)")
    speed: float = setting(1.0, Float(0.0, 1e4),
                           "flow-noise clock seconds per second: how fast the eddies turn "
                           "(0 freezes them)")
    octaves: int = setting(2, Int(1, MAX_OCTAVES),
                           "octaves of the potential, each halving scale and amplitude")
    hash: int = setting(VORTEX_HASH, Int(min(VORTEX_HASHES), max(VORTEX_HASHES)),
                        "hash back-end of the potentials: 3 pcg, or 2 (the mod-289 "
                        "permutation polynomial: periodic every 289 lattice cells, so a "
                        "scene shifted by a common period renders the same)")
    ramp_distance: float = setting(0.25, Float(0.0, 1e5, lo_open=True),
                                   "Bridson's d0, metres: closer to a solid the potential is "
                                   "ramped so the flow goes around it (speeds there grow like "
                                   "scale / d0: keep it >= scale / 2)")

    grid: tuple[int, int, int] = setting((0, 0, 0), Vec(3, Int(0, 256)),
                                         "bake the field once per step on this many cells "
                                         "over the fluid box and sample it trilinearly "
                                         "(0, 0, 0: evaluate it exactly at every particle "
                                         "and RK stage); frozen over the step, not exactly "
                                         "divergence-free: the interactive scenes' trade")
    bake_every: int = setting(1, Int(1, 64),
                              "with `grid`: bake the vortex every this many steps and mix the "
                              "two bakes around a step linearly in time (the fluid is added "
                              "every step; 1: every step, as before). Over the interactive "
                              "scenes' field 8 steps cost a relative RMS error of 5e-3, a "
                              "third of what freezing it over one step does. With `speed` 0 "
                              "the vortex is baked once")

    @property
    def active(self) -> bool:
        """Whether the field moves anything (compiled in)."""
        return self.enabled and self.amplitude > 0.0

    @property
    def baked(self) -> bool:
        """Whether the particles sample a baked grid instead of the exact field."""
        return self.active and min(self.grid) > 0


def finest_frequency(settings: VortexSettings) -> float:
    """Lattice units per metre of the finest octave (2^(octaves-1) / scale); 0 when off."""
    if not settings.active:
        return 0.0
    return 2.0 ** (settings.octaves - 1) / settings.scale


def _no_lattice_twin(points: Any, **params: Any) -> np.ndarray:
    raise TypeError("the vortex's float64 twin is vortex_velocity(points, t, settings, seed, "
                    "solids, origin); NOISE only describes its lattice and octaves")


# The vortex as the noise library sees it: an octave sum over flow3_grad's cube lattice with
# hash back-end 3 or 2, three components, weights 2^-k and lacunarity 2 (its NoiseOctaves block),
# the flow clock as its time, and its own lattice shifts per octave (VORTEX_SHIFT, not the
# library's octave_shifts). It is what origin_split() and NoiseBindings.bind() are given;
# it is not in the registry (no sampler evaluates it).
NOISE = NoiseFunction("particles_vortex", 3, 3, "particles/vortex.glsl",
                      "r = vortex_velocity(p, 0.0);", _no_lattice_twin,
                      frozenset({"octaves", "lacunarity", "weights", "time"}),
                      hashes=VORTEX_HASHES, lattice="cube", octave_shifts=False,
                      doc="the particles' curl-noise vortex (particles/vortex.glsl)")


def frequency(settings: VortexSettings) -> float:
    """Octave 0's frequency as the GPU gets it (float32 1 / scale), in float64."""
    return float(np.float32(1.0 / settings.scale))


def noise_split(settings: VortexSettings, origin: Any = (0.0, 0.0, 0.0)) -> OriginSplit:
    """The noise library's far-origin split (:func:`noisefx.noise.origin.origin_split`) of
    the simulation origin in lattice units, ``origin * frequency``: per octave k the lattice
    cell of ``origin * f_k`` (int32, the hash offset) and the small remainder, float64
    (:data:`MAX_OCTAVES` rows)."""
    o = np.asarray(origin, dtype=np.float64).reshape(3) * frequency(settings)
    return origin_split(NOISE, o, settings.hash, LACUNARITY, MAX_OCTAVES)
