"""The landscape's look: soft sun shadows (a height-field march towards the sun,
glsl/landscape/shadow.glsl) and aerial perspective (the fog tinted towards the sun,
glsl/lib/aerial.glsl). Off, neither is compiled and the image is the one before them; on, each
rendered pixel is checked against a float64 twin of what it should be."""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
import pytest

from noisefx.effects.landscape.landscape import look_defines, shadow_bias
from noisefx.passes.ground import Ground
from noisefx.scene.loader import load_scene
from noisefx.scene.overrides import apply_sets, with_overrides
from noisefx.scene.services import scene_services
from noisefx.study.depthview import ViewInfo, surface_points, terrain_mask
from tests.frames import hosted, read_hdr

SIZE = (160, 90)
POSE_TIME = 1.5                     # the landscape flight's frame 45: ridges and valleys
LOW_SUN = "light.direction=[1.0, 0.2, 0.3]"   # from the right, 11 degrees up: long shadows
MARCHED = 4.0                       # <= min_octaves: every pixel marches these octaves


def _posed(scene: str, sets: list[str], time: float = POSE_TIME) -> Any:
    """``scene`` at SIZE with ``sets``, its camera the static pose of the path at ``time``."""
    config = apply_sets(with_overrides(load_scene(scene), size=SIZE), sets)
    position, target, _, fov = config.camera.at(time)
    return dataclasses.replace(config, camera=dataclasses.replace(
        config.camera, path=(), position=tuple(position), target=tuple(target), fov=fov))


def _shot(ctx: Any, config: Any) -> tuple[np.ndarray, np.ndarray | None]:
    """Frame 0's linear HDR (top row first) and the world point behind each pixel (NaN where
    no terrain)."""
    with hosted(ctx, config) as host:
        host.frame(0)
        hdr = read_hdr(host, top_first=True)
        state = host.camera_at(0.0)
        inputs = host.inputs(0, 0.0, state)
        view = ViewInfo(host.size, inputs.camera_position, inputs.view_relative,
                        inputs.projection, state.near, state.far, host.depth)
        depth = host.targets.read_depth()
        points = surface_points(depth, view) + view.camera
        points[~terrain_mask(depth, host.depth)] = np.nan
    return hdr, points


def _march_twin(config: Any, xz: np.ndarray) -> np.ndarray:
    """k * (ray height + bias - terrain) / t at each of the march's samples (steps, n), float64:
    the same samples, bias and stop above the terrain's bound (inf past it) as
    landscape/shadow.glsl. The smallest over the samples: < 0 occluded, >= 1 fully lit."""
    land = config.passes["landscape"]
    sh = land.shadows
    ground = scene_services(config).ground
    marched = Ground(ground.function, dataclasses.replace(ground.params, octaves=MARCHED),
                     ground.scale, ground.height_scale)
    sun = np.asarray(config.light.direction, dtype=np.float64)
    bias = shadow_bias(land, ground.params.weights)
    top = ground.height_scale * sum(abs(w) for w in ground.params.weights[:int(land.octaves)])
    distance = sh.distance if sh.distance is not None else land.noise.scale
    ts = sh.start * (distance / sh.start) ** (np.arange(sh.steps) / (sh.steps - 1))
    y0 = marched.height(xz)
    ratios = np.full((len(ts), len(xz)), np.inf)
    for i, t in enumerate(ts):
        y = y0 + sun[1] * t
        above = y + bias - marched.height(xz + sun[[0, 2]] * t)
        ratios[i] = np.where(y + bias <= top, sh.softness * above / t, np.inf)
    return ratios


