"""The ``[fire]`` section: scene-wide march settings that sweeps set with ``--set`` (steps,
jitter, adaptive stepping, intensity, variant, integration) and the fire units
(``[[fire.units]]``: position, size, rotation, profile, brightness, light).

Units: a unit's ``size`` is its height H in metres and ``width`` its radius as a fraction of
H; ``steps`` counts samples per unit *diameter* (step = 2 width H / steps), so a candle and a
house at the same ``steps`` look equally resolved. ``density`` is the optical depth of one unit
height of profile alpha 1; ``roughness`` is how far (in unit heights) turbulence pulls the
profile lookup down, growing with height as ``sqrt(height)`` (the NVIDIA sample uses
``sqrt(0.5 + height)``; from 0 at the base the flame stays attached to its fuel instead of
smearing the base row into a column). The shipped profiles keep the top ~40 % of their
height empty: headroom for the tongues the turbulence pulls up.
"""

# setting() returns dataclasses.Field objects (like field()); RUF009 cannot see that.
# ruff: noqa: RUF009

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar

from noisefx.effects.fire.profile import check_profile
from noisefx.noise.settings import NoiseSettings, noise_table
from noisefx.passes.ground import ON_LOWEST_GROUND_DOC, OnGroundNeedsLandscape
from noisefx.passes.world import POINT
from noisefx.paths import ASSETS_ROOT
from noisefx.schema.fields import Rule, SceneRule, setting
from noisefx.schema.kinds import Asset, Bool, Choice, Float, Tables, Vec

MAX_SAMPLES = 8192    # march samples per ray at most (FIRE_MAX_SAMPLES; the twin caps at it too)

Vec3 = tuple[float, float, float]
MAX_UNITS = 32
MAX_STEPS = 4096.0
# fire.variant: the registered noise function of the turbulence (noisefx.noise.registry) ...
VARIANTS = ("turbulence4", "flow_turbulence3", "turbulence3")
# ... and the names it had before (still accepted, stored as the new name: same render)
OLD_VARIANTS = (("simplex4", "turbulence4"), ("flow3", "flow_turbulence3"),
                ("simplex3", "turbulence3"))
DEFAULT_PROFILE = "fire/flame.png"
FIRE_WEIGHTS = (1.0, 0.5, 0.25, 0.125, 0.0625)     # the NVIDIA sample's five weights


@dataclass(frozen=True)
class Variant(Choice):
    """One of ``values``, or an old name of one (``old``: (old, new) pairs), stored as the
    new name."""

    old: tuple[tuple[str, str], ...] = ()

    def range_text(self) -> str:
        olds = ", ".join(f'"{a}" = "{b}"' for a, b in self.old)
        return super().range_text() + (f" (old names: {olds})" if olds else "")

    def coerce(self, value: object, ctx: Any) -> str:
        renamed = dict(self.old)
        if isinstance(value, str) and value in renamed:
            return renamed[value]
        return super().coerce(value, ctx)


@dataclass(frozen=True)
class ProfileReadable(Rule):
    """The unit's profile PNG must load as a flame profile (RGBA, 2..4096 px a side)."""

    def check(self, obj: Any, prefix: str) -> Iterator[tuple[str, object, str]]:
        if obj.profile is None:
            return                  # the bundled default
        reason = check_profile(obj.profile)
        if reason is not None:
            yield "profile", str(obj.profile), f"a flame profile: {reason}"

    def doc(self) -> str:
        return "`profile` loads as an RGBA PNG, 2 to 4096 pixels a side"


@dataclass(frozen=True)
class MaxUnits(Rule):
    """At most MAX_UNITS units (one draw each)."""

    def check(self, obj: Any, prefix: str) -> Iterator[tuple[str, object, str]]:
        if len(obj.units) > MAX_UNITS:
            yield "units", f"{len(obj.units)} units", f"at most {MAX_UNITS} units"

    def doc(self) -> str:
        return f"at most {MAX_UNITS} `units`"


