"""The pass API: the interfaces between the scene host and its passes.

A pass is made by its spec's factory from a :class:`BuildContext` and its settings; it
allocates only through ``build.res`` and never reaches into another pass. What one effect
offers the others arrives as :class:`Services` in the build context (the solids, how many point
lights are emitted) and in the frame inputs (this frame's point lights). Each frame it gets
:class:`FrameInputs`: the fixed clock, the camera (float64 position, absolute and
camera-relative matrices), the light, the shared targets and the depth convention.

Every pass subclasses :class:`Pass` and overrides ``render``; the base class gives every other
member the host uses a default (its GL ``state``: the phase's; no ``simulation``; ``update``
declines, so a change rebuilds the pass; no ``counters``; no ``lights``), so the host calls
them all without probing.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

import moderngl
import numpy as np

from noisefx.gl.depth import DepthConvention
from noisefx.gl.resources import Resources
from noisefx.gl.slots import Slots
from noisefx.gl.state import GLState
from noisefx.gl.targets import SceneTargets
from noisefx.noise.bindings import NoiseBindings
from noisefx.noise.origin import OriginSplit, origin_split
from noisefx.noise.params import MAX_OCTAVES, NoiseParams
from noisefx.noise.registry import NoiseFunction
from noisefx.passes import solids
from noisefx.passes.camera import CameraState, focal_px
from noisefx.passes.ground import Ground
from noisefx.passes.lights import PointLight

__all__ = ["LIBRARY_DEFINES", "BuildContext", "FrameInputs", "GLState", "Pass", "Services",
           "Simulation", "StepInputs", "linear_rgb", "set_uniforms"]

# Limits and layouts the shared GLSL library reads (glsl/lib/*.glsl checks each with
# #ifndef ... #error): Python owns the values, every program of a pass gets them as defines.
LIBRARY_DEFINES: Mapping[str, int] = {**solids.GLSL_DEFINES, **NoiseBindings.GLSL_DEFINES}


@dataclass(frozen=True)
class Services:
    """What the scene's passes offer each other, gathered by the host from the pass specs
    before any pass is built (so a pass never reads another pass's section or objects).

    ``solids``: every solid a pass offers (``PassSpec.solids``; the occluders'), in world
    coordinates, for passes that keep out of them or collide with them (particles, the fluid):
    :mod:`noisefx.passes.solids` has their float64 SDF, normals, ray casts and the uniforms of
    ``glsl/lib/occluders.glsl``. ``point_lights``: how many point lights the scene's passes
    emit (the receivers' array size, 0: they compile no light code); the lights themselves
    arrive each frame in :attr:`FrameInputs.point_lights`. ``ground``: the terrain's height
    field (:mod:`noisefx.passes.ground`, offered by the landscape; None without one), on which
    entries with ``on_ground`` stand (the solids above are already placed on it).
    """

    solids: tuple[solids.Solid, ...] = ()
    point_lights: int = 0
    ground: Ground | None = None


@dataclass(frozen=True)
class BuildContext:
    """What a pass factory gets: where to allocate, its own seed (from ``render.seed`` and its
    name: :func:`noisefx.passes.spec.pass_seed`), the noise bindings, the texture-unit/binding
    allocator, the shared targets (read them from the frame inputs each frame: a resize
    replaces the textures), the depth convention and the scene's :class:`Services`."""

    name: str
    res: Resources
    seed: int
    noise: NoiseBindings
    slots: Slots
    targets: SceneTargets | None
    depth: DepthConvention
    glsl_search: tuple[Path, ...] = ()
    services: Services = Services()

    @property
    def ctx(self) -> moderngl.Context:
        return self.res.ctx

    def program(self, *, defines: Mapping[str, Any] | None = None, **stages: Any
                ) -> moderngl.Program:
        """A program from GLSL files (see :meth:`noisefx.gl.shaders.ShaderCache.program`) with
        :data:`LIBRARY_DEFINES` and ``defines``; the pass's own GLSL folder is searched
        first."""
        return self.res.program(search=self.glsl_search,
                                defines={**LIBRARY_DEFINES, **(defines or {})}, **stages)

    def compute(self, path: str, defines: Mapping[str, Any] | None = None
                ) -> moderngl.ComputeShader:
        """A compute shader from a GLSL file (``#version 430`` or later; GL 4.3), with
        :data:`LIBRARY_DEFINES` and ``defines``."""
        return self.res.compute(path, {**LIBRARY_DEFINES, **(defines or {})})


@dataclass(frozen=True)
class FrameInputs:
    """Everything shared that a pass may use to draw one frame.

    Matrices are float32 in pyrr's layout (their bytes upload as GLSL ``mat4``), and all but
    the projection are camera-relative (the camera at the origin; there are no absolute ones on
    purpose): effects send positions relative to the camera (``world - camera_position``
    computed in float64, :meth:`relative`) and evaluate noise at camera-relative coordinates
    through the far-origin path (:meth:`noise_origin`), so no float32 ever holds a large
    coordinate.
    """

    index: int
    time: float                      # seconds, = index / fps (double precision)
    dt: float                        # 1 / fps, the simulation step
    size: tuple[int, int]
    camera: CameraState
    camera_position: np.ndarray      # float64 (3,)
    projection: np.ndarray           # the host's depth convention (reversed-Z where it can)
    view_relative: np.ndarray        # rotation only
    view_projection_relative: np.ndarray
    inverse_view_projection_relative: np.ndarray
    light_direction: tuple[float, float, float]   # unit, towards the sun
    light_color: tuple[float, float, float]       # sRGB as given (shaders decode)
    light_intensity: float
    ambient: float
    targets: SceneTargets
    depth: DepthConvention
    point_lights: tuple[PointLight, ...] = ()     # this frame's, from the emitting passes

    @property
    def focal_px(self) -> float:
        """The camera's focal length in pixels (:func:`noisefx.passes.camera.focal_px`)."""
        return focal_px(self.camera.fov, self.size[1])

    def relative(self, points: Any) -> np.ndarray:
        """World points (float64, any shape (..., 3)) relative to the camera, as float32."""
        return (np.asarray(points, dtype=np.float64) - self.camera_position).astype(np.float32)

    def noise_origin(self, fn: NoiseFunction, params: NoiseParams, scale: float,
                     extra: tuple[float, ...] = ()) -> OriginSplit:
        """The far-origin split of the camera in noise space (``camera_position / scale``,
        then ``extra`` components, e.g. time as w), per octave for fractal sums: bind it with
        the program's noise (:meth:`noisefx.noise.bindings.NoiseBindings.bind`) and evaluate
        noise at ``(world - camera) / scale``."""
        origin = np.concatenate([self.camera_position / float(scale),
                                 np.asarray(extra, dtype=np.float64)])[: fn.dim]
        return origin_split(fn, origin, params.hash, params.lacunarity, MAX_OCTAVES)


def linear_rgb(srgb: Any) -> tuple[float, float, float]:
    """sRGB colour (as scene files give it) -> linear light, as ``lib/color.glsl`` decodes
    (gamma 2.2; negatives clamp to 0)."""
    r, g, b = (max(float(c), 0.0) ** 2.2 for c in srgb)
    return r, g, b


def set_uniforms(program: Any, values: dict[str, Any]) -> None:
    """Set each uniform the program has; the compiler may drop ones a variant does not use.
    numpy arrays are written as their bytes (uniform arrays of any length, also 1)."""
    for name, value in values.items():
        member = program.get(name, None)
        if member is None:
            continue
        if isinstance(value, np.ndarray):
            member.write(np.ascontiguousarray(value).tobytes())
        else:
            member.value = value


@dataclass(frozen=True)
class StepInputs:
    """One simulation step: from state ``index`` to ``index + 1``, starting at ``time``."""

    index: int
    time: float     # index * dt
    dt: float


class Simulation(Protocol):
    """State a pass keeps between frames, advanced only by the host's fixed steps.

    Frame ``i`` shows the state after steps ``0 .. i-1`` (``reset`` then ``i`` calls of
    ``step``), whatever was rendered before; it never depends on the camera or the wall clock.
    ``snapshot`` returns an opaque copy that ``restore`` brings back exactly.
    """

    def reset(self, seed: int) -> None: ...

    def step(self, step: StepInputs) -> None: ...

    def snapshot(self) -> Any: ...

    def restore(self, snapshot: Any) -> None: ...


class Pass:
    """A renderable effect: subclass it, set ``name`` and override :meth:`render` and whatever
    else the pass has. The host reads every member below; the defaults say "nothing"."""

    name: str = ""
    #: the GL state the host sets before :meth:`render` (None: the phase's default)
    state: GLState | None = None
    #: state kept between frames that the host steps on the fixed clock (None: none)
    simulation: Simulation | None = None

    def render(self, frame: FrameInputs) -> None:
        """Draw this frame into the bound target (the host set :attr:`state` first)."""
        raise NotImplementedError(f"{type(self).__name__}.render")

    def update(self, settings: Any) -> bool:
        """Take changed ``settings`` in place (only keys marked ``live="uniform"`` differ):
        True when done, False (the default) to be built again instead."""
        return False

    def counters(self) -> Mapping[str, float]:
        """Numbers for the frame statistics (``capture --stats``), by name."""
        return {}

    def lights(self, frame: FrameInputs) -> Sequence[PointLight]:
        """The point lights this pass emits this frame (:mod:`noisefx.passes.lights`)."""
        return ()
