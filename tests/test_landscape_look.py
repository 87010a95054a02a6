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
    """The smallest k * (ray height + bias - terrain) / t over the march's samples (float64;
    the shader clamps it to [0, 1] and smoothsteps): < 0 occluded, >= 1 fully lit. The same
    samples, bias and stop above the terrain's bound as landscape/shadow.glsl."""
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
    ratio = np.full(len(xz), np.inf)
    for t in ts:
        y = y0 + sun[1] * t
        going = y + bias <= top
        above = y + bias - marched.height(xz + sun[[0, 2]] * t)
        ratio = np.where(going, np.minimum(ratio, sh.softness * above / t), ratio)
    return ratio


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
    per pixel (NaN: sky)."""
    sets = [LOW_SUN, f"landscape.shadows.octaves={MARCHED}", "landscape.fog_distance=20000.0"]
    off, points = _shot(ctx, _posed("landscape", sets))
    config = _posed("landscape", [*sets, "landscape.shadows.mode=soft"])
    on, _ = _shot(ctx, config)
    sunless, _ = _shot(ctx, _posed("landscape", [*sets, "light.intensity=0.0"]))
    ratio = np.full(points.shape[:2], np.nan)
    hit = np.isfinite(points).all(axis=2)
    ratio[hit] = _march_twin(config, points[hit][:, [0, 2]])
    return off, on, sunless, ratio


@pytest.mark.gl41
def test_soft_shadows_darken_what_a_ridge_hides_and_leave_the_sunlit_slopes(ctx: Any) -> None:
    """Per pixel against the twin march (at the pixel's depth-buffer point): where the twin is
    clearly occluded (ratio < -0.3: visibility 0) the pixel is the one without any sun, where
    it is clearly lit (ratio > 1.3: visibility 1) the one without shadows, to the bit, in
    99 % of each (the depth point is the tessellated surface, the shader's the interpolated
    one); and the sun those hidden pixels lose is a fifth of their light or more."""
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
