"""The particles' voxel render path (``render = "voxels"``, paper section 5): "particle system
can be further voxelized in order to use ray marching to render this particle system".

Each frame, :class:`VoxelRenderer`:

1. **splats** the current state buffer (bound as a storage buffer) into a grid of
   ``voxel_cells`` over the fluid's box (``fluid.lo`` .. ``fluid.hi``, simulation coordinates):
   a compute shader (``glsl/particles/voxel_splat.comp``) adds each live particle's mass (one
   fixed-point :attr:`unit`) to the 8 voxels around it with trilinear weights; its colour (the
   emitter's fading to ``smoke`` with age / life, as the sprites) is kept as how much of the
   mass is which emitter colour and how much smoke (a voxel holds one sum per distinct
   emitter colour + the smoke's: 2 atomics per voxel, half of an rgb splat's). Integer
   ``atomicAdd`` into a storage buffer: exact, order-independent sums (bit-identical frames);
   the shares are split in integers so they sum to the unit exactly. It also records the
   range of voxels touched;
2. **resolves** that range (+ 2 voxels; an indirect dispatch sized on the GPU) into an
   RGBA32F 3D texture (sigma * colour, sigma; sigma = mass x ``voxel_density`` / voxel
   volume, 1/m), zeroes the sums for the next frame and marks the 4^3-voxel bricks whose
   samples can see density;
3. **marches** it: the touched voxels' box is rasterized by its back faces (front culled, so
   also with the camera inside) and ``glsl/particles/voxel_march.frag`` integrates
   emission-absorption exactly per step like the fire (``glsl/fire/march.glsl``), one jittered
   trilinear sample per step of one voxel, clipped by the depth copy (last step shortened onto
   the surface), skipping the samples in unmarked bricks (the image does not change); out
   premultiplied (L, 1 - T) in linear HDR, L = ``voxel_emission`` x colour x (1 - e^-tau)
   weighted by the transmittance.

Positions are camera-relative: the grid corner's offset from the camera and the camera in grid
coordinates are float64 differences on the CPU. Particles outside the grid add nothing.
"""

from __future__ import annotations

import math
from typing import Any

import moderngl
import numpy as np

from noisefx.effects.particles.limits import (
    GLSL_DEFINES,
    MAX_EMITTERS,
    SPLAT_GROUP,
    VOXEL_BRICK,
    VOXEL_IMAGES,
)
from noisefx.passes.api import BuildContext, FrameInputs, set_uniforms
from noisefx.passes.transform import cube_corners

MAX_GROUPS = 65535             # per dispatch dimension (GL minimum)
MAX_UNIT = 1 << 16             # the finest fixed-point mass of one particle
VOLUME_IMAGE = VOXEL_IMAGES["VOLUME"]    # image units during the resolve (limits.py)
BRICK_IMAGE = VOXEL_IMAGES["BRICKS"]
BRICK = VOXEL_BRICK            # voxels per edge of an occupancy brick (the march's skipping)
STEP_VOXELS = 1.0              # march step / the smallest voxel edge
EMPTY_BOUNDS = np.array([0xFFFFFFFF] * 3 + [0] * 5, dtype=np.uint32)   # min > max: nothing


def mass_unit(count: int) -> int:
    """One particle's mass in fixed point: the largest power of two <= MAX_UNIT with
    ``count * unit < 2**32``, so no voxel's 32-bit sum can overflow even with every particle
    in it (count <= 2M gives >= 2048: weights to 1/2048)."""
    unit = MAX_UNIT
    while unit > 1 and count * unit >= 1 << 32:
        unit //= 2
    return unit


def split_shares(unit: int, frac: np.ndarray) -> np.ndarray:
    """The integer shares of the 8 voxels around a particle at fractional position ``frac``
    (x, y, z in [0, 1)) as the splat kernel makes them: split along x, then y, then z, each
    ``m1 = round(f m), m0 = m - m1``. Returns (2, 2, 2) indexed [x][y][z] (float32 rounding as
    on the GPU)."""
    f = np.asarray(frac, dtype=np.float32)

    def split(m: int, fi: np.float32) -> tuple[int, int]:
        m1 = min(int(np.floor(np.float32(fi * np.float32(m)) + np.float32(0.5))), m)
        return m - m1, m1

    out = np.zeros((2, 2, 2), dtype=np.int64)
    for x, mx in enumerate(split(unit, f[0])):
        for y, my in enumerate(split(mx, f[1])):
            out[x, y] = split(my, f[2])
    return out


