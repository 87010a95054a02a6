"""The output step's upscale below ``render.scale`` 1: the tone-mapped image at the render size
(``targets.low``) -> the output at the full size (``targets.output``).

Three upscalers (``render.upscaler``), each a full-screen pass over the output:

* ``bilinear``: the control, ``glsl/upscale/bilinear.frag`` (the source's LINEAR filter);
* ``easu``: the edge-adaptive upscale, ``glsl/upscale/easu.frag`` (after the published
  description of FSR1's EASU: a 12-tap Lanczos-like kernel shaped by the local edge direction
  and clarity, clamped to the 2x2 texels around the pixel);
* ``easu_rcas``: ``easu`` into a full-size RGBA8 intermediate, then the limited sharpen
  ``glsl/upscale/rcas.frag`` (after FSR1's RCAS: each pixel moves away from its neighbours'
  mean, never past the range of its five taps).

Everything works on display-encoded values (after the tone map and the sRGB encoding, as FSR1
does: in perceptual space). At scale 1 none of this runs: the host's output step writes the
output itself, so the image is bit for bit the unscaled one.
"""

from __future__ import annotations

import moderngl
import numpy as np

from noisefx.gl.resources import Resources
from noisefx.gl.slots import Slots
from noisefx.gl.targets import SceneTargets

UPSCALERS = ("easu_rcas", "easu", "bilinear")
#: the sharpen's largest k in ``c + k (c - mean)``; the five taps' range limits it further
SHARPEN_STRENGTH = 0.25
_FRAGMENT = {"easu": "upscale/easu.frag", "bilinear": "upscale/bilinear.frag"}


class Upscaler:
    """The upscale passes of one scene (programs made on first use, the sharpen's full-size
    intermediate while ``easu_rcas`` runs at this size)."""

    def __init__(self, res: Resources, slots: Slots) -> None:
        self.res = res
        self.unit = slots.texture_unit("upscale/source")
        self._programs: dict[str, moderngl.Program] = {}
        self._vaos: dict[str, moderngl.VertexArray] = {}
        self._between: tuple[moderngl.Texture, moderngl.Framebuffer] | None = None

    def _pass(self, name: str) -> tuple[moderngl.Program, moderngl.VertexArray]:
        if name not in self._programs:
            if name == "rcas":
                prog = self.res.program(vertex="common/fullscreen.vert",
                                        fragment="upscale/rcas.frag",
                                        defines={"RCAS_STRENGTH": f"{SHARPEN_STRENGTH:.6f}"})
            else:
                prog = self.res.program(vertex="common/fullscreen.vert",
                                        fragment=_FRAGMENT[name])
            self._programs[name] = prog
            self._vaos[name] = self.res.vertex_array(f"upscale/{name}", prog)
        return self._programs[name], self._vaos[name]

    def _intermediate(self, size: tuple[int, int]) -> moderngl.Framebuffer:
        if self._between is None or self._between[0].size != size:
            self.release_intermediate()
            tex = self.res.texture("upscale/easu", size, 4)
            tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
            tex.repeat_x = tex.repeat_y = False
            self._between = (tex, self.res.framebuffer("upscale/easu_fbo", [tex]))
        return self._between[1]

    def release(self) -> None:
        """Release what this upscaler made but the cached programs."""
        self.release_intermediate()
        self.res.release_objects(list(self._vaos.values()))
        self._vaos.clear()
        self._programs.clear()

    def release_intermediate(self) -> None:
        """Release the sharpen's intermediate (made again when next needed)."""
        if self._between is not None:
            self.res.release_objects([self._between[1], self._between[0]])
            self._between = None

    def run(self, targets: SceneTargets, upscaler: str) -> None:
        """``targets.low`` -> ``targets.output`` with ``upscaler`` (one of :data:`UPSCALERS`)."""
        if targets.low is None:
            raise ValueError(f"nothing to upscale: the render size is the output size "
                             f"{targets.output_size}")
        self.upscale(targets.low, targets.output_fbo, targets.output_size, upscaler)

    def upscale(self, source: moderngl.Texture, fbo: moderngl.Framebuffer,
                size: tuple[int, int], upscaler: str) -> None:
        """Texture ``source`` (display-encoded) -> ``fbo`` of ``size`` with ``upscaler``."""
        if upscaler not in UPSCALERS:
            raise ValueError(f"unknown upscaler {upscaler!r}: one of {UPSCALERS}")
        if upscaler == "easu_rcas":
            between = self._intermediate(size)
            self._draw("easu", source, between, size)
            self._draw("rcas", between.color_attachments[0], fbo, size)
            return
        self.release_intermediate()
        self._draw(upscaler, source, fbo, size)

    def _draw(self, name: str, source: moderngl.Texture, fbo: moderngl.Framebuffer,
              size: tuple[int, int]) -> None:
        prog, vao = self._pass(name)
        linear = moderngl.LINEAR if name == "bilinear" else moderngl.NEAREST
        source.filter = (linear, linear)
        source.repeat_x = source.repeat_y = False
        source.use(self.unit)
        fbo.use()
        fbo.viewport = (0, 0, *size)
        prog["u_source"].value = self.unit
        w, h = size
        if name == "easu":
            prog["u_ratio"].value = (source.size[0] / w, source.size[1] / h)
        elif name == "bilinear":
            prog["u_output"].value = (float(w), float(h))
        vao.render(moderngl.TRIANGLES, vertices=3)


def upscale_array(res: Resources, slots: Slots, image: np.ndarray, size: tuple[int, int],
                  upscaler: str) -> np.ndarray:
    """An (H, W, 3) image of display values in 0..1 (top row first) upscaled to ``size``
    (width, height) by the GPU passes, as (height, width, 3) float32 (from an RGBA32F target,
    unquantised): what the output step does to ``targets.low``, for tests and the twin."""
    img = np.ascontiguousarray(np.asarray(image, dtype=np.float32)[::-1])
    h, w = img.shape[:2]
    rgba = np.concatenate([img, np.ones((h, w, 1), np.float32)], axis=2)
    src = res.texture("upscale/array_source", (w, h), 4, rgba.tobytes(), dtype="f4")
    out = res.texture("upscale/array_out", tuple(size), 4, dtype="f4")
    fbo = res.framebuffer("upscale/array_fbo", [out])
    up = Upscaler(res, slots)
    try:
        up.upscale(src, fbo, (int(size[0]), int(size[1])), upscaler)
        data = np.frombuffer(fbo.read(components=4, dtype="f4"), dtype=np.float32)
        got = data.reshape(int(size[1]), int(size[0]), 4)[::-1, :, :3]
        return np.ascontiguousarray(got)
    finally:
        up.release()
        res.release_objects([fbo, out, src])
