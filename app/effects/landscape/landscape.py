"""The landscape pass (opaque phase): a patch grid tessellated on the GPU and displaced by 2D
fractal noise (paper section 3).

Stages (``glsl/landscape/``): the vertex shader displaces the control points (their heights
feed the edge metric and the culling box); the control shader sets one level per edge from its
projected size and drops patches outside the frustum; the evaluation shader displaces every
new vertex with the octave count its distance allows (and, with ``normal_split``, the gradient
of the normal's low octaves); the fragment shader adds the rest of the analytic gradient per
pixel and shades. Variants are compiled by ``#define`` from the
settings (turbulence or fBm, octave LOD, uniform level, culling, wireframe, counters, and
``POINT_LIGHTS`` when the scene's passes emit point lights), so only what the scene uses is
compiled. Counters (patches reaching the control shader, patches
culled, smallest and largest level) need GL 4.3 storage buffers; without them the pass draws
the same and reports none.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import moderngl
import numpy as np

from noisefx.effects.landscape.grid import (
    EDGE_COARSE,
    EDGE_FINE,
    grid_centre,
    patch_points,
    ring_centres,
    ring_patches_of,
    ring_points,
)
from noisefx.effects.landscape.settings import LandscapeSettings
from noisefx.effects.landscape.twin.common import height_bounds, octave_constant, split_edges
from noisefx.gl.caps import Capabilities, GLNeed
from noisefx.gl.rawgl import RawGL
from noisefx.noise.origin import octave_frequencies, origin_split
from noisefx.noise.registry import get
from noisefx.passes.api import BuildContext, FrameInputs, Pass, linear_rgb, set_uniforms
from noisefx.passes.lights import point_light_uniforms

GL_MAX_TESS_GEN_LEVEL = 0x8E7E
BREAK_OCTAVE = 5          # the octave whose frequency breaks up the material transitions
_NO_LEVEL = 0xFFFFFFFF
SPLIT_MODES = {"auto": 1, "fixed": 2}     # landscape.normal_split -> LANDSCAPE_NORMAL_SPLIT
# the counters (statistics only: without them the landscape renders the same): landscape.tesc
# is #version 410 and declares its storage block through '#extension
# GL_ARB_shader_storage_buffer_object : require', which fails to compile where the extension
# is not offered (GLSL 4.60 section 3.3), whatever the GL version; and GL 4.3 lets a driver
# offer no storage block in the tessellation control stage (its minimum is 0 in the
# tessellation limits table of the 4.3 to 4.6 core specifications)
COUNTER_NEED = GLNeed("the landscape's counters",
                      extensions=("GL_ARB_shader_storage_buffer_object",),
                      limits=(("GL_MAX_TESS_CONTROL_SHADER_STORAGE_BLOCKS", 1),))


def variant_defines(s: LandscapeSettings, counting: bool) -> dict[str, int]:
    """The ``#define`` s of the landscape's program variant for settings ``s`` (``counting``:
    the counters' storage buffer is offered), beside the noise's and the point lights'."""
    defines = {"LANDSCAPE_ABS": int(s.absolute), "LANDSCAPE_DAMPED": int(s.damped),
               "LANDSCAPE_BREAK_OCTAVE": BREAK_OCTAVE}
    for key, on in (("LANDSCAPE_OCTAVE_LOD", s.octave_lod),
                    ("LANDSCAPE_UNIFORM", s.uniform_level > 0),
                    ("LANDSCAPE_CULLING", s.culling),
                    ("LANDSCAPE_WIREFRAME", s.wireframe),
                    ("LANDSCAPE_COUNTERS", counting),
                    ("LANDSCAPE_RINGS", s.layout == "rings"),
                    ("LANDSCAPE_SHOW_NORMALS", s.show_normals)):
        if on:
            defines[key] = 1
    if s.layout == "rings":
        defines.update(LANDSCAPE_EDGE_FINE=EDGE_FINE, LANDSCAPE_EDGE_COARSE=EDGE_COARSE)
    if s.normal_split != "off" and not s.damped:
        # the damped sum's later octaves depend on the gradient summed so far: it cannot be
        # split into a per-vertex and a per-pixel part, so it draws every octave per pixel
        defines["LANDSCAPE_NORMAL_SPLIT"] = SPLIT_MODES[s.normal_split]
    defines.update(look_defines(s))
    return defines