class VoxelRenderer:
    """Splat, resolve and march the particle pool of ``sim`` (a ParticleSimulation: its
    ``buffers``, ``current``, ``origin`` and ``layout``) with ``settings`` (ParticlesSettings:
    ``count``, ``emitters``, ``smoke``, ``fluid.lo``/``hi`` and the ``voxel_*`` keys)."""

    def __init__(self, build: BuildContext, settings: Any, sim: Any) -> None:
        self.settings, self.sim, self.ctx = settings, sim, build.ctx
        s = settings
        self.cells = tuple(int(n) for n in s.voxel_cells)
        self.lo = np.asarray(s.fluid.lo, dtype=np.float64)
        self.hi = np.asarray(s.fluid.hi, dtype=np.float64)
        self.h = (self.hi - self.lo) / np.asarray(self.cells, dtype=np.float64)
        self.density = float(s.voxel_density)
        self.emission = float(s.voxel_emission)
        self.unit = mass_unit(s.count)
        self._channels(s)
        self._programs(build)
        self._buffers(build)
        self._bindings(build)
        self._static_uniforms()

    def _channels(self, s: Any) -> None:
        """The sums' channels: one per distinct emitter colour, then the smoke's."""
        self.channel_colors: list[tuple[float, float, float]] = []
        channel = []
        for e in s.emitters:
            rgb = tuple(float(c) for c in e.color)
            if rgb not in self.channel_colors:
                self.channel_colors.append(rgb)
            channel.append(self.channel_colors.index(rgb))
        self.emitter_channel = tuple(channel)
        self.channel_colors.append(tuple(float(c) for c in s.smoke))

    def _programs(self, build: BuildContext) -> None:
        """The splat's four kernels and the march (the layouts - work groups, VOXEL_BRICK,
        image units - come with GLSL_DEFINES)."""
        self.splat_shader = build.compute("particles/voxel_splat.comp", GLSL_DEFINES)
        self.dispatch_shader = build.compute("particles/voxel_splat.comp",
                                             {**GLSL_DEFINES, "VOXEL_DISPATCH": 1})
        self.bricks_shader = build.compute("particles/voxel_splat.comp",
                                           {**GLSL_DEFINES, "VOXEL_BRICKS": 1})
        self.resolve_shader = build.compute("particles/voxel_splat.comp",
                                            {**GLSL_DEFINES, "VOXEL_RESOLVE": 1})
        self.program = build.program(vertex="particles/voxel_march.vert",
                                     fragment="particles/voxel_march.frag",
                                     defines={**build.depth.define, **GLSL_DEFINES})

    def _buffers(self, build: BuildContext) -> None:
        """The sums, the bounds, the indirect dispatch, the volume and its bricks, the box."""
        name, voxels = build.name, int(np.prod(self.cells))
        self.accum = build.res.buffer(f"{name}/voxel_accum",
                                      bytes(4 * len(self.channel_colors) * voxels))
        self.bounds = build.res.buffer(f"{name}/voxel_bounds", EMPTY_BOUNDS.tobytes())
        self.groups = build.res.buffer(f"{name}/voxel_dispatch", bytes(24))
        self.volume = build.res.texture3d(f"{name}/voxel_volume", self.cells, 4, dtype="f4")
        self.volume.filter = (moderngl.LINEAR, moderngl.LINEAR)
        self.volume.repeat_x = self.volume.repeat_y = self.volume.repeat_z = False
        self.brick_cells = tuple(-(-n // BRICK) for n in self.cells)
        self.bricks = build.res.texture3d(f"{name}/voxel_bricks", self.brick_cells, 1,
                                          bytes(int(np.prod(self.brick_cells))), dtype="u1")
        self.bricks.filter = (moderngl.NEAREST, moderngl.NEAREST)
        self.vbo = build.res.buffer(f"{name}/voxel_box", cube_corners().tobytes())
        self.vao = build.res.vertex_array(f"{name}/voxel_march", self.program,
                                          [(self.vbo, "3f", "in_corner")])

    def _bindings(self, build: BuildContext) -> None:
        """Storage and uniform binding points and texture units, set on every block."""
        name = build.name
        self.state_binding = build.slots.storage_binding(f"{name}/voxel_state")
        self.accum_binding = build.slots.storage_binding(f"{name}/voxel_accum")
        self.bounds_binding = build.slots.storage_binding(f"{name}/voxel_bounds")
        self.groups_binding = build.slots.storage_binding(f"{name}/voxel_dispatch")
        self.box_binding = build.slots.uniform_binding(f"{name}/voxel_box")
        self.volume_unit = build.slots.texture_unit(f"{name}/voxel_volume")
        self.bricks_unit = build.slots.texture_unit(f"{name}/voxel_bricks")
        self.depth_unit = build.slots.texture_unit(f"{name}/depth_copy")
        for shader, blocks in ((self.splat_shader, {"VoxelState": self.state_binding,
                                                    "VoxelAccum": self.accum_binding,
                                                    "VoxelBounds": self.bounds_binding}),
                               (self.dispatch_shader, {"VoxelBounds": self.bounds_binding,
                                                       "VoxelDispatch": self.groups_binding}),
                               (self.bricks_shader, {"VoxelBounds": self.bounds_binding}),
                               (self.resolve_shader, {"VoxelAccum": self.accum_binding,
                                                      "VoxelBounds": self.bounds_binding}),
                               (self.program, {"VoxelBox": self.box_binding})):
            for block, binding in blocks.items():
                shader[block].binding = binding

    def _static_uniforms(self) -> None:
        s, lay = self.settings, self.sim.layout
        n = len(s.emitters)
        cells = tuple(int(c) for c in self.cells)
        set_uniforms(self.splat_shader, {
            "u_cells": cells, "u_channels": len(self.channel_colors), "u_count": int(s.count),
            "u_lo": tuple(float(v) for v in self.lo),
            "u_inv_h": tuple(float(v) for v in 1.0 / self.h), "u_unit": self.unit,
            "u_emitter_count": n,
            "u_emitter_first": list(lay.first) + [0] * (MAX_EMITTERS - len(lay.first)),
            "u_emitter_channel": list(self.emitter_channel) + [0] * (MAX_EMITTERS - n),
        })
        colors = self.channel_colors + [(0.0, 0.0, 0.0)] * (MAX_EMITTERS + 1
                                                            - len(self.channel_colors))
        set_uniforms(self.dispatch_shader, {"u_cells": cells})
        set_uniforms(self.bricks_shader, {"u_cells": cells})
        set_uniforms(self.resolve_shader, {
            "u_cells": cells, "u_channels": len(self.channel_colors),
            "u_channel_color": np.array(colors, dtype=np.float32),
            "u_sigma_per_unit": self.sigma_per_particle / self.unit,
        })
        set_uniforms(self.program, {
            "u_h": tuple(float(v) for v in self.h), "u_cells": tuple(float(c) for c in cells),
            "u_inv_h": tuple(float(v) for v in 1.0 / self.h),
            "u_inv_cells": tuple(1.0 / c for c in cells),
            "u_step": STEP_VOXELS * float(self.h.min()), "u_emission": self.emission,
        })

    @property
    def sigma_per_particle(self) -> float:
        """Extinction (1/m) one particle adds to the voxel it sits at the centre of."""
        return self.density / float(np.prod(self.h))

    # -- the three stages ------------------------------------------------------------------------

    def splat(self) -> None:
        """Add the current pool into the sums (and the touched range into the bounds)."""
        count = int(self.settings.count)
        groups = math.ceil(count / SPLAT_GROUP)
        gy = math.ceil(groups / MAX_GROUPS)
        gx = math.ceil(groups / gy)
        self.splat_shader["u_row"].value = gx * SPLAT_GROUP
        self.sim.buffers[self.sim.current].bind_to_storage_buffer(self.state_binding)
        self.accum.bind_to_storage_buffer(self.accum_binding)
        self.bounds.bind_to_storage_buffer(self.bounds_binding)
        self.splat_shader.run(gx, gy, 1)
        self.ctx.memory_barrier()

    def resolve(self) -> None:
        """Sums -> the volume texture over the touched voxels (+ a margin; an indirect
        dispatch sized on the GPU, no read-back); the sums are zeroed for the next frame."""
        self.bounds.bind_to_storage_buffer(self.bounds_binding)
        self.groups.bind_to_storage_buffer(self.groups_binding)
        self.dispatch_shader.run(1, 1, 1)
        self.ctx.memory_barrier()
        self.bricks.bind_to_image(BRICK_IMAGE, read=False, write=True)
        self.bricks_shader.run_indirect(self.groups, 12)
        self.ctx.memory_barrier()
        self.accum.bind_to_storage_buffer(self.accum_binding)
        self.volume.bind_to_image(VOLUME_IMAGE, read=False, write=True)
        self.resolve_shader.run_indirect(self.groups, 0)
        self.ctx.memory_barrier()

    def march(self, frame: FrameInputs) -> None:
        """Draw the touched box's back faces, marching the volume; then forget the bounds."""
        prog = self.program
        prog["u_view_projection"].write(frame.view_projection_relative.tobytes())
        forward = -np.asarray(frame.view_relative, dtype=np.float64)[:3, 2]
        corner = np.asarray(self.sim.origin, dtype=np.float64) + self.lo
        frame.targets.depth_copy.use(self.depth_unit)
        self.volume.use(self.volume_unit)
        self.bricks.use(self.bricks_unit)
        self.bounds.bind_to_uniform_block(self.box_binding)
        set_uniforms(prog, {
            "u_offset": tuple(float(v) for v in frame.relative(corner)),
            "u_camera_grid": tuple(float(v) for v in
                                   ((frame.camera_position - corner) / self.h)),
            "u_forward": tuple(float(v) for v in forward / np.linalg.norm(forward)),
            "u_volume": self.volume_unit, "u_bricks": self.bricks_unit,
            "u_depth_copy": self.depth_unit,
            "u_depth_near": frame.camera.near, "u_depth_far": frame.camera.far,
        })
        self.vao.render(moderngl.TRIANGLES)
        self.bounds.write(EMPTY_BOUNDS.tobytes())

    def render(self, frame: FrameInputs) -> None:
        self.splat()
        self.resolve()
        self.march(frame)

    # -- reading back (tests, tools) -------------------------------------------------------------

    def sums(self) -> np.ndarray:
        """The fixed-point sums as uint32 (nz, ny, nx, channels): the mass of each distinct
        emitter colour, then the smoke's; their total is the voxel's mass (zero after a
        resolve)."""
        nx, ny, nz = self.cells
        return np.frombuffer(self.accum.read(), dtype=np.uint32) \
            .reshape(nz, ny, nx, len(self.channel_colors)).copy()

    def touched(self) -> tuple[tuple[int, ...], tuple[int, ...]]:
        """The touched voxel range (min xyz, max xyz) since the last march."""
        b = np.frombuffer(self.bounds.read(), dtype=np.uint32)
        return tuple(int(v) for v in b[:3]), tuple(int(v) for v in b[4:7])

    def volume_array(self) -> np.ndarray:
        """The resolved volume as float32 (nz, ny, nx, 4): sigma * colour, sigma (1/m); only
        the voxels within 2 of the last touched range are this frame's."""
        nx, ny, nz = self.cells
        return np.frombuffer(self.volume.read(), dtype=np.float32).reshape(nz, ny, nx, 4).copy()

    def clear(self) -> None:
        """Zero the sums and the bounds (the state after a resolve and a march)."""
        self.accum.write(bytes(self.accum.size))
        self.bounds.write(EMPTY_BOUNDS.tobytes())
