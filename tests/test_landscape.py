"""The landscape pass through the scene host: no cracks, culling, the two levels of detail, no
popping, the flat plane, raw float32 far out, what gets built, and depth. The extreme cases (a
camera below the ground and 10 km up, target_px 0.01 and 1e4, 0 and 16 octaves, far origins
1e7 m out) are declared in ``noisefx.effects.landscape.studies.extremes`` and run by
``tests/test_extremes.py``.

Renders are 320x180 (the grazing scene is 640x360 on disk) and every tolerance below was
measured on llvmpipe (Mesa 22.3.6, LLVM 15) first; the measured values are in the comments.
Images are compared as 8-bit sRGB (``rms``: root mean square over every channel, ``max``: the
largest channel difference); background tests read the linear HDR target, where the clear
colour is exact.
"""

from __future__ import annotations

import itertools
import math
from typing import Any

import numpy as np
import pytest

from noisefx.effects.landscape.grid import grid_centre
from noisefx.effects.landscape.landscape import GL_MAX_TESS_GEN_LEVEL
from noisefx.effects.landscape.studies.twin_check import Shot, landscape_pass, moved, shoot
from noisefx.effects.landscape.twin import tese
from noisefx.effects.landscape.twin.common import focal_px, octave_constant, octave_count
from noisefx.gl.rawgl import RawGL
from noisefx.noise import ref_fractal
from noisefx.noise.origin import period_vectors
from noisefx.passes.camera import CameraState
from noisefx.scene.config import SceneConfig
from noisefx.scene.loader import load_scene, parse_document
from noisefx.scene.overrides import apply_sets
from noisefx.scene.services import scene_services
from noisefx.schema.fields import plain_document
from noisefx.schema.kinds import SceneError
from tests.frames import hosted, image_rays

SIZE = (320, 180)
GRAZING = "landscape_grazing"
FLIGHT = "landscape"
MAGENTA = "render.background=[1.0, 0.0, 1.0]"     # linear (1, 0, 1): no terrain colour


# ---------------------------------------------------------------------------------------------
# helpers



def scene(name: str, *sets: str, sky: bool = True, size: tuple[int, int] = SIZE) -> SceneConfig:
    """Bundled scene ``name`` at ``size`` with ``sets``; ``sky=False`` drops its [sky] table
    from the document before it is validated (the pass is then not built at all)."""
    base = load_scene(name)
    raw = plain_document(base.raw)
    if not sky:
        raw.pop("sky", None)
    cfg = parse_document(raw, base.source)
    return apply_sets(cfg, [f"render.size=[{size[0]}, {size[1]}]", *sets])


def render(ctx, cfg: SceneConfig, camera: CameraState | None = None, index: int = 0) -> Shot:
    with hosted(ctx, cfg, stats=True) as host:
        return shoot(host, camera, index)


def rgb_diff(a: np.ndarray, b: np.ndarray) -> tuple[float, float, float]:
    """(rms, max, fraction of pixels with any channel different) of two 8-bit images."""
    d = a.astype(np.float64) - b.astype(np.float64)
    return (float(np.sqrt(np.mean(d * d))), float(np.abs(d).max()),
            float((np.abs(d).max(-1) > 0).mean()))


def pitched(xz: tuple[float, float], height: float, pitch_deg: float, fov: float, near: float,
            far: float) -> CameraState:
    """A camera at ``height`` over ``xz`` looking towards -z, ``pitch_deg`` below level."""
    p = math.radians(pitch_deg)
    pos = (xz[0], height, xz[1])
    return CameraState(pos, (xz[0], height - math.sin(p), xz[1] - math.cos(p)),
                       (0.0, 1.0, 0.0), fov, near, far)


def background(hdr: np.ndarray) -> np.ndarray:
    """Pixels that are exactly the magenta clear colour."""
    return (hdr[..., 0] == 1.0) & (hdr[..., 1] == 0.0) & (hdr[..., 2] == 1.0)


