"""The ``[[occluders]]`` section: up to :data:`MAX_OCCLUDERS` solids (spheres, boxes, capsules),
one table each. Written as a top-level array of tables (``ITEMS``, :mod:`noisefx.schema.fields`);
``occluders = []`` is a scene with the pass and no solids.

Each solid lives in its own local frame: centred on ``center``, rotated by ``rotation`` (degrees
about x, then y, then z: R = Rz Ry Rx). A box spans ``size`` along its local axes; a capsule's
axis segment has ``length`` along local x, its surface ``radius`` from that segment.
"""

# setting() returns dataclasses.Field objects (like field()); RUF009 cannot see that.

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from noisefx.passes.ground import OnGroundNeedsLandscape
from noisefx.passes.solids import MAX_OCCLUDERS, Solid
from noisefx.schema.fields import SceneRule, setting
from noisefx.schema.kinds import Tables


@dataclass(frozen=True)
class OccludersSettings:
    """Opaque solids ray cast exactly (no meshes): spheres, boxes and capsules, one
    `[[occluders]]` table per solid, lit by the sun, the sky light and the scene's point
    lights. The same solids as a signed distance field (`glsl/lib/occluders.glsl`) for effects
    that stay out of them."""

    solids: tuple[Solid, ...] = setting((), Tables(Solid, most=MAX_OCCLUDERS),
                                        "the solids, in file order", default_doc="none")

    ITEMS: ClassVar[str] = "solids"
    SCENE_RULES: ClassVar[tuple[SceneRule, ...]] = (OnGroundNeedsLandscape("solids"),)
