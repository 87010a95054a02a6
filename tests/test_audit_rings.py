"""The rings' tessellation against float64 twins of the control shader and of the tessellator,
for the cases an audit found unguarded (issue 26, part 10): the level where the patch size
changes read at the top of the height bound instead of at its middle (the coarse edge's size
on screen), and ``fractional_even_spacing`` replaced by ``equal_spacing`` (seen only by the
showcase_far golden).

- :func:`ring_levels`: every edge's level as ``glsl/landscape/landscape.tesc`` sets it - the
  twin's corner heights (:func:`noisefx.effects.landscape.twin.tese.lod_heights`) through the
  edge metric, and at a size change ``rings_level``: the coarse edge's end points at the
  height bound's middle, k = clamp(2 ceil(x / 4), 2, k_max) segments per fine edge, 2k coarse;
- :func:`triangles`: what the tessellator makes of a quad patch with fractional_even spacing
  (OpenGL 4.6 section 11.2.2: each level clamped to [2, 64] and rounded up to an even
  integer n; the inner rectangle's 2 (nu - 2)(nv - 2) triangles, and between each outer edge
  of m segments and the inner rectangle's side of n - 2, m + n - 2 more).

Culling is off so every patch is drawn and counted. Measured on llvmpipe: the counters' largest
and smallest level and the primitives generated equal the twins exactly in every view here.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from noisefx.effects.landscape.grid import EDGE_FINE, ring_centres, ring_patches_of
from noisefx.effects.landscape.studies.twin_check import landscape_pass, shoot
from noisefx.effects.landscape.twin import tese
from noisefx.effects.landscape.twin.common import edge_level
from noisefx.passes.camera import CameraState
from tests.frames import hosted
from tests.test_audit_culling import landscape_only
from tests.test_landscape import GRAZING, pitched, scene

SMALL = (160, 90)
FINE_RINGS = ('landscape.layout="rings"', "landscape.ring_patches=8", "landscape.patch_size=16.0",
              "landscape.culling=false", "landscape.target_px=4.0")


def _patches(host: Any, cam: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The rings' patches (x0, z0, span, flags in cells), their rings' origin (world metres)
    and the grid offset the shaders get (origin - camera, float32) for a camera at ``cam``."""
    s = host.config.landscape
    centres = ring_centres(cam[[0, 2]], s.patch_size, s.rings)
    patches = ring_patches_of(centres, s.ring_patches, centres[-1], cam[[0, 2]] / s.patch_size)
    origin = centres[-1].astype(np.float64) * s.patch_size
    return patches, origin, (origin - cam[[0, 2]]).astype(np.float32).astype(np.float64)


def _size_change_level(host: Any, patches: np.ndarray, e: int, flag: np.ndarray,
                       offset: np.ndarray, y: float, focal: float) -> np.ndarray:
    """``rings_level`` for edge ``e`` of every patch (flag != 0 where it is a size change)."""
    s, ml = host.config.landscape, landscape_pass(host).max_level
    x0, z0, span = patches[:, 0], patches[:, 1], patches[:, 2]
    length = np.where(flag == EDGE_FINE, 2 * span, span)
    start = z0 if e in (0, 2) else x0
    start = np.where(flag == EDGE_FINE, start & ~(length - 1), start)
    line = (x0, z0, x0 + span, z0 + span)[e]
    ends = []
    for along in (start, start + length):
        cell = np.column_stack([along, line] if e in (1, 3) else [line, along])
        rel = cell * s.patch_size + offset
        ends.append(np.column_stack([rel[:, 0], np.full(len(rel), y), rel[:, 1]]))
    x = edge_level(ends[0], ends[1], focal, s.target_px, ml)
    k = np.clip(2.0 * np.ceil(x / 4.0), 2.0, max(2.0, 2.0 * math.floor(ml / 4.0)))
    return np.where(flag == EDGE_FINE, k, 2.0 * k)


def ring_levels(host: Any, camera: CameraState, at: str = "middle"
                ) -> tuple[np.ndarray, np.ndarray]:
    """(levels (P, 4) in gl_TessLevelOuter order, True where the edge is a size change);
    ``at="top"``: the size changes' levels read at the top of the height bound instead (the
    rule the tests must tell apart)."""
    s, lp = host.config.landscape, landscape_pass(host)
    frame = host.inputs(0, 0.0, camera)
    cam, focal = frame.camera_position, frame.focal_px
    mid = 0.5 * (lp.height_lo + lp.height_hi)
    patches, origin, offset = _patches(host, cam)
    x0, z0, span, flags = (patches[:, k] for k in range(4))
    cells = [(x0, z0), (x0 + span, z0), (x0, z0 + span), (x0 + span, z0 + span)]
    local = np.stack([np.column_stack(c) for c in cells], axis=1) * s.patch_size
    h = tese.lod_heights(s, lp.params, local.reshape(-1, 2) + origin, cam, mid,
                         focal).reshape(-1, 4)
    rel = np.concatenate([local[..., :1] + offset[0], (h - cam[1])[..., None],
                          local[..., 1:] + offset[1]], axis=-1)
    levels = np.stack([edge_level(rel[:, a], rel[:, b], focal, s.target_px, lp.max_level)
                       for a, b in ((0, 2), (0, 1), (1, 3), (2, 3))], axis=1)
    change = np.zeros(levels.shape, dtype=bool)
    for e in range(4):
        flag = (flags >> (2 * e)) & 3
        change[:, e] = flag != 0
        y = (lp.height_hi if at == "top" else mid) - cam[1]
        level = _size_change_level(host, patches, e, flag, offset, y, focal)
        levels[:, e] = np.where(change[:, e], level, levels[:, e])
    return levels, change