def _quad_shared(ratios: np.ndarray) -> np.ndarray:
    """The shader's quad sharing of the march on an (h, w) image (top row first, h and w
    even): the pixel at window (x, y) takes samples lane, lane + 4, ... with lane = (x & 1) |
    (y & 1) << 1 (window y = h - 1 - row), and each 2x2 quad gets its lanes' smallest. In:
    (steps, h, w) ratios; out: (h, w)."""
    steps, h, w = ratios.shape
    rows, cols = np.mgrid[0:h, 0:w]
    lane = (cols & 1) | (((h - 1 - rows) & 1) << 1)
    mine = np.where(np.arange(steps)[:, None, None] % 4 == lane[None], ratios, np.inf).min(axis=0)
    quad = mine.reshape(h // 2, 2, w // 2, 2).min(axis=(1, 3))
    return np.repeat(np.repeat(quad, 2, axis=0), 2, axis=1)


def test_off_compiles_neither_and_changes_nothing(ctx: Any) -> None:
    """Defaults: no define; the tables' other keys changed with both off: the same pixels."""
    config = load_scene("landscape")
    assert look_defines(config.passes["landscape"]) == {}
    plain, _ = _shot(ctx, _posed("landscape", []))
    idle, _ = _shot(ctx, _posed("landscape", ["landscape.shadows.steps=7",
                                              "landscape.shadows.softness=3",
                                              "landscape.aerial.power=2"]))
    assert np.array_equal(plain, idle)


def _shadow_shots(ctx: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """HDR with the low sun and thin fog: shadows off, on, and no sun at all; the twin's ratio
    per pixel (NaN: a quad with sky, or across a silhouette: its 4 points more than 10 % of
    their distance apart, where the near triangle's helper pixels march on its plane
    extended, not on the far terrain the twin sees there)."""
    sets = [LOW_SUN, f"landscape.shadows.octaves={MARCHED}", "landscape.fog_distance=20000.0"]
    off, points = _shot(ctx, _posed("landscape", sets))
    config = _posed("landscape", [*sets, "landscape.shadows.mode=soft"])
    on, _ = _shot(ctx, config)
    sunless, _ = _shot(ctx, _posed("landscape", [*sets, "light.intensity=0.0"]))
    hit = np.isfinite(points).all(axis=2)
    ratios = np.full((config.passes["landscape"].shadows.steps, *hit.shape), np.nan)
    ratios[:, hit] = _march_twin(config, points[hit][:, [0, 2]])
    ratio = _quad_shared(ratios)          # NaN where a quad has a sky pixel
    h, w = hit.shape
    quads = points.reshape(h // 2, 2, w // 2, 2, 3)
    spread = np.linalg.norm(quads.max(axis=(1, 3)) - quads.min(axis=(1, 3)), axis=-1)
    eye = np.asarray(config.camera.position, dtype=np.float64)
    far = np.linalg.norm(quads.mean(axis=(1, 3)) - eye, axis=-1)
    across = np.repeat(np.repeat(~(spread <= 0.1 * far), 2, axis=0), 2, axis=1)
    ratio[across] = np.nan
    return off, on, sunless, ratio


@pytest.mark.gl41
def test_soft_shadows_darken_what_a_ridge_hides_and_leave_the_sunlit_slopes(ctx: Any) -> None:
    """Per pixel against the twin march (at each pixel's depth-buffer point, the quad sharing
    included): where the twin is clearly occluded (ratio < -0.3: visibility 0) the pixel is
    the one without any sun, where it is clearly lit (ratio > 1.3: visibility 1) the one
    without shadows, to the bit, in 99 % of each (the depth point is the tessellated surface,
    the shader's the interpolated one; a quad's helper pixels march where the triangle's plane
    extends); and the sun those hidden pixels lose is a fifth of their light or more."""
    off, on, sunless, ratio = _shadow_shots(ctx)
    hidden, lit = ratio < -0.3, ratio > 1.3
    print(f"hidden {hidden.sum()}, lit {lit.sum()} of {ratio.size}")
    assert hidden.sum() > 500 and lit.sum() > 500          # the view shows both
    dark = (on[hidden] == sunless[hidden]).all(axis=1)
    same = (on[lit] == off[lit]).all(axis=1)
    lost = 1.0 - sunless[hidden].sum() / off[hidden].sum()
    print(f"hidden as sunless: {dark.mean():.4f}; lit unchanged: {same.mean():.4f}; "
          f"sun lost where hidden: {lost:.3f}")
    assert dark.mean() > 0.99 and same.mean() > 0.99
    assert lost > 0.2


@pytest.mark.gl41
def test_aerial_perspective_tints_the_far_terrain_towards_the_sun(ctx: Any) -> None:
    """Fog complete past 300 m (fog_distance 100 m): a terrain pixel looking into the sun is
    the tint's share mixed into the fog colour, one looking away the fog colour itself
    (float16 HDR: 1e-3 relative)."""
    fog, tint = (0.5, 0.6, 0.7), (1.0, 0.5, 0.2)
    sets = ["light.direction=[0.0, 0.05, -1.0]", f"landscape.fog_color={list(fog)}",
            "landscape.fog_distance=100.0", f"landscape.aerial.color={list(tint)}",
            "landscape.aerial.strength=0.8", "landscape.aerial.power=1.0"]
    lin = np.array([fog, tint]) ** 2.2                      # lib/color.glsl's decode
    sun = np.array([0.0, 0.05, -1.0]) / np.linalg.norm([0.0, 0.05, -1.0])
    for target_z in (-1.0, 1.0):
        config = _posed("landscape", sets)
        x, y, z = config.camera.position
        config = dataclasses.replace(config, camera=dataclasses.replace(
            config.camera, target=(x, y - 300.0, z + 1500.0 * target_z)))
        hdr, points = _shot(ctx, config)
        far = np.linalg.norm(points - np.array([x, y, z]), axis=2) > 400.0
        assert far.sum() > 1000
        rays = (points - np.array([x, y, z]))[far]
        rays /= np.linalg.norm(rays, axis=1, keepdims=True)
        share = 0.8 * np.maximum(rays @ sun, 0.0)
        # into the sun the tint shows; away from it none
        assert share.mean() > 0.6 if target_z < 0 else share.max() == 0.0
        expected = lin[0] + (lin[1] - lin[0]) * share[:, None]
        err = np.abs(hdr[far] - expected).max()
        print(f"target z {target_z:+}: {far.sum()} far pixels, share {share.mean():.3f}, "
              f"max error {err:.2e}")
        assert err < 2e-3


def test_the_sweeps_look_rows_time_three_variants_and_measure_their_change(ctx: Any) -> None:
    """The landscape sweep's look rows (quick, 64 x 36, the low sun, on a scene that turns the
    shadows on itself, as the showcases do: the first variant must turn them off): one row per
    variant, in order; the first is the reference (no change), the shadows change the image.
    No assertion on the times beyond their being measured."""
    from noisefx.effects.landscape.studies import look
    from noisefx.scene.studies import SceneStudies
    from noisefx.study.harness import Session

    session = Session(ctx, str(ctx.info["GL_RENDERER"]), quick=True, scenes=SceneStudies())
    base = apply_sets(with_overrides(load_scene("landscape"), size=(64, 36)),
                      [LOW_SUN, "landscape.shadows.mode=soft"])
    rows = look.rows(session, base, 45)
    assert [r.label for r in rows] == [label for label, _ in look.VARIANTS]
    assert rows[0].extra["rmse"] == 0.0 and rows[0].extra["time_ratio"] == 1.0
    assert rows[1].extra["rmse"] > 0.0 and rows[1].extra["max_levels"] > 0.0
    assert all(r.seconds > 0.0 for r in rows)


@pytest.mark.gl41
def test_the_per_pixel_march_without_quad_sharing_is_the_same_picture(
        ctx: Any, monkeypatch: pytest.MonkeyPatch) -> None:
    """The fallback where GL_ARB_derivative_control is missing (forced here by
    LANDSCAPE_SHADOW_PER_PIXEL): every pixel marches every sample. It compiles, and the
    quad-shared image is within 1 level RMS of it (measured 0.28 on the landscape flight at
    640 x 360; the differences sit at silhouettes, where a quad spans two surfaces)."""
    import noisefx.effects.landscape.landscape as land

    sets = [LOW_SUN, "landscape.shadows.mode=soft"]
    shared, _ = _shot(ctx, _posed("landscape", sets))
    plain = land.look_defines
    monkeypatch.setattr(land, "look_defines",
                        lambda s: {**plain(s), "LANDSCAPE_SHADOW_PER_PIXEL": 1})
    alone, _ = _shot(ctx, _posed("landscape", sets))
    assert not np.array_equal(shared, alone)              # the define took effect
    srgb = [np.clip(x, 0.0, 1.0) ** (1 / 2.2) * 255.0 for x in (shared, alone)]
    rms = float(np.sqrt(np.mean((srgb[0] - srgb[1]) ** 2)))
    print(f"quad-shared against per-pixel: RMS {rms:.2f} levels")
    assert rms < 1.0
