"""The ``[[occluders]]`` section: up to :data:`MAX_OCCLUDERS` solids (spheres, boxes, capsules),
one table each. Written as a top-level array of tables (``ITEMS``, :mod:`app.scene.schema`);
``occluders = []`` is a scene with the pass and no solids.

Each solid lives in its own local frame: centred on ``center``, rotated by ``rotation`` (degrees
about x, then y, then z: R = Rz Ry Rx). A box spans ``size`` along its local axes; a capsule's
axis segment has ``length`` along local x, its surface ``radius`` from that segment.
"""

# setting() returns dataclasses.Field objects (like field()); RUF009 cannot see that.
# ruff: noqa: RUF009

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from app.scene.kinds import Choice, Float, Tables, Vec
from app.scene.schema import setting

Vec3 = tuple[float, float, float]
RGB = Vec(3, Float(0.0, 1.0), label="RGB")
POINT = Vec(3, Float(-1e6, 1e6))            # like camera positions: exact enough in float32
SIZE = 1e5                                  # largest radius, length or extent, metres
MAX_OCCLUDERS = 16                          # uniform array size in glsl/lib/occluders.glsl
SHAPES = ("sphere", "box", "capsule")       # index = the shape id the shaders switch on


@dataclass(frozen=True)
class Solid:
    """One solid (an `[[occluders]]` table)."""

    shape: str = setting("sphere", Choice(SHAPES),
                         "sphere, box (rotated cuboid) or capsule (a segment along local x, "
                         "swept by a ball)")
    center: Vec3 = setting((0.0, 0.5, 0.0), POINT, "centre in world units (metres)")
    radius: float = setting(0.5, Float(0.0, SIZE, lo_open=True),
                            "sphere and capsule: radius, metres")
    size: Vec3 = setting((1.0, 1.0, 1.0), Vec(3, Float(0.0, SIZE, lo_open=True)),
                         "box: full extents along its local x, y, z, metres")
    length: float = setting(1.0, Float(0.0, SIZE),
                            "capsule: length of its axis segment along local x, metres (0: a "
                            "sphere)")
    rotation: Vec3 = setting((0.0, 0.0, 0.0), Vec(3, Float(-360.0, 360.0)),
                             "box and capsule: degrees about x, then y, then z (R = Rz Ry Rx)")
    color: Vec3 = setting((0.7, 0.7, 0.7), RGB, "sRGB colour (Lambert albedo)")

    @property
    def shape_id(self) -> int:
        return SHAPES.index(self.shape)


@dataclass(frozen=True)
class OccludersSettings:
    """Opaque solids ray cast exactly (no meshes): spheres, boxes and capsules, one
    `[[occluders]]` table per solid, lit by the sun, the sky light and the scene's point
    lights. The same solids as a signed distance field (`glsl/lib/occluders.glsl`) for effects
    that stay out of them."""

    solids: tuple[Solid, ...] = setting((), Tables(Solid, most=MAX_OCCLUDERS),
                                        "the solids, in file order", default_doc="none")

    ITEMS: ClassVar[str] = "solids"
