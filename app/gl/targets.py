"""The offscreen render target every scene draws into, and its readback.

RGBA8 colour plus a depth *texture* (later passes read the occluders' depth). Window and
headless both render here; the window only blits it, so both produce the same pixels.
"""

from __future__ import annotations

import numpy as np

from app.gl.resources import Resources


class OffscreenTarget:
    """A colour + depth framebuffer of a fixed size."""

    def __init__(self, res: Resources, size: tuple[int, int]) -> None:
        self.size = (int(size[0]), int(size[1]))
        self.color = res.texture("target/color", self.size, 4)
        self.depth = res.depth_texture("target/depth", self.size)
        self.fbo = res.framebuffer("target/fbo", [self.color], self.depth)

    def use(self) -> None:
        self.fbo.use()
        self.fbo.viewport = (0, 0, *self.size)

    def read_rgb(self) -> np.ndarray:
        """The colour buffer as (height, width, 3) uint8, top row first."""
        data = self.fbo.read(components=3, alignment=1)
        img = np.frombuffer(data, dtype=np.uint8).reshape(self.size[1], self.size[0], 3)
        return np.ascontiguousarray(img[::-1])