@dataclass(frozen=True)
class FireUnit:
    """One fire unit (`[[fire.units]]`): the profile revolved around the unit's vertical axis,
    standing on `position`."""

    position: Vec3 = setting((0.0, 0.0, 0.0), POINT, "centre of the unit's base, metres")
    size: float = setting(1.0, Float(0.0, 1e5), "height H of the unit, metres (0: not drawn)")
    width: float = setting(0.35, Float(0.01, 10.0),
                           "radius of the unit as a fraction of its height")
    rotation: Vec3 = setting((0.0, 0.0, 0.0), Vec(3, Float(-3600.0, 3600.0)),
                             "rotation about x, then y, then z, degrees (R = Rz Ry Rx)")
    profile: Path | None = setting(None, Asset((".png",)),
                                   "flame profile: RGBA PNG, colour in RGB, density in alpha; "
                                   "column 0 = the axis, bottom row = the base",
                                   default_doc=f"`\"{DEFAULT_PROFILE}\"` (bundled)")
    intensity: float = setting(1.0, Float(0.0, 1e4), "emission scale of this unit "
                               "(times `fire.intensity`)")
    light: float = setting(1.0, Float(0.0, 1e6),
                           "strength of the unit's flickering point light (0: none); the "
                           "light's colour is the profile's mean, its power grows with size^2")
    time_offset: float = setting(0.0, Float(-1e9, 1e9),
                                 "seconds added to this unit's noise time (desynchronise "
                                 "units that share a noise field)")
    on_ground: bool = setting(False, Bool(), f"`position`: {ON_LOWEST_GROUND_DOC}")

    RULES: ClassVar[tuple[Rule, ...]] = (ProfileReadable(),)

    @property
    def profile_path(self) -> Path:
        """The profile PNG (the bundled default when none is given)."""
        return self.profile if self.profile is not None else ASSETS_ROOT / DEFAULT_PROFILE

    @property
    def radius(self) -> float:
        return self.width * self.size


@dataclass(frozen=True)
class FireSettings:
    """Volumetric fire (paper section 4): flame profiles revolved into units, ray marched in the
    fragment shader between each unit's box entry and exit (and the opaque surface behind),
    the profile lookup offset by turbulence of 4D noise, emission-absorption integrated exactly
    per step, jittered starts and an adaptive last step at occluders."""

    units: tuple[FireUnit, ...] = setting((), Tables(FireUnit),
                                          f"the fire units (at most {MAX_UNITS})")
    steps: float = setting(16.0, Float(1.0, MAX_STEPS),
                           "samples per unit diameter (step = 2 width size / steps)",
                           live="uniform")
    jitter: bool = setting(True, Bool(), "jitter each ray's start (interleaved gradient "
                           "noise): fine noise instead of banding")
    animate_jitter: bool = setting(False, Bool(), "change the jitter every frame (still "
                                   "deterministic per frame index)", live="uniform")
    adaptive: bool = setting(True, Bool(), "end the last step on the occluder's surface, "
                             "weighted by its length (off: stop at the first sample behind "
                             "it, as the NVIDIA sample)")
    intensity: float = setting(1.0, Float(0.0, 1e4), "emission scale of every unit "
                               "(0 draws nothing)")
    variant: str = setting("turbulence4", Variant(VARIANTS, OLD_VARIANTS),
                           "the turbulence's noise function (the noise library's names): "
                           "`turbulence4`, 4D simplex with time (x `speed`) as w; "
                           "`flow_turbulence3`, 3D flow noise (rotating gradients, `speed` "
                           "its clock); `turbulence3`, 3D simplex; all scrolled up by `rise` "
                           "(an old name loads as its new one)")
    resolution: str = setting("full", Choice(("full", "half")),
                              "march every pixel, or a quarter of them (half width and "
                              "height) upsampled with depth-aware weights: ~4x faster")
    integration: str = setting("absorb", Choice(("absorb", "additive")),
                               "emission-absorption (exact per step) or emission only, "
                               "additive (the NVIDIA sample)")
    density: float = setting(6.0, Float(0.0, 1e4),
                             "optical depth of one unit height at profile alpha 1", live="uniform")
    roughness: float = setting(0.7, Float(0.0, 1e4),
                               "how far turbulence pulls the profile lookup down, in unit "
                               "heights (x sqrt(height))")
    speed: float = setting(0.6, Float(0.0, 1e4),
                           "noise time per second (w of the 4D noise, flow noise's clock)",
                           live="uniform")
    rise: float = setting(0.6, Float(-1e4, 1e4),
                          "upward scroll of the noise, metres per second (along each "
                          "unit's axis)", live="uniform")
    flicker: float = setting(0.5, Float(0.0, 1.0),
                             "how much the point lights follow the noise (0: steady)",
                             live="uniform")
    noise: NoiseSettings = setting(None, noise_table(("turbulence4",), scale=0.4,
                                                     weights=FIRE_WEIGHTS),
                                   "turbulence octaves, scale (metres per lattice unit), hash, "
                                   "seed; the base noise comes from `variant`")

    RULES: ClassVar[tuple[Rule, ...]] = (MaxUnits(),)
    SCENE_RULES: ClassVar[tuple[SceneRule, ...]] = (OnGroundNeedsLandscape("units"),)

    @property
    def drawn(self) -> tuple[FireUnit, ...]:
        """The units that draw anything."""
        if self.intensity <= 0.0:
            return ()
        return tuple(u for u in self.units if u.size > 0.0 and u.intensity > 0.0)

    def light_count(self) -> int:
        """Point lights these settings emit."""
        return sum(1 for u in self.drawn if u.light > 0.0)
