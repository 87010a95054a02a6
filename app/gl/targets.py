"""The shared render targets of a scene: linear HDR colour + depth, the depth copy, the output.

* ``hdr`` (RGBA16F, linear light) and ``depth`` (32-bit float under reversed-Z, see
  :mod:`noisefx.gl.depth`) form ``fbo``: every phase draws there.
* ``depth_copy``: after the opaque phase the host blits depth into this sampled texture, so
  translucent passes can read what was drawn before them (reading ``depth`` itself while it is
  attached would be a feedback loop). Made only when the scene has a translucent pass.
* ``output`` (RGBA8, display-encoded) is what the output step writes and what capture reads back
  and the window blits, so both show the same pixels. It has the ``output_size``; everything
  else has ``size``, the render size (``render.scale`` x the output size). Below scale 1 the
  output step tone maps into ``low`` (RGBA8, display-encoded, the render size: its 12-tap
  fetches ran about 4x faster than from RGBA16F on llvmpipe) and the
  upscaler (:mod:`noisefx.gl.upscale`) fills ``output`` from it; at scale 1 there is no
  ``low`` and the output step writes ``output`` directly, as it always did.

:meth:`SceneTargets.resize` re-creates everything at a new size; the object stays the same, so
passes read ``frame.targets.<texture>`` each frame and never keep a texture across frames.
"""

from __future__ import annotations

import moderngl
import numpy as np

from noisefx.gl.depth import DepthConvention
from noisefx.gl.rawgl import RawGL
from noisefx.gl.resources import Resources


class SceneTargets:
    """HDR colour + depth, the optional depth copy, and the 8-bit output, of one size."""

    def __init__(self, res: Resources, size: tuple[int, int], depth: DepthConvention,
                 raw: RawGL | None, depth_copy: bool,
                 output_size: tuple[int, int] | None = None) -> None:
        if depth_copy and raw is None:
            raise RuntimeError("the depth copy needs the context's GL function pointers: make "
                               "the context with noisefx.gl.context (create_headless or Window)")
        self.res, self.convention, self.raw, self.wants_copy = res, depth, raw, depth_copy
        self.size = self.output_size = (0, 0)
        self._make(_whole(size), _whole(output_size or size))

    def _depth_texture(self, name: str, size: tuple[int, int]) -> moderngl.Texture:
        tex = self.res.depth_texture(name, size)
        if self.convention.float_depth and not (self.raw and self.raw.make_depth32f(tex)):
            raise RuntimeError("could not allocate a 32-bit float depth buffer")
        tex.repeat_x = tex.repeat_y = False
        return tex

    @property
    def scaled(self) -> bool:
        """Whether the passes draw at another size than the output (an upscale follows)."""
        return self.size != self.output_size

    def _make(self, size: tuple[int, int], output_size: tuple[int, int]) -> None:
        self.size, self.output_size = size, output_size
        self.hdr = self.res.texture("target/hdr", size, 4, dtype="f2")
        self.hdr.filter = (moderngl.NEAREST, moderngl.NEAREST)
        self.depth = self._depth_texture("target/depth", size)
        self.fbo = self.res.framebuffer("target/fbo", [self.hdr], self.depth)
        self.depth_copy: moderngl.Texture | None = None
        self._copy_fbo: moderngl.Framebuffer | None = None
        if self.wants_copy:
            self.depth_copy = self._depth_texture("target/depth_copy", size)
            self.depth_copy.compare_func = ""   # sampled as plain depth values, not a shadow
            self.depth_copy.filter = (moderngl.NEAREST, moderngl.NEAREST)
            self._copy_fbo = self.res.framebuffer("target/depth_copy_fbo", [], self.depth_copy)
        self.low: moderngl.Texture | None = None
        self.low_fbo: moderngl.Framebuffer | None = None
        if self.scaled:
            self.low = self.res.texture("target/low", size, 4)
            self.low.repeat_x = self.low.repeat_y = False
            self.low_fbo = self.res.framebuffer("target/low_fbo", [self.low])
        self.output = self.res.texture("target/output", output_size, 4)
        self.output_fbo = self.res.framebuffer("target/output_fbo", [self.output])

    def use(self) -> None:
        """Bind the HDR + depth framebuffer with a full viewport."""
        self.fbo.use()
        self.fbo.viewport = (0, 0, *self.size)

    def copy_depth(self) -> None:
        """Depth so far -> ``depth_copy`` (leaves ``fbo`` bound)."""
        if self._copy_fbo is None or self.raw is None:
            raise RuntimeError("this scene has no depth copy (no translucent pass)")
        # a raw blit: moderngl copies only between framebuffers with equal colour attachments
        self.raw.blit_depth(self.fbo, self._copy_fbo, self.size)
        self.use()

    def resize(self, size: tuple[int, int], output_size: tuple[int, int] | None = None) -> None:
        """Re-create every target: the passes' at ``size``, the output at ``output_size``
        (default ``size``: no upscale)."""
        self.res.release_prefix("target/")
        self._make(_whole(size), _whole(output_size or size))

    def read_rgb(self) -> np.ndarray:
        """The output image as (height, width, 3) uint8, top row first (the output size)."""
        data = self.output_fbo.read(components=3, alignment=1)
        w, h = self.output_size
        img = np.frombuffer(data, dtype=np.uint8).reshape(h, w, 3)
        return np.ascontiguousarray(img[::-1])

    def read_hdr(self) -> np.ndarray:
        """The linear HDR target as (height, width, 4) float16 (the render size), row 0 = the
        bottom row (as ``gl_FragCoord``)."""
        data = self.hdr.read()
        return np.frombuffer(data, dtype=np.float16).reshape(self.size[1], self.size[0], 4)

    def read_depth(self) -> np.ndarray:
        """The depth buffer as (height, width) float32 window depths, top row first (the
        render size)."""
        data = self.depth.read(alignment=4)
        img = np.frombuffer(data, dtype=np.float32).reshape(self.size[1], self.size[0])
        return np.ascontiguousarray(img[::-1])


def _whole(size: tuple[int, int]) -> tuple[int, int]:
    return int(size[0]), int(size[1])