def holes_below_terrain(bg: np.ndarray) -> int:
    """Background pixels below the topmost terrain pixel of their column.

    With a level camera every image column is a vertical plane through the eye, and a height
    field seen from above it is then covered from its topmost pixel down: a ray below one that
    meets the terrain meets it too, nearer. A background pixel below the top is a crack."""
    terrain = ~bg
    top = np.where(terrain.any(0), np.argmax(terrain, axis=0), bg.shape[0])
    rows = np.arange(bg.shape[0])[:, None]
    return int((bg & (rows > top[None, :])).sum())


def level_camera(y: float) -> tuple[str, str]:
    """Sets that put the grazing scene's level camera (its x, z and view) at height y."""
    return (f"camera.position=[0.0, {y!r}, 0.0]", f"camera.target=[707.1, {y!r}, -707.1]")


def landscape_params(cfg: SceneConfig) -> Any:
    """The landscape pass's noise parameters for ``cfg`` (its pass seed)."""
    ground = scene_services(cfg).ground
    assert ground is not None
    return ground.params


def twin_height(cfg: SceneConfig, params: Any, x: np.ndarray, z: np.ndarray,
                count: float) -> np.ndarray:
    """float64 twin of the GPU height (grid centre at the origin) with ``count`` octaves
    (the evaluation shader's twin: fbm2, turbulence2 or fbm2_damped, as the scene says)."""
    return tese.height(cfg.landscape, params, x, z, count)


# ---------------------------------------------------------------------------------------------
# 1. no cracks


def test_hole_detector_finds_a_hole_and_ignores_the_sky() -> None:
    bg = np.zeros((6, 4), dtype=bool)
    bg[:2] = True                       # sky above the terrain in every column
    bg[:, 3] = True                     # a column with no terrain at all: nothing below it
    assert holes_below_terrain(bg) == 0
    bg[4, 1] = True                     # one background pixel inside the terrain
    assert holes_below_terrain(bg) == 1


@pytest.mark.parametrize("lod_set", ["landscape.target_px=3.0", "landscape.target_px=7.3",
                                     "landscape.target_px=10.0", "landscape.target_px=23.7",
                                     "landscape.uniform_level=5"])
def test_no_cracks_in_the_grazing_scene(ctx, lod_set: str) -> None:
    """The grazing scene without its sky over pure magenta: zero background pixels below the
    terrain's top in any column, at whole and fractional levels (7.3, 23.7 make fractional
    edge levels everywhere) and at a uniform level. Tolerance 0: a crack is a crack. (Measured:
    0 holes at each; terrain in all 320 columns, its top at rows 18..89.)"""
    shot = render(ctx, scene(GRAZING, MAGENTA, lod_set, sky=False))
    bg = background(shot.hdr)
    assert (~bg).any(0).all()                     # terrain in every column
    assert bg[0].any()                            # and background above it
    assert holes_below_terrain(bg) == 0


@pytest.mark.parametrize("target", [1.0, 1.3, 1.8, 2.0])
def test_no_cracks_at_fine_levels(ctx, target) -> None:
    """Fine levels (up to 64 near the camera): before the pass split its draw on llvmpipe
    (Mesa 22.3.6) these gave 280 / 1495 / 3882 / 200 holes and, with culling off, a stray
    screen-filling triangle - the driver corrupts draws with too many tessellated vertices;
    with calls of <= 2^16 / (max_level + 1)^2 patches (noisefx.effects.landscape.landscape
    .draw_chunk) they give 0."""
    shot = render(ctx, scene(GRAZING, MAGENTA, f"landscape.target_px={target}", sky=False))
    assert holes_below_terrain(background(shot.hdr)) == 0


# ---------------------------------------------------------------------------------------------
# 2. culling


def test_camera_looking_up_draws_no_primitives(ctx) -> None:
    """From 500 m (the grazing terrain's height bound is +-140 m) looking straight up every
    patch box lies behind the near plane: all 16384 patches culled, 0 primitives."""
    cfg = scene(GRAZING, sky=False)
    up = CameraState((0.0, 500.0, 0.0), (0.0, 1000.0, 0.0), (0.0, 0.0, -1.0), 40.0, 0.1,
                     20000.0)
    with hosted(ctx, cfg, stats=True) as host:
        assert landscape_pass(host).height_hi < up.position[1]
        shot = shoot(host, up)
    assert shot.primitives == 0
    assert shot.counters["patches_culled"] == shot.counters["patches"] == 128 ** 2
    assert math.isnan(shot.counters["min_level"])     # no patch drawn, no level recorded


