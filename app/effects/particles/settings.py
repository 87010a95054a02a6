"""The ``[particles]`` section: the pool, its emitters (``[[particles.emitters]]``), the
integrator and its substeps, the velocity field (the grid fluid ``[particles.fluid]``, the
curl-noise vortex field ``[particles.vortex]``, a constant ``drift``) and the render path.

Coordinates: the simulation runs in metres relative to ``origin`` (float64 in the file), so its
float32 state stays small wherever the scene is, and never depends on the camera.
Emission: emitter k gets a share of ``count`` in proportion to its ``rate``; its particle j is
born at ``j / rate`` seconds and lives ``share / rate`` seconds, then respawns at the emitter
from its seeded random numbers (so each emitter emits exactly ``rate`` particles per second and
the run replays bit for bit).
"""

# setting() returns dataclasses.Field objects (like field()); RUF009 cannot see that.
# ruff: noqa: RUF009

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any, ClassVar

from noisefx.effects.particles.fluid_settings import FluidSettings
from noisefx.effects.particles.limits import (
    INTEGRATORS,
    MAX_EMITTERS,
    MAX_SUBSTEPS,
    SHAPES,
    SPRITE_PATHS,
    STEPPERS,
)
from noisefx.effects.particles.vortex import VortexSettings
from noisefx.passes.ground import ON_GROUND_DOC, OnGroundNeedsLandscape
from noisefx.passes.world import POINT
from noisefx.schema.fields import Rule, SceneRule, UsedBy, setting
from noisefx.schema.kinds import Bool, Choice, Float, Int, Table, Tables, Vec

Vec3 = tuple[float, float, float]
RGB = Vec(3, Float(0.0, 1e3), label="RGB")
MAX_COUNT = 2_000_000


@dataclass(frozen=True)
class Emitter:
    """A source of particles (`[[particles.emitters]]`)."""

    shape: str = setting("point", Choice(tuple(SHAPES)),
                         "where particles are born: a point, a disk (normal `normal`) or a "
                         "sphere's volume")
    center: Vec3 = setting((0.0, 0.0, 0.0), POINT, "centre, metres (world)")
    radius: float = setting(0.1, Float(0.0, 1e5),
                            "radius of the disk or sphere, metres; also of the ball the "
                            "emitter heats in the grid fluid (a point's too; at least a cell)")
    normal: Vec3 = setting((0.0, 1.0, 0.0),
                           Vec(3, Float(-1e6, 1e6), nonzero=True, normalize=True),
                           "the disk's normal (stored normalized)")
    rate: float = setting(1000.0, Float(0.0, 1e9, lo_open=True), "particles per second")
    temperature: float = setting(1.0, Float(-1e4, 1e4),
                                 "heat fed into the grid fluid (buoyancy) around the emitter")
    color: Vec3 = setting((1.0, 0.55, 0.2), RGB, "linear emission colour of its particles "
                          "at birth (they fade to `particles.smoke` with age)")
    on_ground: bool = setting(False, Bool(), f"`center`: {ON_GROUND_DOC}")
    size: float = setting(1.0, Float(0.0, 1e3),
                          "render = \"sprites\": its sprites' diameter at birth, x "
                          "`particles.size` (puffs of smoke beside fine embers)")
    grow: float = setting(0.0, Float(0.0, 1e3),
                          "render = \"sprites\": its sprites widen with age, the diameter "
                          "`particles.size` x `size` x g, g = 1 + grow x age / life, and "
                          "dim by 1 / g^2 (a spreading puff keeps its light: the plume "
                          "widens and thins as it rises); 0: one size all its life")
    fade_in: float = setting(0.0, Float(0.0, 1.0),
                             "render = \"sprites\": share of its life over which its sprite "
                             "fades in from nothing (smoothstep of age / life); 0: born at full "
                             "strength")
    albedo: Vec3 = setting((0.0, 0.0, 0.0), Vec(3, Float(0.0, 1.0), label="RGB"),
                           "render = \"sprites\": the share of the light reaching a particle "
                           "that its sprite scatters (linear): the scene's point lights (the "
                           "fire, from below; isotropic, 1 / (d^2 + r^2)) and the sky and the "
                           "sun from above (`light.ambient` + the sun on an up-facing "
                           "receiver), added to its `color` before the fades; black: "
                           "emission only")

    # only a disk has a normal (every shape's radius sizes the heat fed to the grid fluid)
    RULES: ClassVar[tuple[Rule, ...]] = (UsedBy("shape", (("normal", ("disk",)),)),)