def split_uniforms(s: LandscapeSettings, focal: float, max_level: float) -> dict[str, Any]:
    """The normal split's uniforms (``glsl/landscape/common.glsl``, ``landscape_split``): the
    fixed count, and for ``auto`` the octave-0 wavelength over ``split_triangles`` and the
    triangle edge's rule (:func:`~noisefx.effects.landscape.twin.common.split_edges`)."""
    k, lo, hi = split_edges(s, focal, max_level)
    return {"u_split_fixed": s.split_octaves, "u_split_k": s.noise.scale / s.split_triangles,
            "u_split_edge_k": k, "u_split_edge": (lo, hi)}


def draw_chunk(renderer: str, max_level: float, patches: int) -> int:
    """Patches per draw call. llvmpipe (Mesa 22.3) corrupts draws whose tessellated vertices
    can exceed ~2^16 (holes and stray screen-filling triangles at levels >= ~32, measured in
    tests/test_landscape.py; 16 patches per call at level 64 were clean): there the grid is
    drawn in chunks of at most 2^16 / (max_level + 1)^2 patches. Other drivers: one call."""
    if "llvmpipe" not in str(renderer):
        return patches
    return max(1, min(patches, 65536 // int(max_level + 1.0) ** 2))


def look_defines(s: LandscapeSettings) -> dict[str, int]:
    """The defines of the soft shadows and the aerial perspective (none when both are off: the
    shader is the one without them)."""
    defines: dict[str, int] = {}
    if s.shadows.on:
        defines.update(LANDSCAPE_SHADOWS=1, LANDSCAPE_SHADOW_STEPS=s.shadows.steps)
    if s.aerial.on:
        defines["LANDSCAPE_AERIAL"] = 1
    return defines


def shadow_bias(s: LandscapeSettings, weights: Sequence[float]) -> float:
    """Metres the octaves the shadow march drops can raise the terrain at most (the highest
    full sum less the highest marched one): an occluder counts only once it rises that far
    above the ray, so the detail the march does not see never shadows a lit facet."""
    marched = min(s.shadows.octaves, s.octaves)
    full = height_bounds(weights, s.octaves, s.absolute)[1]
    return s.height_scale * (full - height_bounds(weights, marched, s.absolute)[1])


def look_uniforms(s: LandscapeSettings, frame: FrameInputs, weights: Sequence[float],
                  height_hi: float) -> dict[str, Any]:
    """The shadows' and the aerial perspective's uniforms (``weights``: the octaves' weights;
    ``height_hi``: the terrain's upper bound, metres, where the shadow ray stops)."""
    sh, air = s.shadows, s.aerial
    distance = sh.distance if sh.distance is not None else s.noise.scale
    steps = max(sh.steps - 1, 1)
    growth = max(distance / sh.start, 1.0) ** (1.0 / steps)
    tint = air.color if air.color is not None else frame.light_color
    return {"u_shadow_octaves": min(sh.octaves, s.octaves), "u_shadow_softness": sh.softness,
            "u_shadow_start": sh.start, "u_shadow_growth": growth, "u_shadow_top": height_hi,
            "u_shadow_bias": shadow_bias(s, weights) if sh.on else 0.0,
            "u_aerial_color": linear_rgb(tint), "u_aerial_strength": air.strength,
            "u_aerial_power": air.power}


class LandscapePass(Pass):
    name = "landscape"

    def __init__(self, build: BuildContext, settings: LandscapeSettings) -> None:
        s = self.settings = settings
        self.noise = build.noise
        self.fn = get(s.noise.function)
        self.params = s.noise.params(build.seed, octaves=s.octaves)
        ctx = build.ctx
        raw = RawGL.of(ctx)
        gl_max = raw.integer(GL_MAX_TESS_GEN_LEVEL, 64) if raw is not None else 64
        self.max_level = float(min(s.max_level, gl_max))
        self.counting = COUNTER_NEED.unmet(Capabilities.of(ctx)) is None
        defines: dict[str, int] = {**build.noise.defines(self.params, origin=True),
                                   **variant_defines(s, self.counting)}
        self.point_lights = build.services.point_lights
        if self.point_lights > 0:        # none in the scene: no light code, as before
            defines["POINT_LIGHTS"] = self.point_lights
        self.program = build.program(
            vertex="landscape/landscape.vert", tess_control="landscape/landscape.tesc",
            tess_evaluation="landscape/landscape.tese",
            geometry="landscape/wire.geom" if s.wireframe else None,
            fragment="landscape/landscape.frag", defines=defines)
        self._rings_key: bytes | None = None
        if s.layout == "rings":
            n = s.ring_patches
            self.patch_count = n * n + (s.rings - 1) * (n * n - (n // 2) ** 2)
            self.vbo = build.res.buffer("landscape/rings", reserve=self.patch_count * 64)
            self.vao = build.res.vertex_array("landscape/rings", self.program,
                                              [(self.vbo, "4i", "in_cell")])
        else:
            corners, indices = patch_points(s.patches, s.patch_size)
            self.vbo = build.res.buffer("landscape/corners", corners.tobytes())
            self.ibo = build.res.buffer("landscape/patches", indices.tobytes())
            self.vao = build.res.vertex_array("landscape/grid", self.program,
                                              [(self.vbo, "2f", "in_local")],
                                              index_buffer=self.ibo, index_element_size=4)
            self.patch_count = s.patches ** 2
        self.chunk = draw_chunk(ctx.info.get("GL_RENDERER", ""), self.max_level,
                                self.patch_count)
        self.counter_buffer = None
        if self.counting:
            self.counter_buffer = build.res.buffer("landscape/counters", reserve=16)
            self.counter_binding = build.slots.storage_binding("landscape/counters")
        lo, hi = height_bounds(self.params.weights, s.octaves, s.absolute)
        self.height_lo, self.height_hi = s.height_scale * lo, s.height_scale * hi
        lac = self.params.lacunarity          # the value the NoiseOctaves block carries
        self.break_freq = float(octave_frequencies(lac, BREAK_OCTAVE + 1)[-1])
        self.inv_log2_lac = 1.0 / math.log2(lac)
        self._counted = False

    # -- per frame -----------------------------------------------------------------------------

    def uniforms(self, frame: FrameInputs) -> tuple[dict[str, Any], np.ndarray]:
        """The values every stage reads (camera-relative) and the grid centre (float64 xz,
        the noise origin: split per octave by the noise bindings)."""
        s, cam = self.settings, frame.camera
        focal = frame.focal_px
        cam_xz = frame.camera_position[[0, 2]]
        centre = (self._rings(cam_xz) if s.layout == "rings"
                  else grid_centre(cam_xz, s.patch_size))
        cam_y = float(frame.camera_position[1])
        scale = s.noise.scale
        return {
            "u_grid_offset": tuple((centre - cam_xz).astype(np.float32)),
            "u_camera_height": cam_y,
            "u_height_mid": 0.5 * (self.height_lo + self.height_hi),
            "u_height_scale": s.height_scale,
            "u_inv_noise_scale": 1.0 / scale,
            "u_octaves": s.octaves,
            "u_min_octaves": s.min_octaves,
            "u_inv_log2_lac": self.inv_log2_lac,
            "u_octave_k": octave_constant(scale, focal, s.octave_px),
            "u_normal_k": octave_constant(scale, focal, s.normal_px),
            "u_focal_px": focal,
            "u_target_px": s.target_px,
            "u_max_level": self.max_level,
            "u_uniform_level": float(s.uniform_level),
            "u_height_lo": self.height_lo - cam_y,
            "u_height_hi": self.height_hi - cam_y,
            "u_near": cam.near,
            "u_far": cam.far,
            "u_patch_size": s.patch_size,
            "u_sun_direction": frame.light_direction,
            "u_sun_color": tuple(c * frame.light_intensity
                                 for c in linear_rgb(frame.light_color)),
            "u_ambient": frame.ambient,
            "u_fog_color": linear_rgb(s.fog_color),
            "u_fog_end": s.fog_end,
            "u_grass": linear_rgb(s.grass),
            "u_rock": linear_rgb(s.rock),
            "u_snow": linear_rgb(s.snow),
            "u_rock_slope": s.rock_slope,
            "u_snow_line": s.snow_line,
            "u_break_freq": self.break_freq,
            **split_uniforms(s, focal, self.max_level),
            **look_uniforms(s, frame, self.params.weights, self.height_hi),
        }, centre

    def _rings(self, cam_xz: np.ndarray) -> np.ndarray:
        """Lay the rings out around the camera (again only when a ring's centre moved) and
        return their origin, metres (float64: the noise origin, like the grid's centre)."""
        s = self.settings
        centres = ring_centres(cam_xz, s.patch_size, s.rings)
        origin = centres[-1]
        key = centres.tobytes()
        if key != self._rings_key:
            patches = ring_patches_of(centres, s.ring_patches, origin, cam_xz / s.patch_size)
            self.vbo.write(ring_points(patches).tobytes())
            self._rings_key = key
        return origin.astype(np.float64) * s.patch_size

    def update(self, settings: LandscapeSettings) -> bool:
        """Keys marked ``live="uniform"`` changed: :meth:`uniforms` reads them every frame."""
        self.settings = settings
        return True

    def render(self, frame: FrameInputs) -> None:
        values, centre = self.uniforms(frame)
        if self.point_lights > 0:
            values.update(point_light_uniforms(frame.point_lights, frame.camera_position,
                                               self.point_lights))
        prog = self.program
        set_uniforms(prog, values)
        prog["u_view_projection"].write(frame.view_projection_relative.tobytes())
        split = origin_split(self.fn, centre / self.settings.noise.scale, self.params.hash,
                             self.params.lacunarity)
        self.noise.bind(prog, self.fn, self.params, split)
        if self.counter_buffer is not None:
            # the zeros wait for the last frame's atomics (BUFFER_UPDATE_BARRIER_BIT: OpenGL
            # 4.6 core, 7.13.2 Shader Memory Access Synchronization)
            prog.ctx.memory_barrier(moderngl.BUFFER_UPDATE_BARRIER_BIT)
            self.counter_buffer.write(np.array([0, 0, 0, _NO_LEVEL], dtype=np.uint32).tobytes())
            self.counter_buffer.bind_to_storage_buffer(self.counter_binding)
            self._counted = True
        ctx = prog.ctx
        ctx.patch_vertices = 4
        for first in range(0, self.patch_count, self.chunk):
            count = min(self.chunk, self.patch_count - first)
            self.vao.render(moderngl.PATCHES, vertices=4 * count, first=4 * first)

    def counters(self) -> dict[str, float]:
        """Patches drawn and culled and the level range of the last frame (GL 4.3+)."""
        out: dict[str, float] = {"patches": float(self.patch_count)}
        if self.counter_buffer is None or not self._counted:
            return out
        # the control shader's atomics are shader writes: the read-back must see them
        # (BUFFER_UPDATE_BARRIER_BIT, OpenGL 4.6 core, 7.13.2 Shader Memory Access
        # Synchronization)
        self.program.ctx.memory_barrier(moderngl.BUFFER_UPDATE_BARRIER_BIT)
        patches, culled, top, bottom = np.frombuffer(self.counter_buffer.read(), np.uint32)
        out.update(patches_shaded=float(patches), patches_culled=float(culled),
                   max_level=float(top) / 1000.0,
                   min_level=float(bottom) / 1000.0 if bottom != _NO_LEVEL else math.nan)
        return out