def test_culling_changes_nothing_on_screen(ctx) -> None:
    """Above the terrain looking down at ~30 degrees: culling on and off give bit-identical
    colour and depth (0 differing pixels); measured 13032 of 16384 patches culled, 13040 vs
    65520 primitives."""
    down = CameraState((100.0, 400.0, 200.0), (600.0, 100.0, -500.0), (0.0, 1.0, 0.0), 40.0,
                       0.1, 20000.0)
    on = render(ctx, scene(GRAZING, "landscape.culling=true", sky=False), down)
    off = render(ctx, scene(GRAZING, "landscape.culling=false", sky=False), down)
    assert np.array_equal(on.rgb, off.rgb)
    assert np.array_equal(on.depth, off.depth)
    assert on.counters["patches_culled"] > 0
    assert off.counters["patches_culled"] == 0
    assert on.primitives < off.primitives


# ---------------------------------------------------------------------------------------------
# 3. levels of detail


def test_primitives_fall_as_the_camera_rises(ctx) -> None:
    """Flight scene, target_px 3, pitched down 30 degrees, from just above the highest
    possible terrain (447 m) up: strictly fewer primitives at each height. Measured 73142,
    66442, 57862, 51240 at 450, 600, 900, 1200 m (max level 11.5 .. 5.1). Higher still, every
    edge clamps at level 1 and the count becomes 2 per patch in view, which grows again as the
    footprint widens (2400 m > 1200 m at target_px 10): the rule holds only above level 1."""
    cfg = scene(FLIGHT, "landscape.target_px=3.0", sky=False)
    cam = cfg.camera
    counts = []
    with hosted(ctx, cfg, stats=True) as host:
        assert landscape_pass(host).height_hi < 450.0
        for height in (450.0, 600.0, 900.0, 1200.0):
            shot = shoot(host, pitched((-1000.0, 2600.0), height, 30.0, cam.fov, cam.near,
                                       cam.far))
            assert shot.counters["max_level"] > 1.0
            counts.append(shot.primitives)
    assert all(a > b for a, b in itertools.pairwise(counts)), counts


@pytest.mark.parametrize("max_level", [64, 20])
def test_tessellation_level_is_clamped(ctx, max_level: int) -> None:
    """target_px = 0.01 asks for levels in the thousands: every drawn edge is clamped to
    min(max_level, GL_MAX_TESS_GEN_LEVEL) (64 on llvmpipe). A 4 x 4 patch grid keeps it cheap
    (measured 55566 primitives at 64)."""
    cfg = scene(GRAZING, "landscape.target_px=0.01", "landscape.extent=256.0",
                f"landscape.max_level={max_level}", sky=False)
    with hosted(ctx, cfg, stats=True) as host:
        raw = RawGL.of(ctx)
        gl_max = raw.integer(GL_MAX_TESS_GEN_LEVEL, 64) if raw is not None else 64
        limit = float(min(max_level, gl_max))
        assert landscape_pass(host).max_level == limit
        shot = shoot(host)
    assert shot.counters["max_level"] == limit
    assert shot.counters["min_level"] == limit      # every visible edge wants more
    assert np.isfinite(shot.hdr).all()


def _far_count(cfg: SceneConfig) -> tuple[float, float]:
    """(clamped, unclamped) octave count at the far plane, the scene's values and size."""
    s, cam = cfg.landscape, cfg.camera
    focal = focal_px(cam.fov, cfg.render.size[1])
    kw = dict(scale=s.noise.scale, focal=focal, octave_px=s.octave_px,
              lacunarity=s.lacunarity())
    clamped = float(octave_count(cam.far, lo=s.min_octaves, hi=s.octaves, **kw))
    free = float(octave_count(cam.far, lo=-math.inf, hi=math.inf, **kw))
    return clamped, free


