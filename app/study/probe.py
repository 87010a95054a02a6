"""Reading a rendered frame back to measure it: the linear HDR target and the view ray
through every pixel centre.

Studies and extreme cases measure frames a scene host rendered (a host is the scene layer's;
here it is only read: ``host.targets``, ``host.inputs(...)``). Everything here is at the
targets' size, the render size (``render.scale`` x the output's; ``host.read_rgb()`` is the
upscaled output's). Conventions: GL
rows go bottom-up, so arrays read straight from a texture have row 0 = the bottom row (as
``gl_FragCoord``); ``top_first=True`` flips them to image order (row 0 = the top row, as
``host.read_rgb()`` and PNG files).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from noisefx.passes.camera import CameraState


def read_hdr(host: Any, *, alpha: bool = False, top_first: bool = False) -> np.ndarray:
    """The last frame's linear HDR target (RGBA16F) as float64 (h, w, 3), or (h, w, 4) with
    ``alpha``, at the render size; row 0 = the bottom row unless ``top_first``. float16 ->
    float64 is exact."""
    hdr = host.targets.read_hdr()
    if top_first:
        hdr = hdr[::-1]
    return hdr[..., : 4 if alpha else 3].astype(np.float64)


def pixel_rays(host: Any, camera: CameraState) -> tuple[np.ndarray, np.ndarray]:
    """Unit world directions (h*w, 3) through every pixel centre, row 0 = the bottom row
    (x fastest), and the unit camera forward, from the host's camera-relative
    view-projection for ``camera`` (float64 inverse): the rays the shaders march, one per
    pixel of the render size."""
    frame = host.inputs(0, 0.0, camera)
    inv = np.linalg.inv(frame.view_projection_relative.astype(np.float64))
    w, h = host.targets.size
    ys, xs = np.mgrid[0:h, 0:w]
    ndc = np.stack([(xs + 0.5) / w * 2.0 - 1.0, (ys + 0.5) / h * 2.0 - 1.0,
                    np.full(xs.shape, 0.5), np.ones(xs.shape)], axis=-1).reshape(-1, 4)
    p = ndc @ inv                                       # pyrr: row vectors
    d = p[:, :3] / p[:, 3:4]
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    forward = -np.asarray(frame.view_relative, dtype=np.float64)[:3, 2]
    forward /= np.linalg.norm(forward)
    return d, forward


def image_rays(host: Any, camera: CameraState) -> tuple[np.ndarray, np.ndarray]:
    """:func:`pixel_rays` in image order, as ``host.targets.read_depth()``,
    ``host.read_rgb()`` and ``read_hdr(top_first=True)`` give the pixels: (h, w, 3) unit
    directions, row 0 = the top row, and the unit forward."""
    rays, forward = pixel_rays(host, camera)
    w, h = host.targets.size
    return rays.reshape(h, w, 3)[::-1], forward
