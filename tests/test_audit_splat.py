"""The sprite splat's routing around its tile threshold (a pixel box wider or taller than 8 px
goes to the tiled kernel), the sizes an audit found untested (issue 26, part 10: routing was
checked only with 3-7 px and 64 px sprites). The pool is chosen by the test and drawn by the
real particles pass (tests/test_particles_splat.py's probe)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from noisefx.passes.camera import focal_px
from tests.frames import hosted
from tests.pools import pool
from tests.test_particles_splat import SIZE, config, particles_settings, probe

TILE_PX = 8                     # the documented threshold, written out (not imported)
FOCAL = focal_px(40.0, SIZE[1])      # the probe's camera: fov 40 at z = 3 looking at -z


def _tiled(ctx: Any, state: np.ndarray, size: float) -> int:
    with hosted(ctx, config(state, particles_settings(len(state), "splat", size=size))) as host:
        host.frame(0)
        return probe(host).splat.tiled()


def _boxes(positions: np.ndarray, size: float) -> np.ndarray:
    """(width, height) of each sprite's covered pixel box, as sprite_splat.comp computes it
    (centres in [c - D/2, c + D/2), D = size x focal / w), clamped to the target."""
    w = 3.0 - positions[:, 2]
    d = size * FOCAL / w
    aspect = SIZE[0] / SIZE[1]
    f = 1.0 / math.tan(math.radians(20.0))
    ndc = np.stack([positions[:, 0] * f / (aspect * w), positions[:, 1] * f / w], axis=1)
    c = (ndc * 0.5 + 0.5) * np.asarray(SIZE, dtype=np.float64)
    lo = np.maximum(np.ceil(c - d[:, None] / 2 - 0.5), 0)
    hi = np.minimum(np.ceil(c + d[:, None] / 2 - 0.5) - 1, np.asarray(SIZE) - 1)
    edges = np.concatenate([c - d[:, None] / 2 - 0.5, c + d[:, None] / 2 - 0.5])
    assert (np.abs(edges - np.round(edges)) > 1e-3).all()     # no box on a rounding edge
    return (hi - lo + 1).astype(int)


# guards: the splat's tile threshold 8 -> 16 px
def test_sprites_of_10_to_16_px_go_to_the_tiled_kernel(ctx: Any) -> None:
    """One sprite size (0.15 m) at three depths: boxes of 10, 13 and 16 px, all tiled; a
    fourth 6 m away (a 6 px box) is drawn inline."""
    positions = np.array([(0.011, 0.013, -0.75), (0.3, -0.2, 0.0), (-0.3, 0.21, 0.61),
                          (0.5, 0.1, -3.0)])
    boxes = _boxes(positions, 0.15)
    assert [int(b.max()) for b in boxes] == [10, 13, 16, 6]
    assert _tiled(ctx, pool(positions), 0.15) == 3


# guards: the splat's tile threshold 8 -> 16 px
def test_the_tiled_count_is_the_sprites_whose_box_exceeds_8_px(ctx: Any) -> None:
    """40 sprites at random depths (diameters ~4 to ~24 px): the tiled kernel takes exactly
    those whose box, computed here, is wider or taller than 8 px - between 10 and 30 of
    them, so both kernels and the 9-16 px range are in play."""
    rng = np.random.default_rng(12)
    z = rng.uniform(-2.0, 1.45, 40)
    xy = rng.uniform(-0.5, 0.5, (40, 2)) * (3.0 - z)[:, None] * 0.5
    positions = np.column_stack([xy, z])
    boxes = _boxes(positions, 0.1)
    want = int((boxes.max(axis=1) > TILE_PX).sum())
    assert 10 <= want <= 30 and ((boxes.max(axis=1) > 8) & (boxes.max(axis=1) <= 16)).sum() >= 5
    assert _tiled(ctx, pool(positions), 0.1) == want
