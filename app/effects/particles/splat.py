"""The particles' sprites by a compute splat (``render = "sprites"``, ``sprites = "splat"``).

llvmpipe's time to draw 200,000 GL points does not depend on their shader; a compute kernel
with one invocation per particle draws the same sprites in less. Each frame,
:class:`SpriteSplat`:

1. **splats** the current state buffer (bound as a storage buffer) with
   ``glsl/particles/sprite_splat.comp``: every live particle in the clip volume covers the
   pixels the GL point would (the same diameter, clamp(``size`` x focal / w, 1, 64) px, the
   same (1 - r^2)^2 falloff and colour by age: ``glsl/particles/sprite.glsl`` is shared with
   the points), each pixel depth-tested against the opaque depth copy, and adds colour x
   weight in fixed point to the pixel's three 32-bit sums by ``atomicAdd``: exact and
   order-independent, so a frame is bit-identical whatever the order. A sprite whose pixel box
   exceeds :data:`~noisefx.effects.particles.limits.SPRITE_TILE` pixels on a side goes to a
   list that a second, indirect dispatch draws with one work group per sprite;
2. **resolves** the sums into the HDR target (``glsl/particles/sprite_resolve.frag`` with the
   pass's additive blend, over the box of pixels the sprites covered, which the splat keeps:
   ``sprite_resolve.vert`` reads it as a uniform block, no read-back) and zeroes them.

The points add each fragment into the RGBA16F target, rounding the sum to float16 after every
one; the splat rounds once, at the resolve, so dense pixels differ by that rounding (measured in
``tests/test_particles_splat.py``).
"""

from __future__ import annotations

import math
from typing import Any

import moderngl
import numpy as np

from noisefx.effects.particles.limits import (
    GLSL_DEFINES,
    MAX_EMITTERS,
    SPRITE_GROUP,
    SPRITE_MAX_SCALE,
    SPRITE_WORDS,
)
from noisefx.effects.particles.look import (
    frame_light_uniforms,
    light_bound,
    look_defines,
    look_uniforms,
)
from noisefx.passes.api import BuildContext, FrameInputs, set_uniforms

MAX_GROUPS = 65535             # per dispatch dimension (GL minimum)
EMPTY_TILES = np.array([0, 1, 1, 0], dtype=np.uint32).tobytes()
EMPTY_BOUNDS = np.array([0xFFFFFFFF] * 4 + [0] * 4, dtype=np.uint32).tobytes()  # lo > hi


def fixed_scale(count: int, brightness: float, colors: Any) -> float:
    """The fixed-point scale of the sums (units per unit of linear HDR): the largest power of
    two <= SPRITE_MAX_SCALE for which no pixel's 32-bit sum can overflow even with every
    particle on it at full weight, each rounded up (``count * (bound * scale + 1) < 2**32``;
    ``bound`` = brightness x the largest channel of the emitters' and smoke colours, the most
    one sprite adds to a channel)."""
    bound = float(brightness) * max((float(c) for rgb in colors for c in rgb), default=0.0)
    limit = (2.0 ** 32 - 1.0) / max(int(count), 1) - 1.0
    if bound <= 0.0:
        return float(SPRITE_MAX_SCALE)
    if limit <= 0.0:
        raise ValueError(f"{count} particles overflow the sprite splat's 32-bit sums")
    return float(min(2.0 ** math.floor(math.log2(limit / bound)), SPRITE_MAX_SCALE))