@pytest.mark.parametrize("name", [FLIGHT, GRAZING])
def test_octave_count_formula_and_its_clamp(name: str) -> None:
    """octave_count with the scene's values: the count falls by one per doubling of the
    distance, and is clamped to [min_octaves, octaves]; beyond k / lac^(min_octaves - 1) it is
    exactly min_octaves."""
    cfg = load_scene(name)
    s, cam = cfg.landscape, cfg.camera
    focal = focal_px(cam.fov, cfg.render.size[1])
    kw = dict(scale=s.noise.scale, focal=focal, octave_px=s.octave_px,
              lacunarity=s.lacunarity(), lo=s.min_octaves, hi=s.octaves)
    k = octave_constant(s.noise.scale, focal, s.octave_px)
    d_min = k / s.lacunarity() ** (s.min_octaves - 1.0)       # where the formula hits min
    d_max = k / s.lacunarity() ** (s.octaves - 1.0)           # and where it hits octaves
    assert octave_count(0.5 * d_max, **kw) == s.octaves
    assert octave_count(d_min * 1.001, **kw) == s.min_octaves
    assert octave_count(1e9, **kw) == s.min_octaves
    mid = math.sqrt(d_min * d_max)
    assert octave_count(2.0 * mid, **kw) == pytest.approx(octave_count(mid, **kw) - 1.0)
    clamped, free = _far_count(cfg)
    assert clamped == min(max(free, s.min_octaves), s.octaves)


@pytest.mark.parametrize("name", [FLIGHT, GRAZING])
def test_octave_count_at_the_far_plane_is_min_octaves(name: str) -> None:
    """The bundled scenes set min_octaves = 5: the formula gives 4.94 (flight, 9 km) and 4.63
    (grazing, 20 km) at the far plane, so the clamp decides there."""
    cfg = load_scene(name)
    clamped, free = _far_count(cfg)
    assert free <= cfg.landscape.min_octaves        # it is the clamp that decides
    assert clamped == cfg.landscape.min_octaves


def test_octave_lod_keeps_near_terrain_and_thins_far_terrain(ctx) -> None:
    """Grazing scene, octave LOD on vs off. Within 30 m (all 12 octaves kept to ~60 m at
    320x180) measured 6 of 16855 pixels differ, by 1 level (triangles reaching past 60 m);
    tolerance <= 0.2 % of those pixels and <= 2 levels. 240 m .. 1 km: measured 85-90 % of the
    pixels differ, mean 1.9-2.1 levels; asserted > 50 % and mean > 1."""
    cfg_on = scene(GRAZING, "landscape.octave_lod=true", sky=False)
    with hosted(ctx, cfg_on, stats=True) as host:
        cam = host.camera_at(0.0)
        on = shoot(host)
        dist = on.distance(host, cam)
    off = render(ctx, scene(GRAZING, "landscape.octave_lod=false", sky=False))
    d = np.abs(on.rgb.astype(int) - off.rgb.astype(int)).max(-1)
    terrain = on.depth > 0
    near = terrain & (dist < 30.0)
    far = terrain & (dist > 240.0) & (dist < 1000.0)
    assert near.sum() > 10000 and far.sum() > 3000
    assert (d[near] > 0).mean() <= 0.002
    assert d[near].max() <= 2
    assert (d[far] > 0).mean() > 0.5
    assert d[far].mean() > 1.0


# ---------------------------------------------------------------------------------------------
# 4. no pop


def test_small_camera_step_changes_little(ctx) -> None:
    """Flight scene at t = 200/30 s: moving 0.5 m along the view vs the frame 1 s later.
    Measured rms 1.74 (max 89) vs 17.36 (max 126); 1 cm: rms 0.30; 10 um: 0 pixels differ
    (at t = 60/30 and 400/30: 0.59 / 1.59 vs 11.3 / 39.4, 10 um: <= 0.02 % pixels, 1 level).
    Asserted: 0.5 m < 0.2 x one second, 1 cm < 0.5 m, and a 10 um step at most 0.1 %
    pixels (a popping level or octave would flip whole triangles at any step). With the sky,
    as seen: over a flat background the silhouettes dominate every difference."""
    cfg = scene(FLIGHT)
    with hosted(ctx, cfg, stats=True) as host:
        cam = host.camera_at(200 / 30)
        p, t = np.asarray(cam.position), np.asarray(cam.target)
        fwd = (t - p) / np.linalg.norm(t - p)
        base = shoot(host, cam).rgb
        rms_half, _, _ = rgb_diff(base, shoot(host, moved(cam, 0.5 * fwd)).rgb)
        rms_cm, _, _ = rgb_diff(base, shoot(host, moved(cam, 0.01 * fwd)).rgb)
        _, _, frac_tiny = rgb_diff(base, shoot(host, moved(cam, 1e-5 * fwd)).rgb)
        rms_second, _, _ = rgb_diff(base, shoot(host, None, 230).rgb)
    assert rms_half < 0.2 * rms_second, (rms_half, rms_second)
    assert rms_cm < rms_half, (rms_cm, rms_half)
    assert frac_tiny <= 0.001


