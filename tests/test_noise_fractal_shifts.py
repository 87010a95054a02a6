"""The fractal sums' per-octave shifts: no lattice spike at p = 0.

Without a shift every octave i evaluates its noise at ``0 * f_i = 0``, the lattice corner 0 of
every octave, with one hash and so one gradient: the octaves' gradients all point the same way
there and add up coherently, a spike of slope ``sum_i w_i f_i |g|`` (the 72 degree spike of the
showcase at world (0, 0)). Octave i > 0 is now shifted by ``octave_shifts``; octave 0 is not, so
a one-octave sum is still the single-octave function (test_noise_fractal).
"""

from __future__ import annotations

import numpy as np
import pytest

from noisefx.noise import reference
from noisefx.noise.params import MAX_OCTAVES, octave_shifts
from noisefx.noise.ref_simplex import simplex2_grad

OCTAVES = 11
LANDSCAPE_WEIGHTS = [1.0, 0.5, 0.25, 0.14, 0.07, 0.035, 0.02, 0.01, 0.005, 0.0025, 0.0012]
ORIGIN = np.zeros((1, 2))


def _alone(i: int) -> list[float]:
    """Weights that keep octave i alone (weight 1)."""
    return [0.0] * i + [1.0]


def _octave_gradients(evaluate, backend: int) -> np.ndarray:
    """(OCTAVES, 2): the gradient of each octave alone of fbm2_grad at p = 0."""
    return np.array([evaluate("fbm2_grad", ORIGIN, hash=backend, weights=_alone(i))[0, 1:]
                     for i in range(OCTAVES)])


@pytest.mark.parametrize("backend", [1, 2, 3])
def test_octave_gradients_at_the_origin_point_different_ways(ctx, sampler, backend):
    """At p = 0 the octaves' gradient directions are not all one (without the shifts the
    largest angle between two of them was 0); the GPU's are the twin's."""
    for evaluate in (sampler.evaluate, reference.evaluate):
        g = _octave_gradients(evaluate, backend)
        unit = g / np.linalg.norm(g, axis=1, keepdims=True)
        angles = np.degrees(np.arccos(np.clip(unit @ unit.T, -1.0, 1.0)))
        assert angles.max() > 60.0
        assert len({tuple(np.round(u, 3)) for u in unit}) >= OCTAVES - 2
    gpu, twin = (_octave_gradients(e, backend) for e in (sampler.evaluate, reference.evaluate))
    freqs = 2.0 ** np.arange(OCTAVES)
    assert np.abs(gpu - twin).max() <= 2e-5 * freqs.max()


@pytest.mark.parametrize("backend", [1, 2, 3])
def test_the_fbm_gradient_at_the_origin_is_no_spike(ctx, sampler, backend):
    """The landscape's weights: |grad fbm2(0)| well below the coherent sum of the octaves'
    |w_i f_i grad n_i| (which it equalled without the shifts: one direction for all)."""
    total = sampler.evaluate("fbm2_grad", ORIGIN, hash=backend, weights=LANDSCAPE_WEIGHTS)[0]
    g = _octave_gradients(sampler.evaluate, backend)
    coherent = float(np.sum(np.array(LANDSCAPE_WEIGHTS)[:, None]
                            * np.linalg.norm(g, axis=1, keepdims=True)))
    assert np.linalg.norm(total[1:]) < 0.8 * coherent


@pytest.mark.parametrize("name, dim", [("fbm3", 3), ("fbm4", 4), ("turbulence4", 4)])
def test_octaves_of_3d_and_4d_sums_leave_lattice_corner_0(ctx, sampler, name, dim):
    """Octave i > 0 alone at p = 0 is the noise at its shift, not at a lattice corner (where
    simplex noise is exactly 0, as every octave was there without the shifts)."""
    origin = np.zeros((1, dim))
    for i in range(1, 6):
        gpu = sampler.evaluate(name, origin, hash=3, weights=_alone(i))
        twin = reference.evaluate(name, origin, hash=3, weights=_alone(i))
        assert gpu[0] != 0.0
        assert abs(gpu[0] - twin[0]) <= 2e-5


def test_shifts_are_fixed_and_none_for_octave_0():
    s = octave_shifts(4)
    assert s.shape == (MAX_OCTAVES, 4)
    assert np.all(s[0] == 0.0) and np.all(s[1:].any(axis=1))
    assert np.all((s >= 0.0) & (s < 16.0)) and np.all(s * 256.0 == np.round(s * 256.0))
    assert len({tuple(r) for r in s}) == MAX_OCTAVES
    assert np.array_equal(octave_shifts(2), s[:, :2])


def test_the_twin_evaluates_octave_i_at_its_shift():
    """fbm2_grad's octave i alone at p = 0 is simplex2_grad at shift_i (gradient times f_i)."""
    for i in range(1, 6):
        one = reference.evaluate("fbm2_grad", ORIGIN, hash=3, weights=_alone(i))
        n = simplex2_grad(octave_shifts(2)[i:i + 1], hash=3)
        assert np.array_equal(one[:, 0], n[:, 0])
        assert np.allclose(one[:, 1:], 2.0 ** i * n[:, 1:], rtol=1e-12, atol=0.0)
