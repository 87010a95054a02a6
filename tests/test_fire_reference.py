"""The float64 fire march (noisefx.effects.fire.twin.march): exactness on constant density, the
sampler, the occluder modes, misses and cameras inside, rotation, convergence, early exit."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from noisefx.effects.fire.profile import load_profile
from noisefx.effects.fire.twin.march import (
    UnitParams,
    bilinear,
    box_interval,
    continuous,
    march,
    profile_lookup,
)
from noisefx.paths import ASSETS_ROOT

C = np.array([0.9, 0.5, 0.2])
A = 0.6


def constant_profile(colour=C, alpha=A, shape=(8, 4)) -> np.ndarray:
    prof = np.empty((*shape, 4))
    prof[..., :3] = colour
    prof[..., 3] = alpha
    return prof


def rotation(axis, degrees: float) -> np.ndarray:
    """Rodrigues: right-handed rotation about ``axis``."""
    k = np.asarray(axis, dtype=np.float64)
    k = k / np.linalg.norm(k)
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    t = np.radians(degrees)
    return np.eye(3) + np.sin(t) * kx + (1 - np.cos(t)) * kx @ kx


def flame() -> np.ndarray:
    return load_profile(ASSETS_ROOT / "fire" / "flame.png")


# chords that stay inside the cylinder rho <= 1 (z = 0 plane), unit H = 2, w = 0.35, at P
P = np.array([1.0, -2.0, 3.0])
H, W = 2.0, 0.35


def at(x: float, y: float, z: float) -> np.ndarray:
    """A point relative to the unit's base P."""
    return P + np.array([x, y, z])


_DIAG = np.array([1.0, 1.0, 0.0]) / np.sqrt(2.0)
CHORDS = [   # origin, direction, chord length (metres)
    (at(-5.0, 0.5 * H, 0.0), [1.0, 0.0, 0.0], 2 * W * H),                 # across, mid-height
    (at(0.0, -4.0, 0.0), [0.0, 1.0, 0.0], H),                             # up the axis
    (at(0.3 * W * H, 1.7 * H, 0.0), [0.0, -1.0, 0.0], H),                  # down, off-axis
    (at(0.0, 0.5 * H, 0.0) - 3.0 * _DIAG, _DIAG, 2 * W * H * np.sqrt(2)),  # diagonal
]


@pytest.mark.parametrize("steps", [1.0, 1.5, 3.0, 7.3, 16.0, 64.0])
@pytest.mark.parametrize("jitter", [0.01, 0.5, 0.93])
def test_constant_density_is_exact_for_any_steps(steps: float, jitter: float) -> None:
    # piecewise-constant density: the step formula is the exact integral, at every step count
    # (jitter 0 would put the first sample of a side entry exactly on rho = 1, where rounding
    # decides between the profile's edge and empty)
    density = 3.0
    unit = UnitParams(constant_profile(), position=P, size=H, width=W, density=density,
                      steps=steps)
    origins = np.array([c[0] for c in CHORDS])
    dirs = np.array([c[1] for c in CHORDS], dtype=np.float64)
    chord = np.array([c[2] for c in CHORDS])
    expected_alpha = 1.0 - np.exp(-density * A * chord / H)
    rad, alpha = march(unit, origins, dirs, jitter=jitter)
    np.testing.assert_allclose(alpha, expected_alpha, rtol=1e-12)
    np.testing.assert_allclose(rad, C * expected_alpha[:, None], rtol=1e-12)
    add = UnitParams(constant_profile(), position=P, size=H, width=W, density=density,
                     steps=steps, mode="additive", intensity=2.5)
    rad, alpha = march(add, origins, dirs, jitter=jitter)
    np.testing.assert_allclose(rad, 2.5 * C * (density * A * chord / H)[:, None], rtol=1e-12)
    assert not alpha.any()


