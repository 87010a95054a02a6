"""Shared helpers for tests that render through the scene host: a host for a block, the HDR
target read back, and the view ray through every pixel centre (the last two are the pass
API's, :mod:`noisefx.passes.probe`, which the extreme cases measure with too).

Conventions (say which one a test uses): GL rows go bottom-up, so arrays read straight from a
texture have row 0 = the bottom row (as ``gl_FragCoord``); ``top_first=True`` flips them to
image order (row 0 = the top row, as ``host.read_rgb()`` and PNG files).
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from typing import Any

from noisefx.passes.probe import image_rays, pixel_rays, read_hdr
from noisefx.scene.config import SceneConfig
from noisefx.scene.host import SceneHost

__all__ = ["hosted", "image_rays", "pixel_rays", "read_hdr"]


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


