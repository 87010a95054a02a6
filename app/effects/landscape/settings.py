"""The ``[landscape]`` section: the patch grid, the displacement noise, the two levels of detail
(tessellation from each edge's size on screen, octaves from each octave's wavelength on
screen), culling, materials, fog and the wireframe overlay.

Defaults are chosen for llvmpipe (2 cores, 640x360, >= 10 fps in the demo): 64 m patches on a
6 km grid, 6 px target triangles, and octaves kept down to a 6 px projected wavelength. A
real GPU takes ``target_px = 3`` (NVIDIA's default), ``max_level = 64`` and smaller octave
cut-offs (docs/effects/landscape.md).
"""

# setting() returns dataclasses.Field objects (like field()); RUF009 cannot see that.
# ruff: noqa: RUF009

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any, ClassVar

from noisefx.effects.landscape.grid import ring_levels
from noisefx.noise.params import MAX_OCTAVES
from noisefx.noise.settings import NoiseSettings, noise_table
from noisefx.schema.fields import Rule, setting
from noisefx.schema.kinds import Bool, Choice, Float, Int, Table, Vec

Vec3 = tuple[float, float, float]
RGB = Vec(3, Float(0.0, 1.0), label="RGB")
MAX_PATCHES = 1024          # per side: 1M patches, far beyond what llvmpipe draws interactively
MAX_RINGS = 16              # rings of doubling patch size: 2^15 x the finest patch
LANDSCAPE_FUNCTIONS = ("fbm2", "turbulence2", "fbm2_damped")


@dataclass(frozen=True)
class WholePatches(Rule):
    """``extent`` must be a whole, even number of ``patch_size`` patches (at most 1024)."""

    def check(self, obj: Any, prefix: str) -> Iterator[tuple[str, object, str]]:
        if obj.layout != "grid":
            return
        n = obj.extent / obj.patch_size
        if abs(n - round(n)) > 1e-9 * n or round(n) % 2 or not 2 <= round(n) <= MAX_PATCHES:
            yield ("extent", obj.extent,
                   f"an even number (2..{MAX_PATCHES}) of {prefix}.patch_size "
                   f"({obj.patch_size:g} m) patches; {n:g} is not")

    def doc(self) -> str:
        return (f"`layout = \"grid\"`: `extent` / `patch_size` is a whole even number, 2 to "
                f"{MAX_PATCHES}")


@dataclass(frozen=True)
class RingsFit(Rule):
    """The rings: a multiple of 4 patches per side (the hole of the next ring lies on its
    cells), a bounded ring count, and screen-space levels (a uniform level would crack where
    the patch size doubles)."""

    def check(self, obj: Any, prefix: str) -> Iterator[tuple[str, object, str]]:
        if obj.layout != "rings":
            return
        if obj.uniform_level > 0:
            yield ("uniform_level", obj.uniform_level,
                   f"0 with {prefix}.layout = \"rings\" (a uniform level is the grid's)")
        if obj.ring_patches % 4:
            yield ("ring_patches", obj.ring_patches, "a multiple of 4")
            return
        rings = obj.rings
        if rings > MAX_RINGS:
            yield ("extent", obj.extent,
                   f"at most {MAX_RINGS} rings of {prefix}.ring_patches x patch_size; "
                   f"{obj.extent:g} m needs {rings}")

    def doc(self) -> str:
        return (f"`layout = \"rings\"`: `ring_patches` a multiple of 4, `uniform_level` = 0 "
                f"and at most {MAX_RINGS} rings "
                "cover `extent`")


@dataclass(frozen=True)
class OctavesHere(Rule):
    """The octave count is ``landscape.octaves`` (the near-camera count of the octave LOD);
    ``noise.octaves`` would be a second key for it."""

    def check(self, obj: Any, prefix: str) -> Iterator[tuple[str, object, str]]:
        if obj.noise.octaves is not None:
            yield ("noise.octaves", obj.noise.octaves,
                   f"unset: the landscape's octave count is {prefix}.octaves")
        if obj.min_octaves > obj.octaves:
            yield ("min_octaves", obj.min_octaves,
                   f"at most {prefix}.octaves ({obj.octaves:g})")

    def doc(self) -> str:
        return "`noise.octaves` unset (use `octaves`); `min_octaves` <= `octaves`"