def test_per_ray_jitter_and_non_unit_directions() -> None:
    unit = UnitParams(constant_profile(), position=P, size=H, width=W, density=2.0, steps=5.0)
    origins = np.array([c[0] for c in CHORDS])
    dirs = np.array([c[1] for c in CHORDS], dtype=np.float64) * [[3.0], [0.2], [1.0], [7.0]]
    chord = np.array([c[2] for c in CHORDS])
    _, alpha = march(unit, origins, dirs, jitter=np.array([0.01, 0.0, 0.25, 0.999]))
    np.testing.assert_allclose(alpha, 1.0 - np.exp(-2.0 * A * chord / H), rtol=1e-12)
    with pytest.raises(ValueError, match="jitter"):
        march(unit, origins, dirs, jitter=1.0)


def test_bilinear_matches_gl_linear_by_hand() -> None:
    # 2 rows x 3 columns, one channel: texel centres u = 1/6, 1/2, 5/6 and v = 1/4, 3/4
    tex = np.array([[0.0, 3.0, 6.0],
                    [12.0, 15.0, 18.0]])[..., None]
    u = np.array([1 / 6, 1 / 2, 1 / 3, 0.0, 1.0, -0.4, 1.7, 1 / 3, 1 / 2, 0.75])
    v = np.array([0.25, 0.75, 0.25, 0.25, 0.75, 0.25, 0.75, 0.5, -2.0, 0.6])
    # (1/3, 1/4): halfway between texels 0 and 1 of row 0 -> 1.5; u = 0 or below clamps to
    # the first column; (1/3, 1/2): halfway in both -> (1.5 + 13.5) / 2; v = 0.6 -> row blend
    # 0.7; u = 0.75 -> 3/4 of the way from column 1 to 2: 3 + 2.25 + 0.7 * 12
    expected = [0.0, 15.0, 1.5, 0.0, 18.0, 0.0, 18.0, 7.5, 3.0, 5.25 + 0.7 * 12.0]
    np.testing.assert_allclose(bilinear(tex, u, v)[:, 0], expected, rtol=1e-12, atol=1e-12)


def test_profile_lookup_empty_outside_and_clamped_below() -> None:
    tex = np.array([[1.0, 2.0],
                    [3.0, 4.0]])[..., None]
    rho = np.array([1.0, 1.0 + 1e-12, 0.0, 0.5, 0.5, 0.25])
    v = np.array([1.0, 0.5, 1.0 + 1e-12, -0.3, 0.0, 0.75])
    # rho = 1 and v = 1 are still inside (clamped to the edge texels), just beyond is empty;
    # v < 0 reads as v = 0 (the bottom row, itself clamped)
    expected = [4.0, 0.0, 0.0, 1.5, 1.5, 3.0]
    np.testing.assert_allclose(profile_lookup(tex, rho, v)[:, 0], expected, rtol=1e-12)


def _two_colour_unit(adaptive: bool, mode: str = "absorb") -> UnitParams:
    # H = 1, w = 0.5: the box spans x in [-0.5, 0.5]; steps 4 -> D = 0.25 m.
    # Two columns: c0 for rho <= 1/4, c1 for rho >= 3/4 (texel centres), alpha 0.8 everywhere.
    prof = np.empty((2, 2, 4))
    prof[:, 0] = (*C0, 0.8)
    prof[:, 1] = (*C1, 0.8)
    return UnitParams(prof, size=1.0, width=0.5, density=5.0, steps=4.0, adaptive=adaptive,
                      mode=mode)


C0 = np.array([1.0, 0.8, 0.1])
C1 = np.array([0.3, 0.05, 0.0])


