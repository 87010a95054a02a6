"""The landscape's frustum culling against its height bound, from the views an audit found
untested (issue 26, part 10: "culling on = off" was checked only from 400 m looking 30 degrees
down, and a bound halved - in Python or in the control shader - passed every test):

- from low cameras looking up across the ridges of the grazing scene and of showcase_far's
  rings, culling on and off give the same pixels and depth;
- the number of patches culled is the float64 twin's of the control shader's test (the
  patch's xz box and the documented height bound against the six planes), from views where
  the bound decides; and the bound holds the height field, which reaches past half of it.

Renders are 160x90 without the sky on llvmpipe; the measured values are in the docstrings.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from noisefx.effects.landscape.grid import grid_centre, patch_points
from noisefx.effects.landscape.studies.twin_check import landscape_pass, shoot
from noisefx.effects.landscape.twin import tese
from noisefx.effects.landscape.twin.common import height_bounds
from noisefx.passes.camera import CameraState
from noisefx.scene.loader import load_scene, parse_document
from noisefx.scene.overrides import apply_sets
from noisefx.schema.fields import plain_document
from tests.frames import hosted
from tests.test_landscape import GRAZING, render, scene

SMALL = (160, 90)


def looking_at(peak: tuple[float, float], back: float, height: float, pitch_deg: float
               ) -> CameraState:
    """A camera ``back`` metres along +x from ``peak`` (xz) at ``height``, looking towards
    it ``pitch_deg`` above level (fov 40, near 0.1 m, far 20 km)."""
    up = back * math.tan(math.radians(pitch_deg))
    return CameraState((peak[0] + back, height, peak[1]), (peak[0], height + up, peak[1]),
                       (0.0, 1.0, 0.0), 40.0, 0.1, 20000.0)


# views of the grazing scene's ridges (peaks of 93-97 m; its bound is +-140 m): low cameras
# looking up at 25 degrees, where the frustum's lower plane climbs through the terrain
RIDGES = {
    "ridge_300m_up25": looking_at((-652.2, -110.4), 300.0, 37.0, 25.0),
    "ridge_800m_up25": looking_at((-973.2, -150.5), 800.0, 39.0, 25.0),
}
TWIN_VIEWS_MORE = {
    "ridge_300m_up25_high": looking_at((-973.2, -150.5), 300.0, 68.0, 25.0),
    "peak_300m_up25": looking_at((-812.7, -1956.5), 300.0, 48.0, 25.0),
}


# guards: the culling height bound x 0.5 (Python or the control shader)
@pytest.mark.parametrize("view", sorted(RIDGES))
def test_culling_changes_nothing_looking_up_across_ridges(ctx: Any, view: str) -> None:
    """Low cameras looking up at the ridges: culling on and off give bit-identical colour and
    depth, and culling drops patches. Measured: 0 px differ, 16,135 and 16,141 of 16,384
    patches culled (the bound halved in the control shader: 90 and 37 px differ)."""
    cam = RIDGES[view]
    on = render(ctx, scene(GRAZING, "landscape.culling=true", sky=False, size=SMALL), cam)
    off = render(ctx, scene(GRAZING, "landscape.culling=false", sky=False, size=SMALL), cam)
    assert on.counters["patches_culled"] > 16000
    assert np.array_equal(on.depth, off.depth)
    assert np.array_equal(on.rgb, off.rgb)


def culled_twin(host: Any, camera: CameraState) -> int:
    """The control shader's frustum test in float64 for the grid layout: a patch is culled
    when all 8 corners of its box (its corners' xz extent, the documented height bound from
    :func:`height_bounds` x height_scale, camera-relative) lie outside one plane (left, right,
    below, above, w < near, w > far)."""
    s = host.config.landscape
    lo_u, hi_u = height_bounds(landscape_pass(host).params.weights, s.octaves, s.absolute)
    frame = host.inputs(0, 0.0, camera)
    cam = frame.camera_position
    corners, quads = patch_points(s.patches, s.patch_size)
    offset = grid_centre(cam[[0, 2]], s.patch_size) - cam[[0, 2]]
    xz = corners.astype(np.float64)[quads.reshape(-1, 4)] + offset          # (P, 4, 2)
    lo, hi = xz.min(axis=1), xz.max(axis=1)
    ys = (s.height_scale * lo_u - cam[1], s.height_scale * hi_u - cam[1])
    box = np.stack([np.column_stack([(hi if k & 1 else lo)[:, 0],
                                     np.full(len(lo), ys[(k >> 1) & 1]),
                                     (hi if k & 4 else lo)[:, 1], np.ones(len(lo))])
                    for k in range(8)], axis=1)                               # (P, 8, 4)
    c = box @ np.asarray(frame.view_projection_relative, dtype=np.float64)   # row vectors
    x, y, w = c[..., 0], c[..., 1], c[..., 3]
    outside = [x < -w, x > w, y < -w, y > w, w < camera.near, w > camera.far]
    return int(np.any([o.all(axis=1) for o in outside], axis=0).sum())


TWIN_VIEWS = {
    **RIDGES,
    **TWIN_VIEWS_MORE,
    "below_the_bound_looking_up": CameraState((300.0, -100.0, 100.0), (300.0, 200.0, -700.0),
                                              (0.0, 1.0, 0.0), 40.0, 0.1, 20000.0),
    "just_over_the_bound_looking_down": CameraState((40.0, 150.0, 0.0), (60.0, 0.0, -40.0),
                                                    (0.0, 1.0, 0.0), 40.0, 0.1, 20000.0),
    "the_scene's_own": None,
}


# guards: the culling height bound x 0.5 (Python or the control shader)
def test_the_culled_count_is_the_frustum_twin_and_the_bound_holds_the_field(ctx: Any) -> None:
    """Seven views of the grazing scene: the patches the control shader culls are, within
    2 of 16,384 (float32 against float64 at a plane), those its float64 twin culls with the
    documented bound; and the pass's bound is that bound, holds the height field sampled on
    a 20 m lattice over 4 km x 4 km and is needed whole (the field passes 70 % of it on
    both sides). Measured: the counts equal in every view; the field -105..121 m, the bound
    +-140 m."""
    cfg = scene(GRAZING, sky=False, size=SMALL)
    s = cfg.landscape
    with hosted(ctx, cfg, stats=True) as host:
        lp = landscape_pass(host)
        lo_u, hi_u = height_bounds(lp.params.weights, s.octaves, s.absolute)
        assert (lp.height_lo, lp.height_hi) == (s.height_scale * lo_u, s.height_scale * hi_u)
        for name, cam in TWIN_VIEWS.items():
            cam = cam or host.camera_at(0.0)
            got = shoot(host, cam).counters["patches_culled"]
            want = culled_twin(host, cam)
            assert abs(got - want) <= 2, (name, got, want)
    xs = np.arange(-2000.0, 2000.0, 20.0)
    x, z = np.meshgrid(xs, xs)
    field = tese.height(s, lp.params, x.ravel(), z.ravel(), float(s.octaves))
    assert lp.height_lo <= field.min() and field.max() <= lp.height_hi
    assert field.max() > 0.7 * lp.height_hi and field.min() < 0.7 * lp.height_lo


def landscape_only(name: str, *sets: str) -> Any:
    """Bundled scene ``name`` with only its landscape (no sky, fire, particles, occluders)."""
    base = load_scene(name)
    raw = {k: v for k, v in plain_document(base.raw).items()
           if k in ("render", "camera", "light", "landscape")}
    return apply_sets(parse_document(raw, base.source),
                      [f"render.size=[{SMALL[0]}, {SMALL[1]}]", *sets])


# views of showcase_far's rings (peaks of 275-395 m; its bound is +-447 m) from low in the
# valleys, 1.5 km back, looking up at 28 degrees
FAR_RIDGES = {
    "peak_395m": looking_at((3919.6, -1628.1), 1500.0, 138.0, 28.0),
    "peak_275m": looking_at((-1507.5, -2914.6), 1500.0, 96.0, 28.0),
}


# guards: the culling height bound x 0.5 (Python or the control shader), on the rings
@pytest.mark.parametrize("view", sorted(FAR_RIDGES))
def test_culling_changes_nothing_on_the_showcase_far_rings(ctx: Any, view: str) -> None:
    """showcase_far's rings (7 rings of 16 patches), the landscape alone, seen from a valley
    across a ridge: culling on and off give bit-identical colour and depth. Measured: 0 px
    differ, ~1,300 of 1,408 patches culled (the top of the bound halved in the control
    shader: 37 and 15 px differ)."""
    shots = []
    for culling in ("true", "false"):
        cfg = landscape_only("showcase_far", f"landscape.culling={culling}")
        shots.append(render(ctx, cfg, FAR_RIDGES[view]))
    on, off = shots
    assert on.counters["patches_culled"] > 1000 and off.counters["patches_culled"] == 0
    assert np.array_equal(on.depth, off.depth)
    assert np.array_equal(on.rgb, off.rgb)