@dataclass(frozen=True)
class ShadowSettings:
    """Soft sun shadows of the height field (``[landscape.shadows]``): from each sunlit pixel a
    march towards the sun over a coarser copy of the terrain (its first ``octaves``), keeping the
    smallest ratio of the ray's height above the ground to the distance travelled (Quilez's soft
    shadows, as in "Elevated"); that ratio times ``softness`` is the share of the sun let through.
    ``mode = "off"`` compiles none of it."""

    mode: str = setting("off", Choice(("off", "soft")),
                        "off: no shadows (no code); soft: the height-field march")
    steps: int = setting(12, Int(2, 256),
                         "samples along the ray towards the sun; their spacing grows "
                         "geometrically from `start` to `distance`")
    octaves: float = setting(5.0, Float(1.0, float(MAX_OCTAVES)),
                             "octaves of the marched terrain (at most the pixel's own count): "
                             "the ridges that cast shadows, not the fine detail")
    softness: float = setting(10.0, Float(0.1, 1e4),
                              "k: the penumbra of an occluder at distance t is about t / k wide "
                              "(larger: harder shadows)")
    start: float = setting(1.0, Float(1e-3, 1e5),
                           "first sample's distance from the pixel, metres")
    distance: float | None = setting(None, Float(1e-3, 1e7),
                                     "farthest sample from the pixel, metres",
                                     default_doc="the noise's `scale` (octave 0's wavelength)")

    @property
    def on(self) -> bool:
        """The march is compiled in."""
        return self.mode != "off"


@dataclass(frozen=True)
class AerialSettings:
    """Aerial perspective (``[landscape.aerial]``): the fog's colour tinted towards the sun,
    the light scattered towards the eye strongest where the view looks into the sun (Quilez's
    fog with sun scattering). ``strength = 0`` compiles none of it."""

    strength: float = setting(0.0, Float(0.0, 1.0),
                              "share of the tint at the sun's direction (0: off, no code)")
    color: Vec3 | None = setting(None, RGB, "the tint, sRGB",
                                 default_doc="`light.color`")
    power: float = setting(8.0, Float(0.1, 4096.0),
                           "exponent of the view-sun cosine: the lobe's width (larger: "
                           "narrower)")

    @property
    def on(self) -> bool:
        """The tint is compiled in."""
        return self.strength > 0.0


