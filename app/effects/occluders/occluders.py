"""The occluders pass (opaque phase): spheres, boxes and capsules ray cast exactly.

One instanced draw: instance ``i`` rasterizes solid ``i``'s bounding box (its back faces: the
pass culls front faces, so the box still covers the screen with the camera inside it); the
fragment shader intersects the pixel's view ray with the solid analytically in its local frame,
discards misses and writes the hit's depth (``gl_FragDepth``, in the host's depth convention),
so solids intersect each other and the landscape exactly where their surfaces cross. The pass
draws with depth clamping (``GLState.depth_clamp``): the boxes are not clipped at the near and
far planes, so a box crossing the far plane still covers its pixels, and the shader discards
hits outside near..far itself. The
uniforms are those of ``glsl/lib/occluders.glsl`` (:func:`geometry.occluder_uniforms`), all
camera-relative. Shading: Lambert with the sun, a hemispheric sky light, and the scene's point
lights when something emits them (``POINT_LIGHTS``; no light code otherwise). A scene with no
solids (``occluders = []``) compiles and draws nothing.
"""

from __future__ import annotations

from typing import Any

import moderngl
import numpy as np

from noisefx.effects.occluders.settings import OccludersSettings
from noisefx.passes.api import BuildContext, FrameInputs, GLState, Pass, linear_rgb, set_uniforms
from noisefx.passes.lights import point_light_uniforms
from noisefx.passes.solids import MAX_OCCLUDERS, grounded, occluder_uniforms, solid_arrays


class OccludersPass(Pass):
    name = "occluders"
    # depth clamp: a bounding box's back faces beyond the far plane would be clipped away with
    # the pixels of a surface in front of it; the fragment shader clips the hit itself
    state = GLState(depth_test=True, depth_write=True, cull="front", depth_clamp=True)

    def __init__(self, build: BuildContext, settings: OccludersSettings) -> None:
        self.solids = solid_arrays(grounded(settings.solids, build.services.ground))
        self.count = len(self.solids)
        self.point_lights = build.services.point_lights
        self.program: moderngl.Program | None = None
        if not self.count:
            return
        defines = dict(build.depth.define)
        if self.point_lights > 0:
            defines["POINT_LIGHTS"] = self.point_lights
        self.program = build.program(vertex="occluders/occluders.vert",
                                     fragment="occluders/occluders.frag", defines=defines)
        self.vao = build.res.vertex_array("occluders/bounds", self.program)
        colors = np.zeros((MAX_OCCLUDERS, 3))
        colors[: self.count] = [linear_rgb(c) for c in self.solids.color]
        self.colors = [tuple(map(float, c)) for c in colors.astype(np.float32)]

    def uniforms(self, frame: FrameInputs) -> dict[str, Any]:
        values = occluder_uniforms(self.solids, frame.camera_position)
        values.update({
            "u_sun_direction": frame.light_direction,
            "u_sun_color": tuple(c * frame.light_intensity
                                 for c in linear_rgb(frame.light_color)),
            "u_ambient": frame.ambient,
            "u_occluder_color": self.colors,
        })
        if self.point_lights > 0:
            values.update(point_light_uniforms(frame.point_lights, frame.camera_position,
                                               self.point_lights))
        return values

    def render(self, frame: FrameInputs) -> None:
        if self.program is None:
            return
        set_uniforms(self.program, self.uniforms(frame))
        self.program["u_view_projection"].write(frame.view_projection_relative.tobytes())
        self.vao.render(moderngl.TRIANGLES, vertices=36, instances=self.count)

    def counters(self) -> dict[str, float]:
        return {"solids": float(self.count)}
