"""The sky pass (background phase): a full-screen gradient sky with a sun disc where the light
points, written as linear HDR radiance (the output step tone-maps it).

Drawn after the opaque passes at the far plane with the depth test passing at equal depth
(:class:`~noisefx.gl.state.GLState` ``at_far``), so it shades only the pixels the terrain and
the solids left empty (``glsl/sky/sky.vert``).

Built only when the scene has a ``[sky]`` section. With ``sky.gradient`` set, the PNG's first
column replaces the zenith->horizon blend (compiled in with ``SKY_GRADIENT``; no texture
otherwise). View rays come from the camera-relative inverse view-projection, so the sky is the
same at any camera position.
"""

# setting() returns dataclasses.Field objects (like field()); RUF009 cannot see that.
# ruff: noqa: RUF009

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import moderngl
import numpy as np
from PIL import Image

from noisefx.gl.resources import Resources
from noisefx.passes.api import BuildContext, FrameInputs, Pass, set_uniforms
from noisefx.passes.spec import PassSpec, Phase
from noisefx.schema.fields import setting
from noisefx.schema.kinds import Asset, Float, Vec

Vec3 = tuple[float, float, float]
RGB = Vec(3, Float(0.0, 1.0), label="RGB")


@dataclass(frozen=True)
class SkySettings:
    """Gradient sky with a sun disc drawn where ``light.direction`` points."""

    zenith: Vec3 = setting((0.18, 0.36, 0.72), RGB, "colour straight up", live="uniform")
    horizon: Vec3 = setting((0.70, 0.80, 0.92), RGB, "colour at the horizon", live="uniform")
    ground: Vec3 = setting((0.30, 0.28, 0.25), RGB, "colour below the horizon", live="uniform")
    sun_size: float = setting(1.5, Float(0.05, 20.0), "angular radius of the sun disc, degrees",
                              live="uniform")
    sun_glow: float = setting(0.35, Float(0.0, 1.0), "strength of the halo around the sun",
                              live="uniform")
    sun_intensity: float = setting(4.0, Float(0.0, 100.0), "brightness of the disc (x color)",
                                   live="uniform")
    exposure: float = setting(1.0, Float(0.01, 16.0),
                              "scale on the sky's radiance (`render.exposure` scales the image)",
                              live="uniform")
    gradient: Path | None = setting(
        "", Asset((".png",)),
        "PNG whose column 0 (top to bottom) replaces the zenith-to-horizon blend")


class SkyPass(Pass):
    name = "sky"

    def __init__(self, build: BuildContext, settings: SkySettings) -> None:
        self.settings = settings
        defines = {**build.depth.define, **({"SKY_GRADIENT": 1} if settings.gradient else {})}
        self.program = build.program(vertex="sky/sky.vert", fragment="sky/sky.frag",
                                     defines=defines)
        self.vao = build.res.vertex_array("sky/fullscreen", self.program)
        self.texture = None
        if settings.gradient:
            self.texture = _gradient_texture(build.res, settings.gradient)
            self.unit = build.slots.texture_unit("sky/gradient")

    def update(self, settings: SkySettings) -> bool:
        """Keys marked ``live="uniform"`` changed: they are read while drawing."""
        if settings.gradient != self.settings.gradient:
            return False
        self.settings = settings
        return True

    def render(self, frame: FrameInputs) -> None:
        s = self.settings
        self.program["u_inverse_view_projection"].write(
            frame.inverse_view_projection_relative.tobytes())
        values = {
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
            self.texture.use(self.unit)
            values["u_gradient"] = self.unit
        set_uniforms(self.program, values)
        self.vao.render(moderngl.TRIANGLES, vertices=3)


def _gradient_texture(res: Resources, path: Path) -> moderngl.Texture:
    """Column 0 of the PNG, top to bottom, as a 1-pixel-wide linear-filtered texture."""
    with Image.open(path) as img:
        rgb = np.asarray(img.convert("RGB"), dtype=np.float32)[:, :1, :] / 255.0
    column = np.ascontiguousarray(rgb[::-1].astype("f4"))  # GL rows go bottom-up
    tex = res.texture("sky/gradient", (1, column.shape[0]), 3, column.tobytes(), dtype="f4")
    tex.repeat_x = tex.repeat_y = False
    tex.filter = (moderngl.LINEAR, moderngl.LINEAR)
    return tex


SPEC = PassSpec("sky", SkySettings, SkyPass, Phase.BACKGROUND,
                extremes="noisefx.effects.sky.studies.extremes")
