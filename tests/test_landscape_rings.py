"""The rings (``landscape.layout = "rings"``): the layout covers its square once, every size
change pairs one coarse edge with two fine ones, no crack where the size changes (over a pure
background, at several target sizes, grazing and from above), and the image stays as close
to the grid's as the grid is to itself under a small change of target size.

Renders are 320x180 on llvmpipe; the measured values are in the docstrings."""

from __future__ import annotations

import numpy as np
import pytest

from noisefx.effects.landscape.grid import (
    EDGE_COARSE,
    EDGE_FINE,
    ring_centres,
    ring_levels,
    ring_patches_of,
)
from noisefx.schema.kinds import SceneError
from tests.test_landscape import (
    GRAZING,
    MAGENTA,
    background,
    holes_below_terrain,
    pitched,
    render,
    rgb_diff,
    scene,
)

RINGS = 'landscape.layout="rings"'
GRID = 'landscape.layout="grid"'


def _layout(camera_xz, n: int = 8, levels: int = 4) -> np.ndarray:
    centres = ring_centres(np.asarray(camera_xz, dtype=np.float64), 1.0, levels)
    return ring_patches_of(centres, n, centres[-1], np.asarray(camera_xz) / 1.0)


@pytest.mark.parametrize("camera", [(0.0, 0.0), (3.7, -9.1), (-1000.4, 77.7), (12345.6, 3.2)])
def test_rings_cover_their_square_exactly_once(camera) -> None:
    """Every finest cell of the outermost square is in exactly one patch."""
    n, levels = 8, 4
    p = _layout(camera, n, levels)
    side = n * 2 ** (levels - 1)
    lo = p[:, :2].min(axis=0)
    count = np.zeros((side, side), dtype=int)
    for x0, z0, span, _ in p:
        count[x0 - lo[0]:x0 - lo[0] + span, z0 - lo[1]:z0 - lo[1] + span] += 1
    assert (count == 1).all()
    assert len(p) == n * n + (levels - 1) * (n * n - (n // 2) ** 2)


def _edges(p: np.ndarray, flag: int) -> list[tuple]:
    out = []
    for x0, z0, s, f in p:
        for e, edge in enumerate([("x", x0, z0, z0 + s), ("z", z0, x0, x0 + s),
                                  ("x", x0 + s, z0, z0 + s), ("z", z0 + s, x0, x0 + s)]):
            if (f >> (2 * e)) & 3 == flag:
                out.append(tuple(int(v) if not isinstance(v, str) else v for v in edge))
    return out


@pytest.mark.parametrize("camera", [(0.0, 0.0), (3.7, -9.1), (-1000.4, 77.7)])
def test_every_size_change_is_one_coarse_edge_on_two_fine_ones(camera) -> None:
    """Flags: each coarse edge has its two halves flagged fine on the other side, and every
    edge where two patch sizes meet is flagged (found from the cells, not the flags)."""
    p = _layout(camera)
    fine, coarse = set(_edges(p, EDGE_FINE)), _edges(p, EDGE_COARSE)
    assert len(fine) == 2 * len(coarse) > 0
    for axis, line, a, b in coarse:
        m = (a + b) // 2
        assert (axis, line, a, m) in fine and (axis, line, m, b) in fine
    # every fine cell border touching a bigger patch is a flagged fine edge
    span_of = {}
    for x0, z0, s, _ in p:
        for i in range(x0, x0 + s):
            for j in range(z0, z0 + s):
                span_of[(i, j)] = s
    flagged = {(axis, line, a, b) for axis, line, a, b in fine}
    for x0, z0, s, _ in p:
        for dx, dz, edge in ((-1, 0, ("x", x0, z0, z0 + s)), (s, 0, ("x", x0 + s, z0, z0 + s)),
                             (0, -1, ("z", z0, x0, x0 + s)), (0, s, ("z", z0 + s, x0, x0 + s))):
            other = span_of.get((x0 + dx, z0 + dz))
            if other is not None and other > s:
                assert tuple(int(v) if not isinstance(v, str) else v for v in edge) in flagged


def test_ring_count_reaches_the_extent() -> None:
    assert ring_levels(1024.0, 16, 64.0) == 1
    assert ring_levels(1025.0, 16, 64.0) == 2
    assert ring_levels(60000.0, 16, 64.0) == 7          # 1024 m x 2^6 = 65.5 km


@pytest.mark.parametrize("sets, key", [
    (["landscape.ring_patches=10"], "ring_patches"),
    (["landscape.uniform_level=4"], "uniform_level"),
    (["landscape.extent=1e7", "landscape.patch_size=1.0"], "extent"),
])
def test_bad_ring_settings_are_one_line_errors(sets, key) -> None:
    with pytest.raises(SceneError, match=key):
        scene(GRAZING, RINGS, *sets)


# ---------------------------------------------------------------------------------------------
# no cracks where the size changes

CRACK_RINGS = (RINGS, "landscape.ring_patches=8", "landscape.patch_size=16.0")


@pytest.mark.parametrize("target", [1.3, 3.0, 7.3, 23.7])
def test_no_cracks_at_size_changes_grazing(ctx, target: float) -> None:
    """The grazing scene on rings of 8 patches of 16 m (size changes at 64, 128, 256 m ...
    all crossing the view), no sky, pure magenta: zero background pixels below the terrain's
    top. Measured: 0 at each target; with the fine and coarse levels NOT matched (each edge
    from its own end points, as inside a ring) the same views gave 2 / 6 / 26 / 0 holes."""
    shot = render(ctx, scene(GRAZING, MAGENTA, *CRACK_RINGS, f"landscape.target_px={target}",
                             sky=False))
    bg = background(shot.hdr)
    assert (~bg).any(0).all() and bg[0].any()
    assert holes_below_terrain(bg) == 0
    assert shot.counters.get("patches", 0) == 8 * 8 + 6 * 48   # 7 rings: 128 m x 2^6


@pytest.mark.parametrize("pitch, height", [(55.0, 60.0), (70.0, 150.0), (30.0, 25.0)])
def test_no_cracks_at_size_changes_from_above(ctx, pitch: float, height: float) -> None:
    """Looking down at the rings from above (the view all terrain, several size changes
    across it): not one background pixel. Measured: 0 (levels not matched: holes in all
    three views)."""
    cfg = scene(GRAZING, MAGENTA, *CRACK_RINGS, "landscape.target_px=4.0", sky=False)
    cam = pitched((5.0, -3.0), height, pitch, 40.0, 0.1, 20000.0)
    shot = render(ctx, cfg, camera=cam)
    bg = background(shot.hdr)
    if pitch >= 55.0:
        assert not bg.any()
    else:
        assert holes_below_terrain(bg) == 0


@pytest.mark.parametrize("name", ["landscape", GRAZING])
def test_rings_image_is_as_close_to_the_grid_as_the_grid_to_itself(ctx, name: str) -> None:
    """Frame 45 at 256x144 on rings (the landscape scene's own: 12 patches of 64 m per ring;
    grazing: 16) against the scene's grid at the same target: the RMS difference is at most
    1.8x the grid's own change from target 6 to 7 px (a change of tessellation anywhere moves
    every pixel's surface point a little; the golden tolerance, <= 8 pixels off, is for
    reproducing one tessellation, not for a different one). Measured RMS: landscape 2.96 vs
    2.12 (16 per ring: 2.89), grazing 2.58 vs 2.67."""
    size = (256, 144)
    grid = render(ctx, scene(name, GRID, size=size), index=45)
    grid7 = render(ctx, scene(name, GRID, "landscape.target_px=7.0", size=size), index=45)
    rings = render(ctx, scene(name, RINGS, size=size), index=45)
    own = rgb_diff(grid.rgb, grid7.rgb)[0]
    assert 0.0 < rgb_diff(grid.rgb, rings.rgb)[0] <= 1.8 * own
    assert rings.counters["patches"] < grid.counters["patches"] / 5
