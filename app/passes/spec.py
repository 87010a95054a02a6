"""One declaration per pass: its name, settings dataclass, factory and phase.

The pass registry (:mod:`noisefx.scene.registry`) is a list of these; the scene schema (one
optional section per spec, named like the pass) and the draw order (by phase, then by position
in the list) both come from that one list.
"""

from __future__ import annotations

import enum
import hashlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from noisefx.passes.api import BuildContext, Pass


class Phase(enum.IntEnum):
    """When a pass draws, and the GL state it gets unless it declares its own.

    BACKGROUND: no depth test or write (the sky). OPAQUE: depth test and write (landscape,
    occluders). Then the host copies depth into a sampled texture. TRANSLUCENT: depth test on,
    write off, blending; may read the depth copy (fire, particles). The output step (exposure,
    tone map, sRGB) follows.
    """

    BACKGROUND = 0
    OPAQUE = 1
    TRANSLUCENT = 2


@dataclass(frozen=True)
class PassSpec:
    """A pass as the host and the scene schema see it.

    ``settings`` is the frozen dataclass of its scene section ``[name]`` (fields made with
    :func:`noisefx.schema.fields.setting`); ``factory(build, settings)`` makes the pass. ``scene``
    names the bundled scene that shows it (tests render its golden); ``glsl_root`` is an extra
    folder searched for its shaders before ``glsl/`` (passes that live outside the package);
    ``point_lights(settings)`` is how many point lights the pass emits (the fire).
    """

    name: str
    settings: type
    factory: Callable[[BuildContext, Any], Pass]
    phase: Phase
    scene: str = ""
    glsl_root: Path | None = None
    point_lights: Callable[[Any], int] | None = None
    studies: str = ""         # module that registers the effect's sweeps and benchmarks

    def lights_of(self, settings: Any) -> int:
        """How many point lights this pass emits with ``settings`` (0 unless it declares
        ``point_lights``; see :mod:`noisefx.passes.lights`)."""
        return int(self.point_lights(settings)) if self.point_lights is not None else 0

    @property
    def scene_name(self) -> str:
        """The scene that shows this pass (``scene``, else the pass's name)."""
        return self.scene or self.name


def pass_seed(render_seed: int, name: str) -> int:
    """The seed of pass ``name`` in a scene with ``render.seed``: 31 bits of SHA-256 of both,
    so passes get unrelated seeds, and the same scene seed always gives the same ones."""
    digest = hashlib.sha256(f"noisefx:{int(render_seed)}:{name}".encode()).digest()
    return int.from_bytes(digest[:4], "little") & 0x7FFFFFFF
