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
from noisefx.noise.registry import get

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


@pytest.mark.parametrize("name, dim", [("fbm2_grad", 2), ("fbm3", 3), ("turbulence4", 4)])
def test_the_far_origin_path_carries_the_shifts(ctx, sampler, name, dim):
    """Through origin= (the split of origin * f_i + shift_i) at the zero origin and 1e6 out,
    the GPU is the direct path's / the float64 twin's: the shift is added once, in both."""
    rng = np.random.default_rng(11)
    pts = rng.uniform(-3.0, 3.0, (4000, dim)).astype(np.float32).astype(np.float64)
    direct = sampler.evaluate(name, pts, hash=2)
    far0 = sampler.evaluate(name, pts, hash=2, origin=np.zeros(dim))
    assert np.abs(far0 - direct).max() <= 2e-5 * (32.0 if name.endswith("_grad") else 1.0)
    centre = np.full(dim, 1e6)
    far = sampler.evaluate(name, centre + pts, hash=2, origin=centre)
    exact = get(name).twin(centre + pts, hash=2, octave_point=lambda q, f: q * f)
    assert np.abs(far - exact).max() <= 1e-3


class _Member:
    def __init__(self) -> None:
        self.array_length = MAX_OCTAVES
        self.data = b""

    def write(self, data: bytes) -> None:
        self.data = data


def test_a_zero_origin_binds_the_shifts():
    """NoiseBindings.bind with no split (a zero origin) sends a fractal sum's far-origin
    program the zero origin's split, which carries the shifts - not zeros, which would put
    every octave back on lattice corner 0."""
    from noisefx.noise.bindings import NoiseBindings
    from noisefx.noise.origin import origin_split
    from noisefx.noise.params import normalize

    members = {n: _Member() for n in ("u_noise_octave_cell", "u_noise_octave_frac")}
    program = type("P", (), {"get": lambda self, n, d=None: members.get(n, d)})()
    fn = get("fbm3")
    p = normalize(fn, {"hash": 2})
    NoiseBindings._bind_origin(None, program, fn, p, None)
    fracs = np.frombuffer(members["u_noise_octave_frac"].data, dtype=np.float32).reshape(-1, 4)
    split = origin_split(fn, np.zeros(3), 2)
    assert np.array_equal(fracs[:, :3], split.fracs.astype(np.float32))
    assert np.all(fracs[1:].any(axis=1))
