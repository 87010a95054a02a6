"""Half-resolution fire (``fire.resolution = "half"``): the march runs on a quarter of the
pixels and a depth-aware upsample composites it over the scene.

Per frame: the depth copy is reduced to half resolution (``glsl/fire/half_depth.frag``: the
nearest and farthest of each 2x2 block on a checkerboard), the units are marched into a
half-resolution premultiplied target against that depth (blended "over" each other exactly as
they would be over the scene), and ``glsl/fire/composite.frag`` weights the 4 half texels
around each pixel by bilinear weight and depth agreement. The march costs ~1/4; the fire is
soft, so the loss is mostly at silhouettes of thin occluders (measured in the fire sweep).
"""

from __future__ import annotations

from typing import Any

import moderngl

from noisefx.passes.api import BuildContext, FrameInputs, set_uniforms

TARGETS = "fire/halfres/"     # name prefix of the size-dependent objects (remade on resize)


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

    def begin(self, frame: FrameInputs, full_depth_unit: int) -> Any:
        """Reduce the depth copy and bind the cleared half-resolution colour target; returns
        the half depth texture for the march to read."""
        self._ensure(frame.size)
        assert self.size is not None
        frame.targets.depth_copy.use(full_depth_unit)
        self.depth_fbo.use()
        self.depth_fbo.viewport = (0, 0, *self.size)
        set_uniforms(self.reduce, {"u_depth_copy": full_depth_unit,
                                   "u_full_size": tuple(frame.size)})
        self.reduce_vao.render(moderngl.TRIANGLES, vertices=3)
        self.fbo.use()
        self.fbo.viewport = (0, 0, *self.size)
        self.fbo.clear(0.0, 0.0, 0.0, 0.0)
        return self.depth

    def finish(self, frame: FrameInputs, full_depth_unit: int) -> None:
        """Composite the half-resolution fire over the scene's HDR target."""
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
        self.composite_vao.render(moderngl.TRIANGLES, vertices=3)
