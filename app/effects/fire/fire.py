"""The fire pass (translucent phase): each unit's box is rasterized (back faces, so the camera
may be inside) and its fragment shader marches the view ray through the revolved flame
profile, offset by turbulence, integrating emission-absorption (``glsl/fire/march.glsl``).

The turbulence is the registered noise function ``fire.variant`` names (turbulence4,
flow_turbulence3 or turbulence3); one fragment entry, ``glsl/fire/fire.frag``, includes only
that function's noise (the define ``FIRE_<NAME>``), and jitter, adaptive stepping and the
additive mode are ``#define``s. Noise is evaluated at camera-relative points through the
far-origin path: per unit the CPU splits ``(camera - rise t axis) / scale`` (and ``t speed`` as
w of the 4D noise) in float64, so t = 1e6 s animates as smoothly as t = 0; flow noise's clock
is ``t speed``, wrapped in float64. Units draw back to front (by the distance of their
centres; overlapping units composite in that order, an approximation a single joint march
would avoid). Each unit with ``light > 0`` also emits a flickering point light
(:meth:`lights`): its colour is the profile's mean, its strength a turbulence twin at the
unit's centre. A unit with ``on_ground`` stands on the lowest ground under its base
(:func:`grounded_units`).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import moderngl
import numpy as np

from noisefx.effects.fire.half import HalfResolution, Rect, screen_rect
from noisefx.effects.fire.occupancy import occupancy, radius_bound
from noisefx.effects.fire.profile import load_profile, profile_stats
from noisefx.effects.fire.settings import MAX_SAMPLES, FireSettings, FireUnit
from noisefx.noise.origin import origin_split
from noisefx.noise.params import twin_kwargs
from noisefx.noise.ref_flow import wrap_time, wrap_times
from noisefx.noise.ref_fractal import exact_octave_point
from noisefx.noise.registry import NoiseFunction, get
from noisefx.passes.api import BuildContext, FrameInputs, GLState, Pass, set_uniforms
from noisefx.passes.ground import Ground, disc_offsets, lowest_ground
from noisefx.passes.lights import PointLight
from noisefx.passes.transform import cube_corners, rotation_matrix

FLICKER_SAMPLES = 64     # times averaged for the turbulence mean the flicker is relative to
LIGHT_HEIGHT = 0.35      # the light sits this far up the unit (unit heights)
ENTRY = "fire/fire.frag"


def turbulence_define(name: str) -> str:
    """The define that makes ``glsl/fire/fire.frag`` use the noise function ``name``."""
    return f"FIRE_{name.upper()}"


def grounded_units(units: Sequence[FireUnit], ground: Ground | None) -> tuple[FireUnit, ...]:
    """``units`` with every ``on_ground`` one standing on the lowest ground under its base:
    ``position.y`` is then the written height above the lowest point of the ground under its
    base disc (radius ``width x size``, turned by its ``rotation``; sampled every
    :data:`~noisefx.passes.ground.FOOTPRINT_STEP` m, its rim included): on a slope no point
    of the base has air under it, and the uphill side stands in the ground."""
    out = []
    for unit in units:
        if unit.on_ground:
            if ground is None:
                raise ValueError("on_ground needs a [landscape] section")
            x, y, z = unit.position
            base = disc_offsets(unit.radius, rotation_matrix(unit.rotation))
            h = lowest_ground(ground, unit.position, base)
            unit = dataclasses.replace(unit, position=(x, y + h, z), on_ground=False)
        out.append(unit)
    return tuple(out)


class FirePass(Pass):
    name = "fire"

    def __init__(self, build: BuildContext, settings: FireSettings) -> None:
        s = self.settings = settings
        self.noise = build.noise
        self.fn: NoiseFunction = get(s.variant)       # the turbulence (a registered function)
        self.params = s.noise.params(build.seed)     # weights, lacunarity, octaves, hash, seed
        self.units = list(grounded_units(s.drawn, build.services.ground))      # on_ground
        self.state = GLState(depth_test=False, depth_write=False, cull="front",
                             blend="premultiplied")
        self.program = None
        self.defines: dict[str, int] = {}    # what the fire's program is compiled with
        if not self.units:
            return                  # intensity 0 or no unit with a size: build nothing
        defines: dict[str, int] = {**build.noise.defines(self.params, origin=True),
                                   **build.depth.define, turbulence_define(self.fn.name): 1,
                                   "FIRE_MAX_SAMPLES": MAX_SAMPLES}
        for key, on in (("FIRE_JITTER", s.jitter), ("FIRE_ADAPTIVE", s.adaptive),
                        ("FIRE_ADDITIVE", s.integration == "additive")):
            if on:
                defines[key] = 1
        self.defines = defines
        self.program = build.program(vertex="fire/fire.vert", fragment=ENTRY, defines=defines)
        self.half = HalfResolution(build) if s.resolution == "half" else None
        self.vbo = build.res.buffer("fire/cube", cube_corners().tobytes())
        self.vao = build.res.vertex_array("fire/box", self.program,
                                          [(self.vbo, "3f", "in_corner")])
        self.depth_unit = build.slots.texture_unit("fire/depth_copy")
        self.march_depth_unit = build.slots.texture_unit("fire/march_depth")
        self.profile_unit = build.slots.texture_unit("fire/profile")
        self.occupancy_unit = build.slots.texture_unit("fire/occupancy")
        count = math.ceil(self.params.octaves)
        self.max_turbulence = float(np.abs(np.asarray(self.params.weights[:count])).sum())
        self.textures: dict[Path, tuple[moderngl.Texture, moderngl.Texture]] = {}
        self.colors: dict[Path, tuple[float, float, float]] = {}
        self.radius: dict[Path, float] = {}
        for unit in self.units:
            if unit.profile_path not in self.textures:
                self.textures[unit.profile_path] = self._profile_textures(build,
                                                                          unit.profile_path)
        self.rotations = [rotation_matrix(u.rotation) for u in self.units]
        self.box_world = self._box_world()
        self.flicker_mean = self._flicker_mean()

    def _profile_textures(self, build: BuildContext, path: Path
                          ) -> tuple[moderngl.Texture, moderngl.Texture]:
        """The profile (RGBA32F, linear filtering) and its occupancy (R32F, nearest)."""
        data = load_profile(path)
        rgb, alpha = profile_stats(data)
        self.colors[path] = tuple(float(c) * float(alpha) for c in rgb)
        self.radius[path] = radius_bound(data[..., 3])
        size = (data.shape[1], data.shape[0])
        tex = build.res.texture(f"fire/profile:{path.name}", size, 4,
                                np.ascontiguousarray(data, dtype=np.float32).tobytes(),
                                dtype="f4")
        tex.repeat_x = tex.repeat_y = False
        tex.filter = (moderngl.LINEAR, moderngl.LINEAR)
        occ = occupancy(data[..., 3], self.settings.roughness, self.max_turbulence)
        otex = build.res.texture(f"fire/occupancy:{path.name}", size, 1,
                                 np.ascontiguousarray(occ, dtype=np.float32).tobytes(),
                                 dtype="f4")
        otex.repeat_x = otex.repeat_y = False
        otex.filter = (moderngl.NEAREST, moderngl.NEAREST)
        return tex, otex

    # -- noise time and origin ---------------------------------------------------------------

    def _noise_time(self, unit: FireUnit, t: Any) -> Any:
        """Scene time(s) -> the unit's noise time (its time_offset added)."""
        return t + unit.time_offset

    def _axis_point(self, i: int, height: float) -> np.ndarray:
        """The world point ``height`` unit heights up unit ``i``'s axis (float64)."""
        unit = self.units[i]
        return np.asarray(unit.position, dtype=np.float64) \
            + self.rotations[i][:, 1] * (height * unit.size)

    def split(self, frame: FrameInputs, index: int) -> Any:
        """The far-origin split of unit ``index``'s noise: (camera - rise t axis) / scale,
        then t speed as w for the 4D noise (all float64)."""
        s, unit = self.settings, self.units[index]
        t = self._noise_time(unit, frame.time)
        axis = self.rotations[index][:, 1]
        origin = (frame.camera_position - s.rise * t * axis) / s.noise.scale
        if self.fn.dim == 4:
            origin = np.concatenate([origin, [t * s.speed]])
        return origin_split(self.fn, origin, self.params.hash, self.params.lacunarity)

    def turbulence_at(self, points: np.ndarray, unit_index: int, t: Any,
                      fn: NoiseFunction | None = None) -> np.ndarray:
        """The float64 twin of the GPU turbulence at world ``points`` (N, 3) for a unit at
        scene time ``t`` (a float, or one per point): ``fn`` (default the pass's function)
        at (point - rise t axis) / scale, with t speed as w for the 4D noise, or as the
        clock of flow noise (wrapped in float64 and rounded to float32, as the GPU is sent
        it). Each octave's coordinate is formed in float64, as the GPU's far-origin split
        does (:func:`~noisefx.noise.ref_fractal.exact_octave_point`; rounding it to float32
        would put a unit 1e4 m out on the wrong lattice points). Exact up to the GPU's
        float32 noise arithmetic (far-origin split: ~1e-6)."""
        fn = self.fn if fn is None else fn
        s, unit = self.settings, self.units[unit_index]
        pts = np.asarray(points, dtype=np.float64)
        tt = np.broadcast_to(self._noise_time(unit, np.asarray(t, dtype=np.float64)),
                             (len(pts),))[:, None]
        axis = self.rotations[unit_index][:, 1]
        p = (pts - s.rise * tt * axis) / s.noise.scale
        kwargs = twin_kwargs(fn, self.params)
        if fn.dim == 4:
            p = np.concatenate([p, tt * s.speed], axis=1)
        if "time" in fn.params:
            kwargs["time"] = wrap_times(tt[:, 0] * s.speed).astype(np.float32).astype(np.float64)
        if "octaves" in fn.params:
            kwargs["octave_point"] = exact_octave_point
        return fn.twin(p, **kwargs)

    def light_turbulence(self, points: np.ndarray, unit_index: int, t: Any) -> np.ndarray:
        """What the point lights flicker with: :meth:`turbulence_at`, except that the flow
        variant's lights follow turbulence4 (4D simplex, time as w), as they did before flow
        turbulence had a float64 twin, so existing flow scenes light exactly as before."""
        fn = get("turbulence4") if "time" in self.fn.params else self.fn
        return self.turbulence_at(points, unit_index, t, fn)

    def _flicker_mean(self) -> float:
        """The light turbulence's mean (the flicker's 1.0): over FLICKER_SAMPLES seeded points
        spread over 16 lattice units and 100 s (a spatial mean too, so a frozen fire, speed
        = rise = 0, still has a sensible one)."""
        if not self.units:
            return 1.0
        rng = np.random.default_rng(12345)
        pts = rng.uniform(-8.0, 8.0, (FLICKER_SAMPLES, 3)) * self.settings.noise.scale
        times = rng.uniform(0.0, 100.0, FLICKER_SAMPLES)
        return max(float(np.mean(self.light_turbulence(pts, 0, times))), 1e-6)

    # -- per frame -----------------------------------------------------------------------------

    def lights(self, frame: FrameInputs) -> list[PointLight]:
        """One flickering point light per unit with ``light > 0``."""
        s, out = self.settings, []
        for i, unit in enumerate(self.units):
            if unit.light <= 0.0:
                continue
            centre = self._axis_point(i, LIGHT_HEIGHT)
            n = float(self.light_turbulence(centre[None, :], i, frame.time)[0])
            flicker = max(0.0, 1.0 + s.flicker * (n / self.flicker_mean - 1.0))
            power = s.intensity * unit.intensity * unit.light * unit.size ** 2 * flicker
            color = tuple(c * power for c in self.colors[unit.profile_path])
            out.append(PointLight(tuple(centre), color, unit.radius))
        return out

    def update(self, settings: FireSettings) -> bool:
        """Keys marked ``live="uniform"`` changed: they are read while drawing, but for the
        lights' mean flicker, which follows the noise's speed and rise (computed again)."""
        if self.program is None:
            return False
        self.settings = settings
        self.flicker_mean = self._flicker_mean()
        return True

    def render(self, frame: FrameInputs) -> None:
        if self.program is None:
            return
        s, prog = self.settings, self.program
        prog["u_view_projection"].write(frame.view_projection_relative.tobytes())
        forward = -np.asarray(frame.view_relative, dtype=np.float64)[:3, 2]
        rect = self._screen_rect(frame) if self.half is not None else None
        if self.half is not None:
            self.half.begin(frame, self.depth_unit, rect).use(self.march_depth_unit)
            depth_unit = self.march_depth_unit
        else:
            frame.targets.depth_copy.use(self.depth_unit)
            depth_unit = self.depth_unit
        shift = 5.588238 * (frame.index % 64) if s.animate_jitter else 0.0
        set_uniforms(prog, {
            "u_forward": tuple(forward / np.linalg.norm(forward)),
            "u_depth_copy": depth_unit, "u_profile": self.profile_unit,
            "u_occupancy": self.occupancy_unit,
            "u_depth_near": frame.camera.near, "u_depth_far": frame.camera.far,
            "u_density": s.density, "u_roughness": s.roughness,
            "u_inv_scale": 1.0 / s.noise.scale, "u_jitter_shift": shift,
        })
        order = sorted(range(len(self.units)), key=lambda i: -self._distance(frame, i))
        for i in order:
            self._draw_unit(frame, i)
        if self.half is not None:
            self.half.finish(frame, self.depth_unit, rect)

    def _box_world(self) -> np.ndarray:
        """Every unit's box corners (8 per unit) in world space, as ``fire.vert`` places them
        (the units do not move after the build: computed once)."""
        local = np.array([(x, y, z) for x in (-1.0, 1.0) for y in (0.0, 1.0)
                          for z in (-1.0, 1.0)])
        out = []
        for unit, rot in zip(self.units, self.rotations, strict=True):
            corners = local * (unit.width * self.radius[unit.profile_path], 1.0,
                               unit.width * self.radius[unit.profile_path])
            out.append(np.asarray(unit.position, np.float64) + corners * unit.size @ rot.T)
        return np.concatenate(out)

    def box_corners(self, frame: FrameInputs) -> np.ndarray:
        """Every unit's box corners (8 per unit), camera-relative."""
        return self.box_world - frame.camera_position

    def _screen_rect(self, frame: FrameInputs) -> Rect | None:
        return screen_rect(self.box_corners(frame), frame.view_projection_relative, frame.size)

    def _distance(self, frame: FrameInputs, i: int) -> float:
        return float(np.linalg.norm(self._axis_point(i, 0.5) - frame.camera_position))

    def _draw_unit(self, frame: FrameInputs, i: int) -> None:
        s, unit, prog, rot = self.settings, self.units[i], self.program, self.rotations[i]
        base = np.asarray(unit.position, dtype=np.float64)
        origin_local = rot.T @ (frame.camera_position - base) / unit.size
        t = self._noise_time(unit, frame.time)
        profile, occ = self.textures[unit.profile_path]
        profile.use(self.profile_unit)
        occ.use(self.occupancy_unit)
        prog["u_rotation"].write(rot.T.astype(np.float32).tobytes())   # column-major
        set_uniforms(prog, {
            "u_offset": tuple(frame.relative(base)),
            "u_origin_local": tuple(origin_local.astype(np.float32)),
            "u_height": unit.size, "u_width": unit.width,
            "u_box_width": unit.width * self.radius[unit.profile_path],
            "u_step": 2.0 * unit.width * unit.size / s.steps,
            "u_intensity": s.intensity * unit.intensity,
        })
        self.noise.bind(prog, self.fn, self.params, self.split(frame, i))
        if "time" in self.fn.params and prog.get("u_noise_time", None) is not None:
            prog["u_noise_time"].value = wrap_time(t * s.speed)     # flow noise's clock
        self.vao.render(moderngl.TRIANGLES)

    def counters(self) -> dict[str, float]:
        return {"units": float(len(self.units))}