def triangles(levels: np.ndarray) -> int:
    """Triangles the tessellator makes of quad patches with these outer levels (P, 4), inner
    levels the larger of the opposite pairs (as the control shader sets them), with
    fractional_even spacing (see the module)."""
    def even(level: np.ndarray) -> np.ndarray:
        return 2.0 * np.ceil(np.clip(level, 2.0, 64.0) / 2.0 - 1e-9)

    nu = even(np.maximum(levels[:, 1], levels[:, 3]))
    nv = even(np.maximum(levels[:, 0], levels[:, 2]))
    per_patch = 2 * (nu - 2) * (nv - 2) + even(levels).sum(axis=1) + 2 * (nu - 2) + 2 * (nv - 2)
    return int(per_patch.sum())


GRAZING_VIEWS = {
    "the_scene's_own": None,                                          # 3 m up, level
    "just_under_the_bound's_top": pitched((5.0, -3.0), 139.0, 60.0, 40.0, 0.1, 20000.0),
    "under_the_top_at_30_degrees": pitched((5.0, -3.0), 130.0, 30.0, 40.0, 0.1, 20000.0),
}


# guards: the rings' level at a size change read at the top of the height bound
@pytest.mark.parametrize("view", sorted(GRAZING_VIEWS))
def test_the_levels_at_size_changes_are_the_coarse_edges_size_on_screen(
        ctx: Any, view: str) -> None:
    """The grazing scene on rings of 8 patches of 16 m: the largest and smallest level the
    control shader sets equal the twin's, and in each view the twin read at the top of the
    bound gives another largest or smallest (so the view tells the rules apart). Measured:
    equal to 1e-6; with the shader reading them at the top of the bound, from 3 m up the
    smallest level was 4.0, not 5.8, and from under the bound's top (139 m) the largest 20,
    not 16."""
    cfg = scene(GRAZING, *FINE_RINGS, sky=False, size=SMALL)
    with hosted(ctx, cfg, stats=True) as host:
        cam = GRAZING_VIEWS[view] or host.camera_at(0.0)
        counters = shoot(host, cam).counters
        levels, _ = ring_levels(host, cam)
        other, _ = ring_levels(host, cam, at="top")
    assert (levels.max(), levels.min()) != (other.max(), other.min())
    assert counters["max_level"] == pytest.approx(levels.max(), abs=1.5e-3)
    assert counters["min_level"] == pytest.approx(levels.min(), abs=1.5e-3)


# guards: the rings' level at a size change read at the top of the height bound;
# fractional_even_spacing -> equal_spacing in landscape.tese
@pytest.mark.parametrize("frame", [0, 180])
def test_showcase_far_rings_make_the_tessellators_triangles(ctx: Any, frame: int) -> None:
    """showcase_far's landscape (7 rings of 16 patches of 64 m) at two points of its camera
    path: the primitives generated are the triangles the twin's levels give with
    fractional_even spacing, exactly. Measured: 53,338 and 46,160 (the size-change levels
    read at the top of the bound: 52,414 and 46,864)."""
    cfg = landscape_only("showcase_far", "landscape.culling=false")
    with hosted(ctx, cfg, stats=True) as host:
        cam = host.camera_at(frame / cfg.render.fps)
        shot = shoot(host, cam)
        levels, _ = ring_levels(host, cam)
        other, _ = ring_levels(host, cam, at="top")
    assert shot.counters["patches"] == 16 * 16 + 6 * (16 * 16 - 8 * 8)
    assert triangles(other) != triangles(levels)         # the view tells the rules apart
    assert shot.primitives == triangles(levels)


# guards: fractional_even_spacing -> equal_spacing in landscape.tese
def test_odd_and_the_next_even_level_make_the_same_triangles(ctx: Any) -> None:
    """With fractional_even spacing a level is rounded up to the next even number of segments:
    every edge at the clamp (target_px 0.01), max_level 5 and 6 give the same number of
    triangles, as do 9 and 10 (k_max, and so the size changes' levels, are the same too);
    equal spacing would cut 5 and 6 (9 and 10) segments. Measured: 24,384 (5 and 6) and
    69,056 (9 and 10)."""
    counts = {}
    for top in (5, 6, 9, 10):
        cfg = scene(GRAZING, *FINE_RINGS, "landscape.target_px=0.01",
                    f"landscape.max_level={top}", sky=False, size=SMALL)
        with hosted(ctx, cfg, stats=True) as host:
            shot = shoot(host)
        assert shot.counters["max_level"] == top
        counts[top] = shot.primitives
    assert counts[5] == counts[6] and counts[9] == counts[10] and counts[6] < counts[10]