def test_one_frame_step_is_smaller_than_one_second(ctx) -> None:
    """Flight scene frames 60 -> 61 vs 60 -> 90 (the camera flies ~9 m per frame here).
    Measured rms 2.85 vs 11.33 (also 6.87 vs 17.36 at frame 200, 14.1 vs 39.4 at 400);
    asserted < 0.5 x."""
    with hosted(ctx, scene(FLIGHT), stats=True) as host:
        a, b, c = (shoot(host, None, i).rgb for i in (60, 61, 90))
    step, second = rgb_diff(a, b)[0], rgb_diff(a, c)[0]
    assert step < 0.5 * second, (step, second)


@pytest.mark.parametrize("name", [GRAZING, FLIGHT])
def test_grid_recentring_across_a_patch_boundary_is_invisible(ctx, name: str) -> None:
    """Camera x = 32 m -+ 1 mm: the grid centre jumps a whole 64 m patch, the terrain stays.
    Compared with 2 mm moves that stay on one side (31.997 -> 31.999, 32.001 -> 32.003).
    Measured rms across / same sides: grazing 0.10 / 0.11, 0.10 (max 5 / 15, 3); flight
    0.26 / 0.10, 0.47 (max 68 / 3, 133: silhouette pixels). Asserted rms < 0.6 and <= 2 x
    the larger same-side move + 0.05."""
    cfg = scene(name)
    patch = cfg.landscape.patch_size
    assert patch == 64.0
    half = 0.5 * patch
    below, above = half - 1e-3, half + 1e-3
    assert grid_centre([below, 0.0], patch)[0] == 0.0
    assert grid_centre([above, 0.0], patch)[0] == patch
    with hosted(ctx, cfg, stats=True) as host:
        cam = host.camera_at(0.0)
        x0 = cam.position[0]
        a, b, c, d = (shoot(host, moved(cam, (x - x0, 0.0, 0.0))).rgb
                      for x in (below, above, above + 2e-3, below - 2e-3))
    across = rgb_diff(a, b)[0]
    same = max(rgb_diff(b, c)[0], rgb_diff(d, a)[0])
    assert across < 0.6, across
    assert across <= 2.0 * same + 0.05, (across, same)


# ---------------------------------------------------------------------------------------------
# 5. stiff and extreme


# A camera below the ground and 10 km up, target_px 0.01 and 1e4, 0 and 16 octaves: the
# landscape's extreme cases, declared in noisefx.effects.landscape.studies.extremes (measured
# against the float64 twins: studies/twin_check.py, twin/tese.py) and run by
# tests/test_extremes.py.


def test_min_octaves_above_octaves_is_rejected() -> None:
    with pytest.raises(SceneError, match="min_octaves"):
        scene(GRAZING, "landscape.octaves=0.0", sky=False)       # min_octaves stays 5


