"""Shared helpers for tests that render through the scene host: a host for a block, the HDR
target read back, and the view ray through every pixel centre (the last two are the pass
API's, :mod:`noisefx.study.probe`, which the extreme cases measure with too).

Conventions (say which one a test uses): GL rows go bottom-up, so arrays read straight from a
texture have row 0 = the bottom row (as ``gl_FragCoord``); ``top_first=True`` flips them to
image order (row 0 = the top row, as ``host.read_rgb()`` and PNG files).
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator, Sequence
from typing import Any

import numpy as np

from noisefx.scene.config import SceneConfig
from noisefx.scene.host import SceneHost
from noisefx.study.probe import image_rays, pixel_rays, read_hdr

__all__ = ["hosted", "image_rays", "pixel_rays", "read_hdr", "replayed_frames"]


@contextlib.contextmanager
def hosted(ctx: Any, cfg: SceneConfig, stats: bool = False) -> Iterator[SceneHost]:
    """A :class:`SceneHost` for ``cfg`` on ``ctx`` (frame statistics on with ``stats``),
    released after the block."""
    host = SceneHost(ctx, cfg)
    host.collect_stats = stats
    try:
        yield host
    finally:
        host.release()




def replayed_frames(ctx: Any, cfg: SceneConfig, frame: int,
                    runs: Sequence[tuple[int | None, int]]) -> list[np.ndarray]:
    """Frame ``frame`` of ``cfg`` (``host.read_rgb()``) once per run ``(before, every)``: in a
    fresh host that rendered frame ``before`` first (None: nothing) with
    ``render.snapshot_every = every`` - so a run may replay from reset or restore a snapshot.
    Determinism tests compare the images bit for bit."""
    from noisefx.scene.overrides import apply_sets

    images = []
    for before, every in runs:
        with hosted(ctx, apply_sets(cfg, [f"render.snapshot_every={every}"])) as host:
            if before is not None:
                host.frame(before)
            host.frame(frame)
            images.append(host.read_rgb())
    return images