@pytest.mark.parametrize("mode", ["absorb", "additive"])
def test_adaptive_and_fixed_last_step_by_hand(mode: str) -> None:
    # A ray along +x at z = 0, mid-height, entering at s = 2 (x = -0.5); the occluder at
    # s = 2.6 (x = 0.1). Segments of 0.25 from s0 = 2, samples at their middles:
    #   x = -0.375 (rho 0.75: c1), -0.125 (rho 0.25: c0), 0.125 (c0, behind the surface), ...
    # adaptive: s1 = 2.6, segments 0.25, 0.25, 0.1; the last sample at x = 0.05 (rho 0.1: c0)
    # fixed: the full-length samples at x = -0.375, -0.125; the one at 0.125 >= s_occ stops it
    origin = np.array([[-2.5, 0.5, 0.0]])
    direction = np.array([[1.0, 0.0, 0.0]])
    tau, tau_last = 5.0 * 0.8 * 0.25, 5.0 * 0.8 * 0.1
    g, g_last = 1.0 - np.exp(-tau), 1.0 - np.exp(-tau_last)
    if mode == "absorb":
        fixed = C1 * g + np.exp(-tau) * C0 * g
        adaptive = fixed + np.exp(-2 * tau) * C0 * g_last
        alphas = (1.0 - np.exp(-2 * tau), 1.0 - np.exp(-2 * tau - tau_last))
    else:
        fixed = (C1 + C0) * tau
        adaptive = fixed + C0 * tau_last
        alphas = (0.0, 0.0)
    for is_adaptive, expected, alpha_expected in ((False, fixed, alphas[0]),
                                                  (True, adaptive, alphas[1])):
        rad, alpha = march(_two_colour_unit(is_adaptive, mode), origin, direction, s_occ=2.6)
        np.testing.assert_allclose(rad[0], expected, rtol=1e-12, err_msg=f"adaptive={is_adaptive}")
        assert alpha[0] == pytest.approx(alpha_expected, rel=1e-12, abs=1e-15)
    # no occluder: both march all four samples alike
    rad_a, _ = march(_two_colour_unit(True, mode), origin, direction)
    rad_f, _ = march(_two_colour_unit(False, mode), origin, direction, s_occ=np.inf)
    np.testing.assert_allclose(rad_a, rad_f, rtol=1e-14)


def test_fixed_mode_jitter_moves_the_cut() -> None:
    # jitter 0: samples at the segment starts x = -0.5, -0.25, 0 (all in front of x = 0.1) and
    # 0.25 (dropped): three full segments; adaptive ends exactly on the surface (0.6 m)
    origin, direction = np.array([[-2.5, 0.5, 0.0]]), np.array([[1.0, 0.0, 0.0]])
    flat = UnitParams(constant_profile(alpha=0.8), size=1.0, width=0.5, density=5.0, steps=4.0)
    for adaptive, length in ((False, 0.75), (True, 0.6)):
        unit = UnitParams(flat.profile, size=1.0, width=0.5, density=5.0, steps=4.0,
                          adaptive=adaptive)
        _, alpha = march(unit, origin, direction, s_occ=2.6, jitter=0.0)
        assert alpha[0] == pytest.approx(1.0 - np.exp(-4.0 * length), rel=1e-12)


def test_misses_and_occluders_in_front_give_nothing() -> None:
    unit = UnitParams(constant_profile(), position=P, size=H, width=W, density=3.0)
    origins = np.array([
        at(-5.0, 0.5 * H, 0.0),          # pointing away
        at(-5.0, 0.5 * H, 2.0),          # passing beside the box (z outside)
        at(-5.0, 1.5 * H, 0.0),          # parallel to the top slab, above it
        at(-5.0, 0.5 * H, 0.0),          # box behind an occluder
        at(5.0, 0.5 * H, 0.0),           # the box entirely behind the camera
    ])
    dirs = np.array([[-1.0, 0, 0], [1.0, 0, 0], [1.0, 0, 0], [1.0, 0, 0], [1.0, 0, 0]])
    s_occ = np.array([np.inf, np.inf, np.inf, 4.0, np.inf])
    entry, exit_ = box_interval(unit, origins, dirs)
    assert entry[1] > exit_[1] and entry[2] > exit_[2] and exit_[0] < 0 and exit_[4] < 0
    for adaptive in (True, False):
        u = UnitParams(unit.profile, position=P, size=H, width=W, density=3.0,
                       adaptive=adaptive)
        rad, alpha = march(u, origins, dirs, s_occ=s_occ)
        assert not rad.any() and not alpha.any()


