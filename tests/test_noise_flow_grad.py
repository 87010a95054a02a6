"""flow3_grad: flow noise with its analytic gradient (glsl/lib/noise/flow.glsl, ref_flow.py).

Tolerances and why:
* GPU vs twin, values <= 2e-5: as flow3 (test_noise_flow.py): float32 on float32-exact points,
  the time rounded to float32 for both, llvmpipe's sin/cos (measured <= 1.1e-6).
* GPU vs twin, gradients <= 2e-5: the corner gradients carry the same angle error as the value
  (|g| = sqrt 2, each rotated by <= ~1e-6 rad) and the fade derivative 30 f^2 (f - 1)^2 <= 1.875
  multiplies value differences of the same accuracy (measured <= 3.7e-6 on llvmpipe).
* the twin's gradient vs central differences of flow3's twin, h = 1e-5 in float64: truncation
  h^2 / 6 |f'''| (|f'''| <~ 1e3 per lattice unit cubed: ~2e-8) plus rounding 1e-16 / h
  (measured 1.5e-9): <= 1e-7.
* the value part is flow3's: bit for bit in the twin (the same operations); on the GPU within
  two float32 ulps of 1 (2.4e-7) for drivers that fuse differently (llvmpipe: bit for bit).
* time: every rotation rate is a whole number of turns per 256 s and the GLSL forms the angle
  from exact integer turns, so t and t + 256 k give identical bits (twin and GPU).
"""

from __future__ import annotations

import numpy as np
import pytest

from noisefx.noise import ref_flow, reference
from noisefx.noise.registry import NoiseFunction, get
from tests.numbers import f32

TOL = 2e-5
GRAD_TOL = 2e-5
VALUE_ULPS = 2.4e-7
FD_TOL = 1e-7
BACKENDS = (1, 2, 3)
SHIFT = (137, 59, -211)



def points(n: int, scale: float, seed: int = 1234) -> np.ndarray:
    return f32(np.random.default_rng(seed).uniform(-scale, scale, (n, 3)))


def at(call: str) -> NoiseFunction:
    """An unregistered entry evaluating a GLSL expression of flow.glsl (``time`` = the
    ``u_noise_time`` the sampler sets)."""
    return NoiseFunction(f"probe[{call}]", 3, 4, "lib/noise/flow.glsl", call,
                         ref_flow.flow3_grad, frozenset({"time"}), lattice="cube")


def test_registered_like_the_other_gradient_functions() -> None:
    fn = get("flow3_grad")
    assert (fn.dim, fn.out, fn.params, fn.lattice) == (3, 4, frozenset({"time"}), "cube")
    assert fn.include == "lib/noise/flow.glsl" and fn.hashes == BACKENDS
    pts = points(1000, 50.0)
    r = reference.evaluate("flow3_grad", pts, hash=2, seed=9, time=3.25)
    assert r.shape == (1000, 4)
    assert np.array_equal(r, ref_flow.flow3_grad(pts, seed=9, hash=2, time=3.25))


@pytest.mark.parametrize("backend", BACKENDS)
def test_gpu_matches_twin_1e5_points(ctx, sampler, backend: int) -> None:
    """values <= 2e-5, gradients <= 2e-5 at |x| <= 1000 (module docstring)."""
    pts = points(100_000, 1000.0)
    worst_v = worst_g = 0.0
    for t in (1.75, 200.123):
        gpu = sampler.evaluate("flow3_grad", pts, hash=backend, time=t, seed=11)
        twin = reference.evaluate("flow3_grad", pts, hash=backend, time=t, seed=11)
        err = np.abs(gpu - twin)
        worst_v, worst_g = max(worst_v, err[:, 0].max()), max(worst_g, err[:, 1:].max())
    print(f"flow3_grad hash {backend}: value {worst_v:.2g}, gradient {worst_g:.2g}")
    assert worst_v <= TOL
    assert worst_g <= GRAD_TOL


@pytest.mark.parametrize("backend", BACKENDS)
def test_value_part_is_flow3(ctx, sampler, backend: int) -> None:
    pts = points(50_000, 300.0, seed=3)
    for t in (0.0, 7.5, 255.9):
        twin = ref_flow.flow3_grad(pts, hash=backend, time=t)
        assert np.array_equal(twin[:, 0], ref_flow.flow3(pts, hash=backend, time=t))
        gpu = sampler.evaluate("flow3_grad", pts, hash=backend, time=t)
        value = sampler.evaluate("flow3", pts, hash=backend, time=t)
        diff = np.abs(gpu[:, 0] - value).max()
        print(f"hash {backend} t {t}: GPU |flow3_grad.x - flow3| max {diff:.2g}"
              f"{' (bit for bit)' if diff == 0 else ''}")
        assert diff <= VALUE_ULPS


@pytest.mark.parametrize("backend", BACKENDS)
def test_twin_gradient_is_the_derivative_of_flow3(backend: int) -> None:
    """Central differences of flow3's twin, h = 1e-5 (module docstring), at several times."""
    pts = points(20_000, 100.0, seed=5)
    h = 1e-5
    for t in (0.0, 3.3, 131.0625):
        grad = ref_flow.flow3_grad(pts, hash=backend, time=t)[:, 1:]
        fd = np.column_stack([(ref_flow.flow3(pts + h * e, hash=backend, time=t)
                               - ref_flow.flow3(pts - h * e, hash=backend, time=t)) / (2 * h)
                              for e in np.eye(3)])
        err = np.abs(grad - fd).max()
        assert err <= FD_TOL, (t, err)
        assert np.abs(grad).max() > 1.0          # the comparison is not between zeros