def test_flat_plane_depth_and_colour(ctx) -> None:
    """All weights zero: a plane at y = 0 under the level camera 3 m up (lowered from the
    scene's 3 m above its fBm). Its view distance per row is 3 / (-ndc_y tan(fov / 2)); the
    depth buffer agrees within 1e-4 relative (measured
    1.7e-5 on the row next to the horizon at 1.5 km, <= 1.4e-6 from 70 m in). Above the
    horizon nothing is drawn. Each row within 100 m is one colour across (measured range <= 1
    level per channel; fog uses the Euclidean distance, which varies along a row)."""
    cfg = scene(GRAZING, "landscape.noise.weights=[0.0]", *level_camera(3.0), sky=False)
    with hosted(ctx, cfg, stats=True) as host:
        cam = host.camera_at(0.0)
        shot = shoot(host, cam)
        dist = shot.distance(host, cam)
    h = SIZE[1]
    ndc_y = 1.0 - 2.0 * (np.arange(h) + 0.5) / h
    ground = ndc_y < 0.0
    assert cam.position[1] == 3.0 and cam.target[1] == 3.0
    assert (shot.depth[~ground] == 0.0).all()
    assert (shot.depth[ground] > 0.0).all()
    predicted = 3.0 / (-ndc_y[ground] * math.tan(math.radians(cam.fov) / 2.0))
    rel = np.abs(dist[ground] / predicted[:, None] - 1.0)
    assert rel.max() < 1e-4, rel.max()
    near_rows = np.where(ground)[0][predicted < 100.0]
    assert len(near_rows) > 50
    spread = np.ptp(shot.rgb[near_rows].astype(int), axis=1)    # per row and channel
    assert spread.max() <= 2, spread.max()


# ---------------------------------------------------------------------------------------------
# 6. far origin


# Far origins 1.39e7 m (whole patches: bit-identical) and 1.0e7 m (off the patch grid): the
# extreme cases of noisefx.effects.landscape.studies.extremes.


def test_raw_float32_coordinates_fail_far_out() -> None:
    """The float64 twin shows what the split avoids: at 16 * 289 (1, -1) lattice units the
    periodic hash gives the same heights (measured 1.7e-9 m), but float32 absolute coordinates
    (what the GPU would see without the split) are off by up to 0.89 m (rms 0.29 m) with the
    grazing scene's 70 m height scale: the fine octaves land on the wrong lattice points."""
    rng = np.random.default_rng(3)
    local = rng.uniform(-50.0, 50.0, (200, 2)) / 3000.0
    shift = 16 * (period_vectors("simplex", 2, 2)[0] - period_vectors("simplex", 2, 2)[1])
    kw = dict(seed=12345, hash=2, lacunarity=2.0,
              weights=[1.0, 0.5, 0.25, 0.13, 0.06, 0.03, 0.015, 0.008, 0.004, 0.002, 0.001,
                       0.0005])

    def exact(p: np.ndarray, f: float) -> np.ndarray:
        return p * f

    near = ref_fractal.octave_sum(local, ref_fractal.simplex2, octave_point=exact, **kw)
    far64 = ref_fractal.octave_sum(local + shift, ref_fractal.simplex2, octave_point=exact,
                                   **kw)
    far32 = ref_fractal.octave_sum((local + shift).astype(np.float32).astype(np.float64),
                                   ref_fractal.simplex2, **kw)
    assert 70.0 * np.abs(far64 - near).max() < 1e-6
    assert 70.0 * np.abs(far32 - near).max() > 0.1


# ---------------------------------------------------------------------------------------------
# 7. what gets built


def test_sky_only_scene_builds_nothing_of_the_landscape(ctx) -> None:
    cfg = apply_sets(load_scene("sky"), ["render.size=[64, 36]"])
    assert cfg.landscape is None
    with hosted(ctx, cfg) as host:
        host.frame(0)
        built = host.built()
        assert "landscape" not in host.pass_names()
        assert [b for b in built if b.owner == "landscape"] == []
        assert [b for b in built if "landscape" in b.name] == []
        assert not any("landscape" in b.name for b in built if b.kind == "program")


# ---------------------------------------------------------------------------------------------
# 8. depth precision


