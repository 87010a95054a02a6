"""Half-resolution fire (``fire.resolution = "half"``): the march runs on a quarter of the
pixels and a depth-aware upsample composites it over the scene.

Per frame: the depth copy is reduced to half resolution (``glsl/fire/half_depth.frag``: the
nearest and farthest of each 2x2 block on a checkerboard), the units are marched into a
half-resolution premultiplied target against that depth (blended "over" each other exactly as
they would be over the scene), and ``glsl/fire/composite.frag`` weights the 4 half texels
around each pixel by bilinear weight and depth agreement. The march costs ~1/4; the fire is
soft, so the loss is mostly at silhouettes of thin occluders (measured in the fire sweep).

The depth reduce and the composite are full-screen passes, but the fire covers only its units'
boxes: both run under a scissor box around the boxes' screen rectangle (:func:`screen_rect`,
padded by the texels the upsample reads), the whole screen only when a box reaches behind the
camera. Outside it the composite would blend zero fire, so the image is unchanged.
"""

from __future__ import annotations

from typing import Any

import moderngl
import numpy as np

from noisefx.passes.api import BuildContext, FrameInputs, set_uniforms

TARGETS = "fire/halfres/"     # name prefix of the size-dependent objects (remade on resize)
# full-resolution pixels the composite's scissor adds around the boxes: the upsample reads the
# half texels within one texel of each pixel, so fire marched at a box's edge reaches 3 pixels
PAD_FULL = 4
PAD_HALF = 2                  # half texels around them: every texel the composite reads is reduced
NEAR_W = 1e-6                 # a corner with clip w below this is behind the camera

Rect = tuple[int, int, int, int]      # x, y, width, height in pixels (GL: y from the bottom)


def screen_rect(points: np.ndarray, view_projection: np.ndarray, size: tuple[int, int],
                pad: int = PAD_FULL) -> Rect | None:
    """The pixel rectangle (clipped to ``size``) covering camera-relative ``points`` (N, 3),
    the corners of convex boxes, under the row-vector ``view_projection``, grown by ``pad``
    pixels; None (the whole screen) when a point is behind the camera, where the projection of
    the corners no longer bounds the box's; width 0 when all of it is off screen."""
    p = np.concatenate([np.asarray(points, np.float64), np.ones((len(points), 1))], axis=1)
    clip = p @ np.asarray(view_projection, dtype=np.float64)
    if len(clip) == 0 or np.any(clip[:, 3] <= NEAR_W):
        return None
    ndc = clip[:, :2] / clip[:, 3:4]
    lo = np.floor((ndc.min(axis=0) + 1.0) * 0.5 * size) - pad
    hi = np.ceil((ndc.max(axis=0) + 1.0) * 0.5 * size) + pad
    x0, y0 = (int(v) for v in np.clip(lo, 0, size))
    x1, y1 = (int(v) for v in np.clip(hi, 0, size))
    return x0, y0, max(0, x1 - x0), max(0, y1 - y0)


def half_rect(rect: Rect | None, half: tuple[int, int]) -> Rect | None:
    """The half-resolution texels the composite reads for the pixels of ``rect``, grown by
    :data:`PAD_HALF` and clipped to ``half``."""
    if rect is None:
        return None
    x0, y0 = max(0, rect[0] // 2 - PAD_HALF), max(0, rect[1] // 2 - PAD_HALF)
    x1 = min(half[0], (rect[0] + rect[2] + 1) // 2 + PAD_HALF)
    y1 = min(half[1], (rect[1] + rect[3] + 1) // 2 + PAD_HALF)
    return x0, y0, max(0, x1 - x0), max(0, y1 - y0)


def half_size(size: tuple[int, int]) -> tuple[int, int]:
    """The half-resolution target for a full ``size`` (rounded up, at least 1x1)."""
    return max(1, (size[0] + 1) // 2), max(1, (size[1] + 1) // 2)


class HalfResolution:
    """The fire's half-resolution targets and the two programs around the march."""

    def __init__(self, build: BuildContext) -> None:
        self.res = build.res
        defines = dict(build.depth.define)
        # both full-screen passes use the clockwise triangle: the pass culls front faces
        self.reduce = build.program(vertex="fire/composite.vert",
                                    fragment="fire/half_depth.frag", defines=defines)
        self.composite = build.program(vertex="fire/composite.vert",
                                       fragment="fire/composite.frag", defines=defines)
        self.reduce_vao = build.res.vertex_array("fire/half_reduce", self.reduce)
        self.composite_vao = build.res.vertex_array("fire/half_composite", self.composite)
        self.color_unit = build.slots.texture_unit("fire/half_color")
        self.depth_unit = build.slots.texture_unit("fire/half_depth")
        self.size: tuple[int, int] | None = None

    def _ensure(self, full: tuple[int, int]) -> None:
        size = half_size(full)
        if size == self.size:
            return
        if self.size is not None:
            self.res.release_prefix(TARGETS)
        self.size = size
        self.color = self.res.texture(f"{TARGETS}color", size, 4, dtype="f2")
        self.depth = self.res.texture(f"{TARGETS}depth", size, 1, dtype="f4")
        for tex in (self.color, self.depth):
            tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
            tex.repeat_x = tex.repeat_y = False
        self.fbo = self.res.framebuffer(f"{TARGETS}fbo", [self.color])
        self.depth_fbo = self.res.framebuffer(f"{TARGETS}depth_fbo", [self.depth])

    def begin(self, frame: FrameInputs, full_depth_unit: int, rect: Rect | None) -> Any:
        """Reduce the depth copy (within what the composite of ``rect`` reads: see
        :func:`screen_rect`) and bind the cleared half-resolution colour target; returns the
        half depth texture for the march to read."""
        self._ensure(frame.size)
        assert self.size is not None
        frame.targets.depth_copy.use(full_depth_unit)
        self.depth_fbo.use()
        self.depth_fbo.viewport = (0, 0, *self.size)
        set_uniforms(self.reduce, {"u_depth_copy": full_depth_unit,
                                   "u_full_size": tuple(frame.size)})
        _scissored(self.depth_fbo, half_rect(rect, self.size),
                   lambda: self.reduce_vao.render(moderngl.TRIANGLES, vertices=3))
        self.fbo.use()
        self.fbo.viewport = (0, 0, *self.size)
        self.fbo.clear(0.0, 0.0, 0.0, 0.0)
        return self.depth

    def finish(self, frame: FrameInputs, full_depth_unit: int, rect: Rect | None) -> None:
        """Composite the half-resolution fire over the scene's HDR target, within ``rect``
        (None: the whole screen)."""
        assert self.size is not None
        frame.targets.use()
        frame.targets.depth_copy.use(full_depth_unit)
        self.color.use(self.color_unit)
        self.depth.use(self.depth_unit)
        set_uniforms(self.composite, {
            "u_depth_copy": full_depth_unit, "u_half_color": self.color_unit,
            "u_half_depth": self.depth_unit, "u_half_size": self.size,
            "u_depth_near": frame.camera.near, "u_depth_far": frame.camera.far,
        })
        _scissored(frame.targets.fbo, rect,
                   lambda: self.composite_vao.render(moderngl.TRIANGLES, vertices=3))


def _scissored(fbo: Any, rect: Rect | None, draw: Any) -> None:
    """``draw()`` into the bound ``fbo`` under the scissor box ``rect`` (None: unclipped;
    nothing when it is empty), leaving the scissor test off again."""
    if rect is not None and (rect[2] <= 0 or rect[3] <= 0):
        return
    fbo.scissor = rect
    try:
        draw()
    finally:
        fbo.scissor = None