def test_camera_inside_the_unit_starts_at_zero() -> None:
    unit = UnitParams(constant_profile(), position=P, size=H, width=W, density=3.0,
                      steps=7.0)
    inside = at(0.1 * W * H, 0.5 * H, 0.0)
    origins = np.array([inside, inside, inside])
    dirs = np.array([[1.0, 0, 0], [-1.0, 0, 0], [0, 1.0, 0]])
    length = np.array([0.9 * W * H, 1.1 * W * H, 0.5 * H])   # from the camera to the exit
    entry, _ = box_interval(unit, origins, dirs)
    assert (entry < 0).all()
    _, alpha = march(unit, origins, dirs, jitter=0.3)
    np.testing.assert_allclose(alpha, 1.0 - np.exp(-3.0 * A * length / H), rtol=1e-12)


def _front_rays(unit: UnitParams, n: int = 9, distance: float = 4.0):
    """A perspective fan of n x n rays from a camera in front of the unit (local -z)."""
    h, w = unit.size, unit.width
    xs = np.linspace(-1.1 * w * h, 1.1 * w * h, n)
    ys = np.linspace(-0.05 * h, 1.05 * h, n)
    x, y = np.meshgrid(xs, ys)
    target = np.stack([x.ravel(), y.ravel(), np.zeros(x.size)], axis=-1)
    camera = np.array([0.15 * h, 0.45 * h, -distance * h])
    return np.tile(camera, (x.size, 1)), target - camera