@pytest.mark.parametrize("function", ["fbm2", "fbm2_damped"])
def test_grazing_depth_rises_up_each_column_and_matches_the_twin(ctx, function) -> None:
    """The grazing scene (with its sky: it writes no depth). Reversed-Z float depth -> view
    distance is finite; up each column the terrain's distance never decreases (a height field
    under a level camera; measured: no decrease at all, asserted within 1e-6 relative); at
    near-ground pixels a float64 ray cast through the twin height field (12 octaves: kept to
    ~60 m) agrees within 2 % (measured -1.29 %, +0.05 %, +1.12 % at 13.4, 15.5, 23.9 m with
    the default target_px 6).

    Why 0.30 % at target_px 10 became 1.3 % at 6 (measured on llvmpipe, 320x180): it is not
    depth precision but the mesh. A vertex is never closer than patch_size / max_level =
    64 m / 64 = 1 m to the next, and the near patches reach that level from target_px 8 on
    (largest level 51.4 at 10, 64 at 8 and below), while the field's finest octaves have
    wavelengths 1.46 m and 2.9 m (3.5 and 7 cm high): the piecewise-linear surface cannot
    follow them and lies a few cm off the twin. Its height above the twin at every terrain
    pixel of the bottom 40 rows nearer than 40 m, median |dh| (p95): target 16 2.88 cm
    (8.2), 12 1.90 (6.1), 10 1.74 (5.1), 8 1.37 (4.7), 6 to 3 1.39 (4.6) - falling with
    finer tessellation down to that floor, the same image from 6 px on. A single pixel
    samples that error, whose sign depends on where the vertices slide to: the bottom-centre
    pixel was -2.14, -1.27, +0.30, -0.60, -1.29 % at 16, 12, 10, 8, 6 px (10 was a lucky
    sample; the ray meets the ground at ~13 degrees, so 1.3 % along it is ~4 cm of height).
    Controls at target_px 6: 16 m patches (0.25 m segments) give -0.02, -0.01, +0.05 % and
    median |dh| 0.21 cm; 9 octaves (finest wavelength 5.9 m) give 0.00, +0.03, +0.10 % and
    0.17 cm. So the 2 % bound is the 1 m vertex floor against 1.5-3 m octaves, not a
    regression of the finer tessellation. (Those figures are from the scene's view before the
    octaves' shifts moved its camera.) The derivative-damped fBm (fbm2_damped) through
    the same pipeline: its shaders' height is its twin's too."""
    cfg = scene(GRAZING, f"landscape.noise.function={function}")
    if function != "fbm2":      # the eye 3 m above this ground at the origin, as the scene's
        h0 = float(twin_height(cfg, landscape_params(cfg), np.zeros(1), np.zeros(1),
                               cfg.landscape.octaves)[0])
        cfg = scene(GRAZING, f"landscape.noise.function={function}", *level_camera(h0 + 3.0))
    with hosted(ctx, cfg, stats=True) as host:
        cam = host.camera_at(0.0)
        shot = shoot(host, cam)
        dist = shot.distance(host, cam)
        params = landscape_pass(host).params
        rays, fwd = image_rays(host, cam)
    assert np.isfinite(dist).all()
    terrain = shot.depth > 0.0
    for col in range(SIZE[0]):
        rows = np.where(terrain[:, col])[0][::-1]            # bottom up
        seq = dist[rows, col]
        assert (seq[1:] >= seq[:-1] * (1.0 - 1e-6)).all(), col
    w, h = SIZE
    s = cfg.landscape
    k = octave_constant(s.noise.scale, focal_px(cam.fov, h), s.octave_px)
    full_to = k / s.lacunarity() ** (s.octaves - 1.0)       # all octaves nearer than this
    eye = np.asarray(cam.position)
    for row, col in ((h - 1, w // 2), (h - 10, w // 2), (h - 30, w // 2)):
        ray = rays[row, col] / (rays[row, col] @ fwd)          # unit view depth per t
        ts = np.linspace(0.1, 60.0, 1200)                     # view depth along the ray
        pts = eye + ts[:, None] * ray
        above = pts[:, 1] > twin_height(cfg, params, pts[:, 0], pts[:, 2], s.octaves)
        first = int(np.argmin(above))
        assert first > 0 and not above[first]
        lo_t, hi_t = ts[first - 1], ts[first]
        for _ in range(30):
            mid = 0.5 * (lo_t + hi_t)
            q = eye + mid * ray
            if q[1] > twin_height(cfg, params, q[:1], q[2:], s.octaves)[0]:
                lo_t = mid
            else:
                hi_t = mid
        predicted = 0.5 * (lo_t + hi_t)
        assert np.linalg.norm(predicted * ray) < full_to
        assert dist[row, col] == pytest.approx(predicted, rel=0.02), (row, col)