def test_gpu_gradient_matches_central_differences_of_the_gpu_value(ctx, sampler) -> None:
    """The GPU's own flow3 differenced with h = 1e-2 (float32 rounding 1e-7 / h = 1e-5,
    truncation h^2 / 6 |f'''| ~ 2e-2 at worst, ~3e-4 typically): within 3e-2 everywhere, and a
    second-order error: halving h shrinks the mean error about 4x."""
    pts = points(20_000, 20.0, seed=6)
    grad = sampler.evaluate("flow3_grad", pts, time=9.5)[:, 1:]
    errs = []
    for h in (2e-2, 1e-2):
        fd = np.column_stack([(sampler.evaluate("flow3", pts + h * e, time=9.5)
                               - sampler.evaluate("flow3", pts - h * e, time=9.5)) / (2 * h)
                              for e in np.eye(3)])
        errs.append(np.abs(grad - fd))
    assert errs[1].max() <= 3e-2
    assert 3.0 <= errs[0].mean() / errs[1].mean() <= 5.0


def test_gradient_within_the_lipschitz_bound() -> None:
    """|d flow3 / dx_i| <= FLOW3_LIPSCHITZ (the per-axis bound derived in ref_flow), twin."""
    pts = points(200_000, 300.0, seed=8)
    g = ref_flow.flow3_grad(pts, time=42.0)[:, 1:]
    print(f"max |d/dx_i| {np.abs(g).max():.4f} (bound {ref_flow.FLOW3_LIPSCHITZ})")
    assert np.abs(g).max() <= ref_flow.FLOW3_LIPSCHITZ


@pytest.mark.parametrize("backend", BACKENDS)
def test_time_wrap_is_exact(ctx, sampler, backend: int) -> None:
    """t and t + 256 k: identical bits in the twin and on the GPU (u_noise_time and the time
    argument of flow3_grad_at beyond [0, 256))."""
    pts = points(20_000, 100.0, seed=7)
    for t in (1.75, 100.5, 255.0625):
        base = ref_flow.flow3_grad(pts, hash=backend, time=t)
        for k in (1, 2, -3, 1000):
            assert np.array_equal(ref_flow.flow3_grad(pts, hash=backend, time=t + 256.0 * k),
                                  base)
        gpu = sampler.evaluate("flow3_grad", pts, hash=backend, time=t)
        assert np.array_equal(sampler.evaluate("flow3_grad", pts, hash=backend,
                                               time=t + 256.0), gpu)
        later = sampler.evaluate(at("flow3_grad_at(p, u_noise_time + 512.0, ivec3(0))"), pts,
                                 hash=backend, time=t)
        assert np.array_equal(later, gpu)
        # half the period is not one (odd rates turn half a turn)
        assert np.abs(ref_flow.flow3_grad(pts, hash=backend, time=t + 128.0) - base).max() > 0.1


def test_per_point_times_equal_the_scalar_time() -> None:
    pts = points(5000, 50.0, seed=9)
    t = np.array([0.5, 17.25, 300.0, -2.0])[np.arange(len(pts)) % 4]
    got = ref_flow.flow3_grad(pts, time=t)
    for k, tk in enumerate((0.5, 17.25, 300.0, -2.0)):
        assert np.array_equal(got[k::4], ref_flow.flow3_grad(pts[k::4], time=tk))


@pytest.mark.parametrize("backend", BACKENDS)
def test_lattice_shift_is_an_exact_offset_and_decorrelates(ctx, sampler, backend: int) -> None:
    """flow3_grad_at(p, t, s) == flow3_grad(p + s) (cube lattice: shifting the hashed cell by
    whole cells is offsetting p); GPU vs twin within the tolerances; a shifted field is
    uncorrelated with the unshifted one."""
    pts = points(50_000, 100.0, seed=10)
    shifted = ref_flow.flow3_grad(pts, hash=backend, time=5.5, shift=SHIFT)
    assert np.array_equal(shifted, ref_flow.flow3_grad(pts + SHIFT, hash=backend, time=5.5))
    call = "flow3_grad_at(p, u_noise_time, ivec3({}, {}, {}))".format(*SHIFT)
    gpu = sampler.evaluate(at(call), pts, hash=backend, time=5.5)
    err = np.abs(gpu - shifted)
    assert err[:, 0].max() <= TOL and err[:, 1:].max() <= GRAD_TOL
    plain = ref_flow.flow3_grad(pts, hash=backend, time=5.5)
    for c in range(4):
        assert abs(np.corrcoef(plain[:, c], shifted[:, c])[0, 1]) < 0.05


def test_shift_wraps_like_glsl_int_arithmetic() -> None:
    """A cell near 2^31 plus a shift wraps mod 2^32 (as GLSL int addition), so a far-origin
    cell folded into the shift stays exact: shift 2^32 is no shift."""
    pts = points(2000, 10.0, seed=11)
    base = ref_flow.flow3_grad(pts, time=1.0)
    assert np.array_equal(ref_flow.flow3_grad(pts, time=1.0, shift=(2**32, -(2**32), 0)), base)
    near = ref_flow.flow3_grad(pts, time=1.0, shift=(2**31 - 3, 0, 0))
    assert np.all(np.isfinite(near)) and np.abs(near - base).max() > 0.1
