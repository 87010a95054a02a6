"""The sweep's screen-space geometric error (noisefx.effects.landscape.studies.error), checked on a
flat plane where the answer is known in closed form: with a level camera, a vertical segment
of height h at view depth z projects to exactly h * focal_px / z pixels."""

from __future__ import annotations

import numpy as np

from noisefx.effects.landscape.studies import error as le
from noisefx.effects.landscape.twin.common import focal_px
from tests.frames import hosted
from tests.test_landscape import GRAZING, level_camera, scene

FLAT = ("landscape.noise.weights=[0.0]", "landscape.octaves=1.0", "landscape.min_octaves=0.0",
        *level_camera(3.0))     # the plane 3 m below the scene's level camera


def _flat_view(ctx):
    cfg = scene(GRAZING, *FLAT, sky=False, size=(160, 90))
    with hosted(ctx, cfg) as host:
        host.frame(0)
        t = host.clock.time(0)
        state = host.camera_at(t)
        inputs = host.inputs(0, t, state)
        view = le.ViewInfo(host.size, inputs.camera_position, inputs.view_relative,
                           inputs.projection, state.near, state.far, host.depth)
        return cfg, host.targets.read_depth(), view, state


def test_flat_plane_against_itself_has_no_error(ctx) -> None:
    cfg, depth, view, _ = _flat_view(ctx)
    err = le.geometric_error(depth, depth, view, cfg.landscape, seed=0)
    assert err["pixels"] > 1000 and err["coverage_px"] == 0
    assert err["max_px"] < 1e-3         # float32 depth on a plane 3 m below: ~1e-5 px


def test_vertical_offset_projects_as_focal_over_depth(ctx, monkeypatch) -> None:
    cfg, depth, view, state = _flat_view(ctx)
    monkeypatch.setattr(le, "true_heights", lambda xz, s, seed: np.full(len(xz), 1.0))
    err = le.geometric_error(depth, depth, view, cfg.landscape, seed=0)
    mask = le.terrain_mask(depth, view.depth)
    z = view.depth.distance(depth[mask], view.near, view.far)       # view depth
    expected = focal_px(state.fov, view.size[1]) * 1.0 / z
    assert abs(err["max_px"] - expected.max()) < 1e-3 * expected.max()
    assert abs(err["p95_px"] - np.percentile(expected, 95)) < 1e-3 * expected.max()


def test_coverage_difference_counts_the_columns_shift(ctx) -> None:
    cfg, depth, view, _ = _flat_view(ctx)
    moved = depth.copy()
    rows = np.nonzero(le.terrain_mask(depth, view.depth).any(axis=1))[0]
    moved[rows[0]:rows[0] + 3, :] = np.float32(view.depth.clear)    # the horizon drops 3 rows
    err = le.geometric_error(moved, depth, view, cfg.landscape, seed=0)
    assert err["coverage_px"] == 3 * view.size[0]
    assert err["max_px"] == 3.0


def test_image_rmse() -> None:
    a = np.zeros((2, 2, 3), np.uint8)
    b = np.full((2, 2, 3), 4, np.uint8)
    assert le.image_rmse(a, b) == 4.0 and le.image_rmse(a, a) == 0.0
