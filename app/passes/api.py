"""The interfaces between the scene host and its passes.

A pass is made by its spec's factory from a :class:`BuildContext` and its settings; it
allocates only through ``build.res`` and never reaches into another pass. Each frame it gets
:class:`FrameInputs`: the fixed clock, the camera (float64 position, absolute and
camera-relative matrices), the light, the shared targets and the depth convention. A pass may
declare ``state`` (:class:`GLState`; default: its phase's), ``simulation`` (a
:class:`Simulation` the host steps), ``counters()`` (numbers for the frame statistics) and
``lights(frame)`` (the point lights it emits this frame: :mod:`noisefx.passes.lights`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np
from noisefx.gl.resources import Resources
from noisefx.passes.camera import CameraState
from noisefx.passes.spec import Phase

if TYPE_CHECKING:
    import moderngl
    from noisefx.gl.depth import DepthConvention
    from noisefx.gl.slots import Slots
    from noisefx.gl.targets import SceneTargets
    from noisefx.noise.bindings import NoiseBindings
    from noisefx.noise.origin import OriginSplit
    from noisefx.noise.params import NoiseParams
    from noisefx.noise.registry import NoiseFunction
    from noisefx.passes.lights import PointLight
    from noisefx.scene.config import RenderSection


@dataclass(frozen=True)
class GLState:
    """The GL state a pass draws with; the host sets it before the pass and restores the
    defaults after (so nothing leaks into the next pass or frame).

    ``blend``: None, "additive" (ONE, ONE), "premultiplied" (ONE, ONE_MINUS_SRC_ALPHA) or
    "alpha" (SRC_ALPHA, ONE_MINUS_SRC_ALPHA). ``cull``: None, "back" or "front". The depth
    comparison follows the host's depth convention (reversed-Z: GREATER).
    """

    depth_test: bool = False
    depth_write: bool = False
    blend: str | None = None
    cull: str | None = None
    program_point_size: bool = False

    def __post_init__(self) -> None:
        if self.blend not in (None, "additive", "premultiplied", "alpha"):
            raise ValueError(f"unknown blend mode {self.blend!r}")
        if self.cull not in (None, "back", "front"):
            raise ValueError(f"unknown cull mode {self.cull!r}")


PHASE_STATE = {
    Phase.BACKGROUND: GLState(),
    Phase.OPAQUE: GLState(depth_test=True, depth_write=True),
    Phase.TRANSLUCENT: GLState(depth_test=True, depth_write=False, blend="premultiplied"),
}


def check_state(phase: Phase, state: GLState, name: str) -> None:
    """Reject a state its phase forbids: only opaque passes write depth, opaque passes do not
    blend (they are drawn before the depth copy and must stay order-independent)."""
    if state.depth_write and phase is not Phase.OPAQUE:
        raise ValueError(f"pass {name}: only opaque passes may write depth")
    if state.blend is not None and phase is Phase.OPAQUE:
        raise ValueError(f"pass {name}: opaque passes do not blend (use the translucent phase)")


@dataclass(frozen=True)
class BuildContext:
    """What a pass factory gets: where to allocate, the render settings, its own seed (from
    ``render.seed`` and its name: :func:`noisefx.passes.spec.pass_seed`), the noise bindings, the
    texture-unit/binding allocator, the shared targets (read them from the frame inputs each
    frame: a resize replaces the textures), the depth convention and how many point lights
    the scene's passes emit (receivers compile light code only when > 0)."""

    name: str
    res: Resources
    render: RenderSection
    seed: int
    noise: NoiseBindings
    slots: Slots
    targets: SceneTargets
    depth: DepthConvention
    glsl_search: tuple[Path, ...] = ()
    point_lights: int = 0       # lights the scene's passes emit (array size; noisefx.passes.lights)
    sections: Mapping[str, Any] = field(default_factory=dict)  # every present pass section

    def section(self, name: str) -> Any:
        """Another pass's settings (read-only data, e.g. the particles read `occluders` to
        keep out of the solids), or None when the scene has no such section. Passes share
        scene data this way, never GL objects."""
        return self.sections.get(name)

    @property
    def ctx(self) -> moderngl.Context:
        return self.res.ctx

    def program(self, **stages: Any) -> moderngl.Program:
        """A program from GLSL files (see :meth:`noisefx.gl.shaders.ShaderCache.program`); the
        pass's own GLSL folder is searched first."""
        return self.res.program(search=self.glsl_search, **stages)

    def compute(self, path: str, defines: Any = None) -> moderngl.ComputeShader:
        """A compute shader from a GLSL file (``#version 430`` or later; GL 4.3)."""
        return self.res.compute(path, defines)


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
        from noisefx.passes.camera import focal_px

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
        from noisefx.noise.origin import origin_split
        from noisefx.noise.params import MAX_OCTAVES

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


class Pass(Protocol):
    """A renderable effect; see the module docstring for the optional members."""

    name: str

    def render(self, frame: FrameInputs) -> None: ...
