"""The limits and layouts the particles' Python and GLSL share, in one place.

Python owns every value here; every program of the particles is compiled with
:data:`GLSL_DEFINES`, and the GLSL only checks that they are defined (``#ifndef X`` /
``#error``), as ``glsl/lib/occluders.glsl`` does for the solids' limits.
``tests/test_particles_limits.py`` builds every program variant and checks what the driver
reports (uniform array lengths, the transform-feedback stride, the state's attributes and
varyings) against these values.

- :data:`MAX_EMITTERS`: ``[[particles.emitters]]`` tables, the emitter uniform arrays' length
  (``glsl/particles/emitters.glsl``; the voxels' channel colours are one more: the smoke's).
- :data:`MAX_FLUID_SOURCES`: heat sources of the grid fluid (``glsl/particles/fluid/
  advect.comp``'s arrays).
- :data:`MAX_SUBSTEPS`: the step's substep loop bound, the largest ``max_substeps``.
- :data:`SHAPES`: emitter shape name -> the id ``glsl/particles/step.glsl`` switches on.
- :data:`INTEGRATORS`: integrator names; the index is ``PARTICLES_INTEGRATOR``.
- :data:`SKIN`: how far outside a solid's surface a particle is pushed (metres).
- :data:`SPRITE_PATHS`: how ``render = "sprites"`` draws them (``sprites``: GL points or the
  compute splat).
- the sprites' footprint (:data:`SPRITE_PX`: the smallest and largest diameter in pixels, as
  the points and the splat draw it) and the sprite splat's layout (:data:`SPRITE_GROUP`
  invocations per work group, one per particle; :data:`SPRITE_TILE`: a sprite whose pixel box
  is wider or taller than this goes to the tiled kernel, one work group of
  ``SPRITE_TILE``:sup:`2` invocations per sprite; :data:`SPRITE_MAX_SCALE`: the finest
  fixed-point scale of its sums, :data:`SPRITE_WORDS` 32-bit sums per pixel);
  :data:`SPRITE_LIGHT_MAX`: the most irradiance a lit sprite takes per channel, so the
  splat's sums stay bounded).
- the compute kernels' layouts: work-group sizes (:data:`FLUID_GROUP` for every fluid kernel,
  :data:`SPLAT_GROUP` and :data:`RESOLVE_GROUP` for the voxel splat and resolve,
  :data:`BAKE_GROUP` for the vortex bake), the image units they bind just before a dispatch
  (:data:`FLUID_IMAGES`, :data:`VOXEL_IMAGES`, :data:`BAKE_IMAGE` and the key bakes'
  :data:`BAKE_KEY_IMAGES`; not Slots-managed: texture
  units are) and :data:`VOXEL_BRICK` (voxels per edge of an occupancy brick).
- the steppers (:data:`STEPPERS`, ``particles.stepper``: ``auto`` picks ``compute`` on
  llvmpipe, ``feedback`` elsewhere) and the compute stepper's work group
  (:data:`STEP_GROUP` invocations, one per particle; ``glsl/particles/step.comp``).
- the particle state (:data:`STATE`): one record per particle in the two state buffers (the
  transform feedback's interleaved varyings, the compute stepper's words), ``pos_age``
  (position in simulation coordinates + age), ``vel_life`` (velocity + lifetime), ``gen``
  (generation); its numpy dtype, moderngl format, byte and word sizes,
  the step's attribute and varying names all follow from :data:`STATE`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

MAX_EMITTERS = 8
MAX_FLUID_SOURCES = 32
MAX_SUBSTEPS = 64
SHAPES: Mapping[str, int] = {"point": 0, "disk": 1, "sphere": 2}
INTEGRATORS = ("euler", "rk2", "rk4")
SKIN = 1e-4
FLUID_GROUP = (8, 4, 2)
FLUID_IMAGES: Mapping[str, int] = {"STATE": 0, "STATE_OUT": 1, "INFO": 2, "DIV": 3,
                                   "PRESSURE": 4, "PRESSURE_OUT": 5, "CURL": 6}
SPLAT_GROUP = 128
RESOLVE_GROUP = (8, 8, 4)
VOXEL_BRICK = 4
VOXEL_MAX_SAMPLES = 4096          # march samples per voxel ray (longer steps beyond, same integral)
VOXEL_IMAGES: Mapping[str, int] = {"VOLUME": 0, "BRICKS": 1}
BAKE_GROUP = 32
BAKE_IMAGE = 0
BAKE_KEY_IMAGES = (1, 2)
SPRITE_PATHS = ("points", "splat")
SPRITE_PX = (1.0, 64.0)
SPRITE_GROUP = 64
SPRITE_TILE = 8
SPRITE_MAX_SCALE = 1 << 24
SPRITE_WORDS = 3
SPRITE_LIGHT_MAX = 32.0
STEPPERS = ("auto", "feedback", "compute")
STEP_GROUP = 64


@dataclass(frozen=True)
class StateField:
    """One field of the particle state: ``name``, ``count`` 32-bit components of ``kind``
    (``"f"`` float, ``"u"`` uint); GLSL ``vec4`` / ``uint``."""

    name: str
    count: int
    kind: str

    @property
    def glsl(self) -> str:
        """The GLSL type of the field (``in_<name>`` / ``out_<name>`` in the step)."""
        if self.count == 1:
            return {"f": "float", "u": "uint"}[self.kind]
        return {"f": "vec", "u": "uvec"}[self.kind] + str(self.count)


STATE = (StateField("pos_age", 4, "f"), StateField("vel_life", 4, "f"),
         StateField("gen", 1, "u"))
STATE_DTYPE = np.dtype([(f.name, f"<{f.kind}4", (f.count,)) if f.count > 1
                        else (f.name, f"<{f.kind}4") for f in STATE])
STATE_BYTES = STATE_DTYPE.itemsize
STATE_WORDS = STATE_BYTES // 4
ATTRIBUTES = tuple(f"in_{f.name}" for f in STATE)
VARYINGS = tuple(f"out_{f.name}" for f in STATE)


def state_format(fields: Sequence[str] | None = None) -> str:
    """The moderngl buffer format of the state reading only ``fields`` (default: all), the
    others skipped as padding: ``"4f 4f 1u"``, or ``"4f 4f 4x"`` for pos_age and vel_life."""
    keep = {f.name for f in STATE} if fields is None else set(fields)
    return " ".join(f"{f.count}{f.kind}" if f.name in keep else f"{4 * f.count}x"
                    for f in STATE)


def state_word(name: str) -> int:
    """The 32-bit word at which field ``name`` starts in a particle's record."""
    return int(STATE_DTYPE.fields[name][1]) // 4