def test_rotated_unit_viewed_along_its_axis_equals_unrotated() -> None:
    prof = flame()
    base = UnitParams(prof, size=1.5, width=0.35, density=6.0, steps=16.0)
    r = rotation([1.0, 2.0, -0.5], 57.0)
    pos = np.array([10.0, -3.0, 2.5])
    rotated = UnitParams(prof, position=pos, size=1.5, width=0.35, density=6.0, steps=16.0,
                         rotation=r)
    # down the axis from above (local -y) on a grid of offsets, and an oblique perspective fan
    g = np.linspace(-0.5, 0.5, 7)
    gx, gz = np.meshgrid(g, g)
    local_o = np.stack([gx.ravel(), np.full(gx.size, 3.0), gz.ravel()], axis=-1)
    local_d = np.tile([0.0, -1.0, 0.0], (gx.size, 1))
    fan_o, fan_d = _front_rays(base)
    local_o = np.concatenate([local_o, fan_o])
    local_d = np.concatenate([local_d, fan_d])
    rad0, a0 = march(base, local_o, local_d, jitter=0.37)
    rad1, a1 = march(rotated, pos + local_o @ r.T, local_d @ r.T, jitter=0.37)
    assert rad0[:49].max() > 0.05 and rad0[49:].max() > 0.05        # the rays see the flame
    np.testing.assert_allclose(rad1, rad0, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(a1, a0, rtol=1e-9, atol=1e-12)


def test_brightness_converges_with_steps_on_flame() -> None:
    unit = UnitParams(flame(), size=2.0, width=0.35, density=6.0)
    origins, dirs = _front_rays(unit, n=8)
    ref, _ = continuous(unit, origins, dirs, steps=8192.0)
    errors = []
    for steps in (4.0, 16.0, 64.0, 256.0):
        rad, _ = march(UnitParams(unit.profile, size=2.0, width=0.35, density=6.0, steps=steps),
                     origins, dirs)
        errors.append(np.abs(rad - ref).max())
    assert ref.max() > 0.2
    # each 4x step refinement cuts the worst ray's error by >= 4x (midpoint rule, measured
    # ~10-25x); 16 steps is within 2 % of the peak brightness, 4 steps is not
    assert all(b < a / 4.0 for a, b in itertools.pairwise(errors)), errors
    assert errors[1] < 0.02 * ref.max() < errors[0], errors
    # the discrete march at 4096 steps is the same integral as the continuous one
    rad, _ = march(UnitParams(unit.profile, size=2.0, width=0.35, density=6.0, steps=4096.0),
                 origins, dirs)
    np.testing.assert_allclose(rad, ref, atol=1e-5 * ref.max())


def test_occluder_converges_adaptive_much_faster_than_fixed() -> None:
    # a wall just behind the unit's centre plane: the adaptive last step ends on it (error of
    # the march itself, ~O(D^2): measured 23x smaller from 16 to 64 steps); the fixed march
    # keeps or drops a whole step there (paper 4.1: banding; measured 18x the adaptive
    # error at 32 steps, and only 1.6x smaller from 16 to 64 steps)
    prof = flame()
    origins, dirs = _front_rays(UnitParams(prof, size=1.0, width=0.35), n=8)
    dirs = dirs / np.linalg.norm(dirs, axis=-1, keepdims=True)
    s_occ = (0.05 - origins[:, 2]) / dirs[:, 2]              # the plane z = 0.05
    ref, _ = continuous(UnitParams(prof, size=1.0, width=0.35, density=6.0), origins, dirs,
                        s_occ=s_occ, steps=8192.0)
    err = {}
    for steps in (16.0, 32.0, 64.0):
        for adaptive in (True, False):
            u = UnitParams(prof, size=1.0, width=0.35, density=6.0, steps=steps,
                           adaptive=adaptive)
            rad, _ = march(u, origins, dirs, s_occ=s_occ)
            err[steps, adaptive] = np.abs(rad - ref).mean()
    assert err[32.0, True] < 0.2 * err[32.0, False], err
    assert err[64.0, True] < err[16.0, True] / 8.0, err
    assert err[64.0, False] > err[16.0, False] / 4.0, err


def test_turbulence_callable_gets_world_points_and_moves_the_lookup() -> None:
    r = rotation([0.0, 0.0, 1.0], 30.0)
    unit = UnitParams(constant_profile(), position=P, size=H, width=W, density=3.0,
                      roughness=1.0, rotation=r)
    origins = np.array([P + r @ [-5.0, 0.5 * H, 0.0]])
    dirs = np.array([r @ [1.0, 0.0, 0.0]])
    seen = []

    def pull_up(points: np.ndarray) -> np.ndarray:
        seen.append(points)
        return np.full(len(points), -10.0)       # v = y + 10 sqrt(0.5 + y) > 1: empty

    rad, alpha = march(unit, origins, dirs, turbulence=pull_up)
    assert not rad.any() and not alpha.any()
    q = unit.local(np.concatenate(seen))
    # 16 segments of the 2 w H chord (a 17th of ~1e-16 m where rounding leaves one), on the ray
    assert 16 <= len(q) <= 17 and np.all(np.abs(q[:, 0]) <= W + 1e-12)
    np.testing.assert_allclose(q[:, 1:], np.tile([0.5, 0.0], (len(q), 1)), atol=1e-12)

    def zero(points: np.ndarray) -> np.ndarray:
        return np.zeros(len(points))

    np.testing.assert_allclose(march(unit, origins, dirs, turbulence=zero)[0],
                               march(unit, origins, dirs)[0], rtol=1e-15)


@pytest.mark.parametrize("bias", [0.0, 0.5])
@pytest.mark.parametrize(("height", "roughness", "turb"),
                         [(0.75, 1.0, 0.1), (0.75, 2.0, 0.1), (0.3, 1.0, -0.2), (0.1, 1.0, 0.5)])
def test_turbulence_offset_grows_with_sqrt_height(height: float, roughness: float,
                                                  turb: float, bias: float) -> None:
    # two rows: red 0 at the base row, 1 at the top row -> red(v) = clamp((v - 1/4) / (1/2));
    # along a horizontal chord the lookup height is v = y - roughness turb sqrt(bias + y)
    # (bias 0: the pass's shader; 0.5: the NVIDIA sample)
    prof = np.zeros((2, 3, 4))
    prof[1, :, 0] = 1.0
    prof[..., 3] = 0.5
    unit = UnitParams(prof, size=2.0, width=0.4, density=2.0, roughness=roughness, steps=6.0,
                      height_bias=bias)
    origins, dirs = np.array([[-3.0, height * 2.0, 0.0]]), np.array([[1.0, 0.0, 0.0]])
    rad, alpha = march(unit, origins, dirs, turbulence=lambda p: np.full(len(p), turb))
    v = height - roughness * turb * np.sqrt(bias + height)
    red = np.clip((v - 0.25) / 0.5, 0.0, 1.0)
    assert alpha[0] == pytest.approx(1.0 - np.exp(-2.0 * 0.5 * 0.8), rel=1e-12)
    np.testing.assert_allclose(rad[0], (red * alpha[0], 0.0, 0.0), rtol=1e-12, atol=1e-15)


def test_turbulence_offset_vanishes_at_the_base() -> None:
    # the pass's law sqrt(y): a ray along the base row reads the base whatever the noise;
    # the NVIDIA law sqrt(0.5 + y) pulls it up to v = sqrt(0.5) (turb -1, roughness 1)
    prof = np.zeros((2, 3, 4))
    prof[1, :, 0] = 1.0
    prof[..., 3] = 0.5
    origins, dirs = np.array([[-3.0, 1e-9, 0.0]]), np.array([[1.0, 0.0, 0.0]])
    for bias, red in ((0.0, 0.0), (0.5, (np.sqrt(0.5) - 0.25) / 0.5)):
        unit = UnitParams(prof, width=0.4, roughness=1.0, height_bias=bias)
        rad, alpha = march(unit, origins, dirs, turbulence=lambda p: -np.ones(len(p)))
        assert rad[0, 0] == pytest.approx(red * alpha[0], abs=1e-7) and alpha[0] > 0.5


@pytest.mark.parametrize("steps", [2.0, 5.5, 16.0])
def test_smaller_box_is_exact_on_constant_density(steps: float) -> None:
    # the pass marches a box shrunk to the profile's radius: chord 2 b H across, rho = |x| / w
    unit = UnitParams(constant_profile(), position=P, size=H, width=W, density=3.0,
                      steps=steps, box_width=0.6 * W)
    origins = np.array([at(-5.0, 0.5 * H, 0.0), at(0.0, -3.0, 0.59 * W * H)])
    dirs = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    chord = np.array([2 * 0.6 * W * H, H])
    entry, exit_ = box_interval(unit, origins, dirs)
    np.testing.assert_allclose(exit_ - entry, chord, rtol=1e-12)
    _, alpha = march(unit, origins, dirs, jitter=0.3)
    np.testing.assert_allclose(alpha, 1.0 - np.exp(-3.0 * A * chord / H), rtol=1e-12)
    # beside the smaller box (but inside the full one): nothing
    _, alpha = march(unit, [at(0.0, -3.0, 0.8 * W * H)], [[0.0, 1.0, 0.0]])
    assert alpha[0] == 0.0
    with pytest.raises(ValueError, match="box_width"):
        UnitParams(constant_profile(), width=W, box_width=1.1 * W)


def test_smaller_box_keeps_rho_and_step_of_the_full_width() -> None:
    # two columns, red 0 | 1: red(rho) = clamp((rho - 1/4) / (1/2)); box b = w / 2, so across
    # it rho = |x| / (w H) only reaches 1/2. steps 8 -> D = w H / 4 puts segment boundaries on
    # the kinks (|x| = w H / 4), so the midpoint sum is exact: integral of red over the chord
    # = 2 w H * integral_{1/4}^{1/2} 2 (u - 1/4) du = w H / 8
    prof = np.zeros((2, 2, 4))
    prof[:, 1, 0] = 1.0
    prof[..., 3] = 0.5
    unit = UnitParams(prof, size=H, width=W, density=3.0, steps=8.0, box_width=0.5 * W,
                      mode="additive", roughness=1.0)
    seen: list[np.ndarray] = []

    def record(points: np.ndarray) -> np.ndarray:
        seen.append(points)
        return np.zeros(len(points))

    rad, _ = march(unit, [[-5.0, 0.5 * H, 0.0]], [[1.0, 0.0, 0.0]], turbulence=record)
    assert rad[0, 0] == pytest.approx(3.0 * 0.5 * (W * H / 8.0) / H, rel=1e-12)
    assert len(seen[0]) == 4                    # the w H chord in steps of 2 w H / 8


def test_sample_cap_lengthens_the_steps() -> None:
    # a needle (w = 0.01) marched up its axis at 4096 steps per diameter: D = 4.9e-6 H, so
    # 204800 samples; the shader caps at 8192 equal steps of H / 8192 instead
    unit = UnitParams(constant_profile(), width=0.01, steps=4096.0, roughness=1.0)
    seen: list[np.ndarray] = []

    def record(points: np.ndarray) -> np.ndarray:
        seen.append(points)
        return np.zeros(len(points))

    origins, dirs = np.array([[0.0, -1.0, 0.0]]), np.array([[0.0, 1.0, 0.0]])
    _, alpha = march(unit, origins, dirs, turbulence=record, jitter=0.0)
    y = np.concatenate(seen)[:, 1]
    assert len(y) == 8192
    np.testing.assert_allclose(np.diff(y), 1.0 / 8192, rtol=1e-9)
    assert alpha[0] == pytest.approx(1.0 - np.exp(-6.0 * A), rel=1e-12)
    seen.clear()
    march(unit, origins, dirs, turbulence=record, max_samples=None)
    assert len(np.concatenate(seen)) == 204800


def test_early_exit_mirrors_the_gpu_break() -> None:
    # dense constant fog: a 10 m chord (w = 5, H = 1) in 100 steps of D = 0.1 m, tau =
    # 5 * 0.6 * 0.1 / 1 = 0.3 per step; T before sample k is e^(-0.3 k) >= 1e-4 for k <= 30,
    # so the GPU's break after T < 1e-4 keeps 31 of the 100 samples
    unit = UnitParams(constant_profile(), size=1.0, width=5.0, density=5.0, steps=100.0)
    origin, direction = np.array([[-10.0, 0.5, 0.0]]), np.array([[1.0, 0.0, 0.0]])
    rad_full, a_full = march(unit, origin, direction)
    rad_cut, a_cut = march(unit, origin, direction, t_min=1e-4)
    taken = int(np.floor(np.log(1e-4) / -0.3)) + 1
    assert taken == 31
    assert a_full[0] == pytest.approx(1.0 - np.exp(-0.3 * 100), rel=1e-12)
    assert a_cut[0] == pytest.approx(1.0 - np.exp(-0.3 * taken), rel=1e-12)
    np.testing.assert_allclose(rad_cut[0], C * a_cut[0], rtol=1e-12)
    assert np.abs(rad_full - rad_cut).max() < 1e-4


def test_unit_params_reject_bad_values() -> None:
    prof = constant_profile()
    with pytest.raises(ValueError, match="steps"):
        UnitParams(prof, steps=0.5)
    with pytest.raises(ValueError, match="mode"):
        UnitParams(prof, mode="glow")
    with pytest.raises(ValueError, match="profile"):
        UnitParams(prof[..., :3])
    with pytest.raises(ValueError, match="rotation"):
        UnitParams(prof, rotation=np.eye(2))
