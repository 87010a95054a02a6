"""The ground: the terrain's height field, offered by the landscape to every pass as a service
(:attr:`noisefx.passes.api.Services.ground`), the way the occluders offer their solids.

``h(x, z) = height_scale * f(xz / scale)``, with ``f`` the landscape's registered noise
function and its parameters (octaves, weights, lacunarity, hash, seed) - exactly what its
shaders displace the grid by near the camera, evaluated by the function's float64 twin in world
coordinates. A fire unit, an emitter or a solid with ``on_ground = true`` stands on it: its
``y`` is a height above the terrain at its ``(x, z)``, resolved here in float64 when the scene
is built (:func:`placed`). A scene without a landscape has no ground (``None``), and a key
``on_ground = true`` then fails validation (:class:`OnGroundNeedsLandscape`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from noisefx.noise.params import NoiseParams, twin_kwargs
from noisefx.noise.registry import get
from noisefx.schema.fields import SceneRule

GROUND_PASS = "landscape"       # the section whose presence gives a scene its ground
ON_GROUND_DOC = ("stand on the terrain: `y` is a height above the landscape's ground at this "
                 "(x, z), resolved in float64 when the scene is built (needs a [landscape])")


@dataclass(frozen=True)
class Ground:
    """A height field in world metres: ``height_scale * function(xz / scale)``."""

    function: str
    params: NoiseParams
    scale: float
    height_scale: float

    def height(self, xz: Any) -> np.ndarray:
        """Heights (metres) at world ``xz`` ((n, 2) or (2,)), by the float64 twin."""
        pts = np.atleast_2d(np.asarray(xz, dtype=np.float64))
        fn = get(self.function)
        return self.height_scale * fn.twin(pts / self.scale, **twin_kwargs(fn, self.params))

    def normal(self, xz: Any, eps: float = 1e-3) -> np.ndarray:
        """Unit normals at world ``xz`` (central differences over ``eps`` metres)."""
        pts = np.atleast_2d(np.asarray(xz, dtype=np.float64))
        dx = np.array([eps, 0.0])
        dz = np.array([0.0, eps])
        hx = (self.height(pts + dx) - self.height(pts - dx)) / (2 * eps)
        hz = (self.height(pts + dz) - self.height(pts - dz)) / (2 * eps)
        n = np.stack([-hx, np.ones_like(hx), -hz], axis=-1)
        return n / np.linalg.norm(n, axis=-1, keepdims=True)


def placed(entries: Sequence[Any], ground: Ground | None, attr: str) -> tuple[Any, ...]:
    """``entries`` (dataclasses with ``on_ground`` and a point ``attr``) with every
    ``on_ground`` one's ``attr.y`` raised by the ground's height at its (x, z)."""
    out = []
    for e in entries:
        if getattr(e, "on_ground", False):
            if ground is None:
                raise ValueError(f"on_ground needs a [{GROUND_PASS}] section")
            x, y, z = getattr(e, attr)
            h = float(ground.height((x, z))[0])
            e = dataclasses.replace(e, **{attr: (x, y + h, z), "on_ground": False})
        out.append(e)
    return tuple(out)


@dataclass(frozen=True)
class OnGroundNeedsLandscape(SceneRule):
    """An entry of ``entries`` with ``on_ground = true`` needs a ``[landscape]`` section."""

    entries: str

    def check(self, section: Any, sections: Mapping[str, Any]) -> Iterator[tuple[str, object, str]]:
        if sections.get(GROUND_PASS) is not None:
            return
        # a section written as [[name]] tables (ITEMS) spells its entries name[i]
        where = "" if getattr(type(section), "ITEMS", None) == self.entries else self.entries
        for i, e in enumerate(getattr(section, self.entries)):
            if getattr(e, "on_ground", False):
                yield (f"{where}[{i}].on_ground", True,
                       f"needs a [{GROUND_PASS}] section in the scene (the ground)")

    def doc(self) -> str:
        return f"`{self.entries}[].on_ground` = true needs a `[{GROUND_PASS}]` section"
