"""The public noise API: ``noisefx.noise.functions`` and ``noisefx.noise.sample``.

Tolerance GPU vs ``device="cpu"``: TOL = 2e-5 at |x| <= 1000, the library's GPU-vs-twin bound
(tests/test_noise_simplex.py: float32 evaluation with an exact skew; measured ~1e-6 on values,
~6e-6 on gradients and curl). ``sample`` is that same sampler and twin behind one call.
"""

from __future__ import annotations

import numpy as np
import pytest

import noisefx.noise
from noisefx.gl.shared import shared_context
from noisefx.noise import NoiseInfo, functions, sample
from noisefx.noise.reference import evaluate
from noisefx.noise.registry import registry

TOL = 2e-5


def _points(n: int, dim: int, seed: int = 7) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform(-1000.0, 1000.0, (n, dim)).astype(np.float32).astype(np.float64)


def test_public_names_are_documented_and_typed():
    assert noisefx.noise.__doc__
    for name in noisefx.noise.__all__:
        obj = getattr(noisefx.noise, name)
        assert obj.__doc__, name
        if callable(obj) and not isinstance(obj, type):
            assert obj.__annotations__.get("return"), name


def test_functions_are_the_registry():
    infos = functions()
    assert [f.name for f in infos] == list(registry())
    by_name = {f.name: f for f in infos}
    simplex4_grad = by_name["simplex4_grad"]
    assert isinstance(simplex4_grad, NoiseInfo)
    assert (simplex4_grad.dim, simplex4_grad.out, simplex4_grad.call) == \
        (4, 4, "simplex4_grad(p, r);")
    assert (simplex4_grad.point_type, simplex4_grad.result_type) == ("vec4", "vec4")
    assert by_name["fbm3"].params == ("lacunarity", "octaves", "weights")
    assert by_name["flow2"].params == ("time",) and by_name["simplex3"].params == ()
    assert all(f.doc and f.hashes == (1, 2, 3) for f in infos)


@pytest.mark.parametrize("name, params", [
    ("simplex3", {}),
    ("curl3", {}),
    ("turbulence4", {"octaves": 3.5}),
    ("flow3_grad", {"time": 12.5}),
    ("perlin2_periodic", {"period": 4}),
])
def test_sample_gpu_matches_cpu(name, params):
    fn = registry()[name]
    pts = _points(3000, fn.dim)
    gpu = sample(name, pts, seed=3, **params)
    cpu = sample(name, pts, seed=3, device="cpu", **params)
    assert gpu.dtype == cpu.dtype == np.float64
    assert gpu.shape == cpu.shape == ((3000,) if fn.out == 1 else (3000, fn.out))
    assert np.abs(gpu - cpu).max() <= TOL
    assert np.array_equal(cpu, evaluate(name, pts, seed=3, **params))   # the twin itself


def test_sample_hash_and_seed_reach_both_devices():
    pts = _points(500, 3)
    for device in ("cpu", "gpu"):
        base = sample("simplex3", pts, device=device)
        assert np.abs(sample("simplex3", pts, seed=1, device=device) - base).max() > 0.1
        assert np.abs(sample("simplex3", pts, hash=1, device=device) - base).max() > 0.1


def test_sample_reuses_one_sampler_per_context(ctx):
    pts = _points(100, 3)
    sample("simplex3", pts)
    shared = shared_context().ctx.extra["noisefx.noise.sample"]
    built = len(shared.built)
    sample("simplex3", pts * 2)
    assert shared_context().ctx.extra["noisefx.noise.sample"] is shared
    assert len(shared.built) == built                 # no new program, no new texture
    ctx.__enter__()                                   # the test's own context, current again
    fbo = ctx.simple_framebuffer((2, 2))
    try:
        fbo.use()
        own = sample("simplex3", pts, ctx=ctx)
        mine = ctx.extra["noisefx.noise.sample"]
        assert mine is not shared and mine.ctx is ctx
        assert ctx.fbo == fbo                         # the caller's framebuffer is back
        assert np.abs(own - sample("simplex3", pts, device="cpu")).max() <= TOL
    finally:
        ctx.__enter__()
        ctx.detect_framebuffer(0).use()
        fbo.release()


def test_sample_far_origin_on_the_gpu():
    """origin= selects the far-origin path (GPU): 1e-4 at 1e6 (docs/noise.md, far origins);
    the float64 twin ignores it."""
    rng = np.random.default_rng(3)
    centre = np.array([1e6, -2e6, 3e6])
    pts = centre + rng.uniform(-4, 4, (500, 3))
    cpu = sample("simplex3", pts, device="cpu", origin=centre)
    assert np.array_equal(cpu, sample("simplex3", pts, device="cpu"))
    assert np.abs(sample("simplex3", pts, hash=2, origin=centre) -
                  sample("simplex3", pts, hash=2, device="cpu")).max() <= 1e-4


@pytest.mark.parametrize("kwargs, needle", [
    ({"name": "simplex5"}, "known: curl3"),
    ({"name": "simplex3", "device": "tpu"}, "device must be 'gpu' or 'cpu'"),
    ({"name": "simplex3", "octaves": 2}, "accepts hash, seed"),
    ({"name": "simplex3", "octaves": 2, "device": "cpu"}, "accepts hash, seed"),
    ({"name": "simplex3", "hash": 5}, "use (1, 2, 3)"),
    ({"name": "simplex2"}, "points must have shape (N, 2)"),
])
def test_sample_bad_input_is_one_line(kwargs, needle):
    args = dict(kwargs)
    with pytest.raises(ValueError) as info:
        sample(args.pop("name"), _points(10, 3), **args)
    assert "\n" not in str(info.value) and needle in str(info.value), str(info.value)