@dataclass(frozen=True)
class HasEmitters(Rule):
    """At least one emitter, at most MAX_EMITTERS."""

    def check(self, obj: Any, prefix: str) -> Iterator[tuple[str, object, str]]:
        if not 1 <= len(obj.emitters) <= MAX_EMITTERS:
            yield ("emitters", f"{len(obj.emitters)} emitters",
                   f"1 to {MAX_EMITTERS} [[{prefix}.emitters]] tables")

    def doc(self) -> str:
        return f"1 to {MAX_EMITTERS} `emitters`"


@dataclass(frozen=True)
class ParticlesSettings:
    """Particles advanced on the GPU by transform feedback (paper section 5): advected through
    a grid fluid plus a divergence-free curl-noise vortex field, kept out of the occluders,
    rendered as soft point sprites or voxelized and ray marched. ``stepper``: or the same step
    in a compute kernel."""

    count: int = setting(200_000, Int(1, MAX_COUNT), "particles in the pool")
    origin: Vec3 = setting((0.0, 0.0, 0.0), POINT,
                           "world point the simulation's coordinates are relative to")
    emitters: tuple[Emitter, ...] = setting((Emitter(),), Tables(Emitter),
                                            f"the emitters (1 to {MAX_EMITTERS})")
    integrator: str = setting("rk2", Choice(INTEGRATORS),
                              "explicit Euler, midpoint RK2 or classic RK4")
    max_substeps: int = setting(4, Int(1, MAX_SUBSTEPS), "most substeps per frame step")
    cfl: float = setting(0.5, Float(0.0, 1e3, lo_open=True),
                         "substeps keep speed * h * (finest noise frequency) <= cfl")
    max_dt: float = setting(0.1, Float(0.0, 10.0, lo_open=True),
                            "the frame step is clamped to this, seconds (the particles "
                            "and the vortex's clock advance by the clamped step)")
    stepper: str = setting("auto", Choice(STEPPERS),
                           "how the pool is stepped: `feedback`, the paper's transform feedback "
                           "(a vertex pass); `compute`, a compute kernel running the same step "
                           "(the same pool, bit for bit); `auto`, compute on llvmpipe (whose "
                           "vertex stage runs on one thread, its compute on every core) and "
                           "feedback elsewhere")
    drift: Vec3 = setting((0.0, 0.0, 0.0), Vec(3, Float(-1e4, 1e4)),
                          "constant velocity added to the field, m/s (wind)")
    ground_extent: float = setting(32.0, Float(1.0, 1e4),
                                   "with a [landscape]: side of the square around `origin` in "
                                   "which particles keep above the ground, metres (outside it "
                                   "they do not see it)")
    ground_cell: float = setting(0.125, Float(0.01, 100.0),
                                 "with a [landscape]: metres between the ground's baked "
                                 "heights (bilinear between them, normal from that surface)")
    fluid: FluidSettings = setting(None, Table(FluidSettings, FluidSettings()),
                                   "the grid fluid (buoyant plume)")
    vortex: VortexSettings = setting(None, Table(VortexSettings, VortexSettings()),
                                     "the curl-noise vortex field")
    render: str = setting("sprites", Choice(("sprites", "voxels")),
                          "soft additive point sprites, or voxels ray marched like the fire")
    sprites: str = setting("points", Choice(SPRITE_PATHS),
                           "render = \"sprites\": drawn as GL points, or splatted by a compute "
                           "shader into exact fixed-point sums (the same footprint, colour and "
                           "depth test; no float16 rounding per sprite)")
    size: float = setting(0.03, Float(0.0, 1e3), "sprite diameter, metres", live="uniform")
    brightness: float = setting(0.05, Float(0.0, 1e6), "emission of one sprite (linear)",
                                live="uniform")
    smoke: Vec3 = setting((0.08, 0.07, 0.065), RGB,
                          "linear colour particles fade to at the end of their life")
    voxel_cells: tuple[int, int, int] = setting(
        (64, 96, 64), Vec(3, Int(4, 256)),
        "render = \"voxels\": voxels along x, y, z of the grid the particles are splatted "
        "into; it spans the fluid's box (`fluid.lo` .. `fluid.hi`)")
    voxel_density: float = setting(
        1e-5, Float(0.0, 1e3),
        "render = \"voxels\": extinction cross-section of one particle, m^2 (sigma = this x "
        "particles per m^3)")
    voxel_emission: float = setting(
        1.0, Float(0.0, 1e6),
        "render = \"voxels\": radiance of an optically thick cloud, x the particles' colour "
        "(linear)")

    RULES: ClassVar[tuple[Rule, ...]] = (HasEmitters(),)
    SCENE_RULES: ClassVar[tuple[SceneRule, ...]] = (OnGroundNeedsLandscape("emitters"),)
