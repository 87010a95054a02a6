"""The sky pass: a full-screen gradient sky with a sun disc where the light points.

Built only when the scene has a ``[sky]`` section. With ``sky.gradient`` set, the PNG's first
column replaces the zenith->horizon blend (compiled in with ``SKY_GRADIENT``; no texture
otherwise).
"""

from __future__ import annotations

import math
from typing import Any

import moderngl
import numpy as np
from PIL import Image

from app.gl.resources import Resources
from app.passes.base import FrameInputs, set_uniforms


class SkyPass:
    name = "sky"

    def __init__(self, res: Resources, section: Any) -> None:
        self.section = section
        gradient = getattr(section, "gradient", None)
        defines = {"SKY_GRADIENT": 1} if gradient else {}
        self.program = res.program(vertex="common/fullscreen.vert", fragment="sky/sky.frag",
                                   defines=defines)
        self.vao = res.vertex_array("sky/fullscreen", self.program)
        self.texture = None
        if gradient:
            self.texture = _gradient_texture(res, gradient)

    def render(self, frame: FrameInputs) -> None:
        s = self.section
        self.program["u_inverse_view_projection"].write(frame.inverse_view_projection.tobytes())
        values = {
            "u_camera_position": tuple(frame.camera.position),
            "u_sun_direction": frame.light_direction,
            "u_sun_color": frame.light_color,
            "u_sun_intensity": s.sun_intensity * frame.light_intensity,
            "u_sun_cos_radius": math.cos(math.radians(s.sun_size)),
            "u_sun_glow": s.sun_glow,
            "u_zenith": tuple(s.zenith),
            "u_horizon": tuple(s.horizon),
            "u_ground": tuple(s.ground),
            "u_exposure": s.exposure,
        }
        if self.texture is not None:
            self.texture.use(0)
            values["u_gradient"] = 0
        set_uniforms(self.program, values)
        ctx = self.vao.ctx
        ctx.disable(moderngl.DEPTH_TEST)
        self.vao.render(moderngl.TRIANGLES, vertices=3)


def _gradient_texture(res: Resources, path: Any) -> moderngl.Texture:
    """Column 0 of the PNG, top to bottom, as a 1-pixel-wide linear-filtered texture."""
    with Image.open(path) as img:
        rgb = np.asarray(img.convert("RGB"), dtype=np.float32)[:, :1, :] / 255.0
    column = np.ascontiguousarray(rgb[::-1].astype("f4"))  # GL rows go bottom-up
    tex = res.texture("sky/gradient", (1, column.shape[0]), 3, column.tobytes(), dtype="f4")
    tex.repeat_x = tex.repeat_y = False
    tex.filter = (moderngl.LINEAR, moderngl.LINEAR)
    return tex