class SpriteSplat:
    """Splat and resolve the particle pool of ``sim`` (a ParticleSimulation: its ``buffers``,
    ``current``, ``origin`` and ``layout``) as sprites with ``settings`` (ParticlesSettings:
    ``count``, ``emitters``, ``smoke``, ``size``, ``brightness``)."""

    def __init__(self, build: BuildContext, settings: Any, sim: Any) -> None:
        self.sim, self.ctx, self.res = sim, build.ctx, build.res
        self.name = name = build.name
        self.point_lights = build.services.point_lights
        defines = {**GLSL_DEFINES, **build.depth.define,
                   **look_defines(settings, self.point_lights)}
        self.splat_shader = build.compute("particles/sprite_splat.comp", defines)
        self.tiled_shader = build.compute("particles/sprite_splat.comp",
                                          {**defines, "SPRITE_SPLAT_TILED": 1})
        self.resolve = build.program(vertex="particles/sprite_resolve.vert",
                                     fragment="particles/sprite_resolve.frag",
                                     defines=GLSL_DEFINES)
        self.vao = build.res.vertex_array(f"{name}/splat_resolve", self.resolve)
        self.count = int(settings.count)
        # one dispatch row: the largest pool (MAX_COUNT) needs 31,250 groups, fewer than
        # MAX_GROUPS (tests/test_particles_splat.py checks it)
        # the tile list's indirect dispatch, its length and room for every particle
        self.tiles = build.res.buffer(f"{name}/splat_tiles", EMPTY_TILES + bytes(4 * self.count))
        self.bounds = build.res.buffer(f"{name}/splat_bounds", EMPTY_BOUNDS)
        self.accum: moderngl.Buffer | None = None
        self.size = (0, 0)
        self.state_binding = build.slots.storage_binding(f"{name}/splat_state")
        self.accum_binding = build.slots.storage_binding(f"{name}/splat_accum")
        self.tiles_binding = build.slots.storage_binding(f"{name}/splat_tiles")
        self.bounds_binding = build.slots.storage_binding(f"{name}/splat_bounds")
        self.box_binding = build.slots.uniform_binding(f"{name}/splat_box")
        self.depth_unit = build.slots.texture_unit(f"{name}/depth_copy")
        for shader in (self.splat_shader, self.tiled_shader):
            shader["SpriteState"].binding = self.state_binding
            shader["SpriteAccum"].binding = self.accum_binding
            shader["SpriteTiles"].binding = self.tiles_binding
        self.splat_shader["SpriteBounds"].binding = self.bounds_binding
        self.resolve["SpriteAccum"].binding = self.accum_binding
        self.resolve["SpriteBox"].binding = self.box_binding
        self.update(settings)
        if build.targets is not None:
            self._accum_for(build.targets.size)

    def update(self, settings: Any) -> None:
        """Take ``settings``' sprite keys (colours, size, brightness; the scale follows)."""
        self.settings = s = settings
        lay = self.sim.layout
        colors = [tuple(e.color) for e in s.emitters]
        self.scale = fixed_scale(s.count, s.brightness,
                                 [*colors, tuple(s.smoke), *light_bound(s)])
        colors += [(0.0, 0.0, 0.0)] * (MAX_EMITTERS - len(colors))
        values = {
            "u_emitter_count": len(s.emitters),
            "u_emitter_first": list(lay.first) + [0] * (MAX_EMITTERS - len(lay.first)),
            "u_emitter_color": np.array(colors, dtype=np.float32),
            "u_smoke": tuple(s.smoke), "u_brightness": s.brightness,
            "u_count": self.count, "u_scale": self.scale, "u_max_groups": MAX_GROUPS,
            "u_depth_copy": self.depth_unit, **look_uniforms(s),
        }
        set_uniforms(self.splat_shader, values)
        set_uniforms(self.tiled_shader, values)
        set_uniforms(self.resolve, {"u_inv_scale": 1.0 / self.scale})

    def _accum_for(self, size: tuple[int, int]) -> moderngl.Buffer:
        """The sums for a target of ``size`` (zeroed; made again when the size changes)."""
        size = (int(size[0]), int(size[1]))
        if self.accum is None or size != self.size:
            if self.accum is not None:
                self.res.release_objects([self.accum])
            self.accum = self.res.buffer(f"{self.name}/splat_accum",
                                         bytes(4 * SPRITE_WORDS * size[0] * size[1]))
            self.size = size
        return self.accum

    # -- the two stages --------------------------------------------------------------------------

    def splat(self, frame: FrameInputs) -> None:
        """Add the current pool's sprites into the sums (tests the depth copy)."""
        accum = self._accum_for(frame.size)
        frame.targets.fbo.use()       # a released buffer may have unbound the scene's target
        values = {"u_offset": tuple(float(v) for v in frame.relative(self.sim.origin)),
                  "u_size_px": float(self.settings.size * frame.focal_px),
                  "u_size": tuple(int(v) for v in frame.size),
                  **frame_light_uniforms(self.settings, frame, self.point_lights)}
        vp = frame.view_projection_relative.tobytes()
        for shader in (self.splat_shader, self.tiled_shader):
            shader["u_view_projection"].write(vp)
            set_uniforms(shader, values)
        frame.targets.depth_copy.use(self.depth_unit)
        self.sim.buffers[self.sim.current].bind_to_storage_buffer(self.state_binding)
        accum.bind_to_storage_buffer(self.accum_binding)
        self.tiles.write(EMPTY_TILES)
        self.tiles.bind_to_storage_buffer(self.tiles_binding)
        self.bounds.write(EMPTY_BOUNDS)
        self.bounds.bind_to_storage_buffer(self.bounds_binding)
        self.splat_shader.run(math.ceil(self.count / SPRITE_GROUP), 1, 1)
        self.ctx.memory_barrier()
        self.tiled_shader.run_indirect(self.tiles, 0)
        self.ctx.memory_barrier()

    def add(self, frame: FrameInputs) -> None:
        """The sums into the bound HDR target (additive blend: the pass's state), zeroed."""
        accum = self._accum_for(frame.size)
        accum.bind_to_storage_buffer(self.accum_binding)
        self.bounds.bind_to_uniform_block(self.box_binding)
        self.resolve["u_width"].value = int(frame.size[0])
        self.resolve["u_target"].value = tuple(float(v) for v in frame.size)
        self.vao.render(moderngl.TRIANGLES, vertices=6)
        self.ctx.memory_barrier()

    def render(self, frame: FrameInputs) -> None:
        self.splat(frame)
        self.add(frame)

    # -- reading back (tests, statistics) --------------------------------------------------------

    def tiled(self) -> int:
        """How many sprites of the last splat the tiled kernel drew."""
        return int(np.frombuffer(self.tiles.read(4, offset=12), dtype=np.uint32)[0])

    def sums(self) -> np.ndarray:
        """The fixed-point sums as uint32 (height, width, 3), row 0 = the bottom row (zero
        after a resolve)."""
        w, h = self.size
        assert self.accum is not None
        return np.frombuffer(self.accum.read(), dtype=np.uint32).reshape(h, w, 3).copy()