@dataclass(frozen=True)
class LandscapeSettings:
    """Tessellated terrain: a grid of quad patches around the camera, displaced by 2D fractal
    noise in the tessellation evaluation shader, with screen-space tessellation LOD, distance
    octave LOD and frustum culling in the tessellation control shader."""

    extent: float = setting(6144.0, Float(1.0, 1e7),
                            "side of the square of terrain around the camera, metres (the "
                            "rings' outermost square is the first that reaches it)")
    layout: str = setting("grid", Choice(("grid", "rings")),
                          "grid: one patch size; rings: squares of doubling patch size "
                          "around the camera (cost grows with the log of `extent`; "
                          "docs/effects/landscape.md)")
    ring_patches: int = setting(16, Int(8, 256),
                                "layout = \"rings\": patches per side of each ring's square "
                                "(ring l has patches of patch_size x 2^l)")
    patch_size: float = setting(64.0, Float(0.01, 1e5),
                                "side of one patch, metres (the grid follows the camera in "
                                "whole patches)")
    height_scale: float = setting(220.0, Float(0.0, 1e5),
                                  "metres of height per unit of the noise sum")
    noise: NoiseSettings = setting(None, noise_table(
        LANDSCAPE_FUNCTIONS, scale=2400.0,
        weights=(1.0, 0.5, 0.25, 0.14, 0.07, 0.035, 0.02, 0.01, 0.005, 0.0025, 0.0012,
                 0.0006, 0.0003, 0.00015, 0.00008, 0.00004)),
        "height noise: fbm2 (rolling hills), turbulence2 (billowy ridges) or fbm2_damped "
        "(the slope so far damps the later octaves: sharp ridges, smooth valleys); `scale` = "
        "metres per lattice unit of octave 0")
    octaves: float = setting(11.0, Float(0.0, float(MAX_OCTAVES)),
                             "octaves near the camera (fractional: the last fades in)")
    min_octaves: float = setting(5.0, Float(0.0, float(MAX_OCTAVES)),
                                 "octaves kept at any distance (the count at the far plane "
                                 "when the cut-off would drop below it there)")
    octave_lod: bool = setting(True, Bool(),
                               "drop octaves whose wavelength on screen is below `octave_px`")
    octave_px: float = setting(6.0, Float(0.01, 1e4),
                               "projected wavelength (px) below which an octave fades out of "
                               "the geometry", live="uniform")
    normal_px: float = setting(1.5, Float(0.01, 1e4),
                               "the same cut-off for the per-pixel normals (shading)",
                               live="uniform")
    normal_split: str = setting("auto", Choice(("off", "auto", "fixed")),
                                "the normal's low octaves per vertex (evaluation shader, "
                                "interpolated), the rest per pixel: off = every octave per "
                                "pixel; auto = the octaves whose wavelength spans at least "
                                "`split_triangles` triangle edges there; fixed = the first "
                                "`split_octaves` (never more than the pixel's count)")
    split_triangles: float = setting(16.0, Float(0.1, 1e4),
                                     "normal_split = \"auto\": triangle edges an octave's "
                                     "wavelength must span to go per vertex (the edge in "
                                     "metres from the distance, target_px and max_level)",
                                     live="uniform")
    split_octaves: float = setting(4.0, Float(0.0, float(MAX_OCTAVES)),
                                   "normal_split = \"fixed\": octaves of the normal per "
                                   "vertex (fractional: the last is shared)", live="uniform")
    show_normals: bool = setting(False, Bool(),
                                 "output the shading normal as linear RGB (xyz, unlit, no "
                                 "fog; alpha: the split's octaves per vertex) instead of "
                                 "the shaded colour: checking the split")
    target_px: float = setting(6.0, Float(0.01, 1e4),
                               "target triangle edge on screen, px (NVIDIA: 3 on GPUs); an "
                               "edge's level = its projected size / target_px", live="uniform")
    max_level: int = setting(32, Int(1, 64),
                             "highest tessellation level (also clamped to GL_MAX_TESS_GEN_LEVEL)")
    uniform_level: int = setting(0, Int(0, 64),
                                 "0: screen-space LOD; N: every edge at level N (sweeps)")
    culling: bool = setting(True, Bool(),
                            "frustum-cull patches in the control shader (bound includes the "
                            "largest displacement)")
    wireframe: bool = setting(False, Bool(),
                              "overlay triangle edges coloured by tessellation level")
    grass: Vec3 = setting((0.23, 0.33, 0.12), RGB, "colour of gentle slopes", live="uniform")
    rock: Vec3 = setting((0.36, 0.32, 0.28), RGB, "colour of steep slopes", live="uniform")
    snow: Vec3 = setting((0.92, 0.94, 0.97), RGB, "colour above the snow line", live="uniform")
    rock_slope: float = setting(0.35, Float(0.0, 1.0),
                                "1 - normal.y where grass turns to rock", live="uniform")
    snow_line: float = setting(280.0, Float(-1e5, 1e5), "height where snow starts, metres",
                               live="uniform")
    fog_color: Vec3 = setting((0.70, 0.80, 0.92), RGB,
                              "colour distant terrain fades to (match `sky.horizon`)",
                              live="uniform")
    fog_distance: float | None = setting(None, Float(0.0, 1e7, lo_open=True),
                                         "distance where the fog is complete, metres",
                                         default_doc="half the extent (the grid's edge)")
    shadows: ShadowSettings = setting(None, Table(ShadowSettings, ShadowSettings()),
                                      "soft sun shadows (a height-field march)")
    aerial: AerialSettings = setting(None, Table(AerialSettings, AerialSettings()),
                                     "aerial perspective: the fog tinted towards the sun")

    RULES: ClassVar[tuple[Rule, ...]] = (WholePatches(), RingsFit(), OctavesHere())

    @property
    def patches(self) -> int:
        """Patches per side of the grid."""
        return round(self.extent / self.patch_size)

    @property
    def rings(self) -> int:
        """Rings of ``layout = "rings"``: ring l has ``ring_patches`` patches of
        ``patch_size * 2^l`` per side; the last is the first whose side reaches ``extent``."""
        return ring_levels(self.extent, self.ring_patches, self.patch_size)

    @property
    def fog_end(self) -> float:
        return self.fog_distance if self.fog_distance is not None else 0.5 * self.extent

    @property
    def absolute(self) -> bool:
        """Turbulence (abs-sum) rather than fBm."""
        return self.noise.function.startswith("turbulence")

    @property
    def damped(self) -> bool:
        """Derivative-damped fBm (fbm2_damped) rather than a plain sum."""
        return self.noise.function == "fbm2_damped"

    def lacunarity(self) -> float:
        return self.noise.lacunarity if self.noise.lacunarity is not None else 2.0