GLSL_DEFINES: Mapping[str, int | float] = {
    "MAX_EMITTERS": MAX_EMITTERS,
    "MAX_FLUID_SOURCES": MAX_FLUID_SOURCES,
    "PARTICLES_MAX_SUBSTEPS": MAX_SUBSTEPS,
    "PARTICLES_SKIN": SKIN,
    **{f"PARTICLES_SHAPE_{name.upper()}": i for name, i in SHAPES.items()},
    **{f"PARTICLES_{name.upper()}": i for i, name in enumerate(INTEGRATORS)},
    "PARTICLES_STEP_GROUP": STEP_GROUP,
    "PARTICLES_STATE_WORDS": STATE_WORDS,
    **{f"PARTICLES_STATE_{f.name.upper()}": state_word(f.name) for f in STATE},
    **{f"FLUID_GROUP_{a}": n for a, n in zip("XYZ", FLUID_GROUP, strict=True)},
    **{f"FLUID_IMAGE_{name}": unit for name, unit in FLUID_IMAGES.items()},
    "VOXEL_SPLAT_GROUP": SPLAT_GROUP,
    **{f"VOXEL_RESOLVE_GROUP_{a}": n for a, n in zip("XYZ", RESOLVE_GROUP, strict=True)},
    "VOXEL_BRICK": VOXEL_BRICK,
    "VOXEL_MAX_SAMPLES": VOXEL_MAX_SAMPLES,
    **{f"VOXEL_IMAGE_{name}": unit for name, unit in VOXEL_IMAGES.items()},
    "VORTEX_BAKE_GROUP": BAKE_GROUP,
    "VORTEX_BAKE_IMAGE": BAKE_IMAGE,
    **{f"VORTEX_BAKE_KEY_IMAGE_{i}": unit for i, unit in enumerate(BAKE_KEY_IMAGES)},
    "SPRITE_MIN_PX": SPRITE_PX[0],
    "SPRITE_MAX_PX": SPRITE_PX[1],
    "SPRITE_SPLAT_GROUP": SPRITE_GROUP,
    "SPRITE_SPLAT_TILE": SPRITE_TILE,
    "SPRITE_SPLAT_WORDS": SPRITE_WORDS,
    "SPRITE_LIGHT_MAX": SPRITE_LIGHT_MAX,
}


def integrator_id(name: str) -> int:
    """``PARTICLES_INTEGRATOR`` for integrator ``name`` (its index in :data:`INTEGRATORS`)."""
    return INTEGRATORS.index(name)
