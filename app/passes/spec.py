"""One declaration per pass: its name, settings dataclass, factory and phase, what it offers the
other passes, and where its studies live.

The pass registry (:mod:`noisefx.scene.registry`) is a list of these; the scene schema (one
optional section per spec, named like the pass), the draw order (by phase, then by position
in the list), the services (:class:`~noisefx.passes.api.Services`), ``noisefx report`` and
``noisefx bench`` all come from that one list.
"""

from __future__ import annotations

import enum
import hashlib
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from noisefx.gl.caps import Capabilities, GLNeed, unmet_needs
from noisefx.gl.state import GLState
from noisefx.passes.api import BuildContext, Pass
from noisefx.passes.ground import Ground
from noisefx.passes.solids import Solid


class Phase(enum.IntEnum):
    """When a pass draws, and the GL state it gets unless it declares its own.

    OPAQUE: depth test and write (landscape, occluders). BACKGROUND: drawn after them, only
    where their depth left the far plane, without writing depth (the sky: it shades only the
    pixels nothing covers). Then the host copies depth into a sampled texture. TRANSLUCENT:
    depth test on, write off, blending; may read the depth copy (fire, particles). The output
    step (exposure, tone map, sRGB) follows. The values are the draw order.
    """

    OPAQUE = 0
    BACKGROUND = 1
    TRANSLUCENT = 2


PHASE_STATE = {
    Phase.BACKGROUND: GLState(depth_test=True, at_far=True),
    Phase.OPAQUE: GLState(depth_test=True, depth_write=True),
    Phase.TRANSLUCENT: GLState(depth_test=True, depth_write=False, blend="premultiplied"),
}


def check_state(phase: Phase, state: GLState, name: str) -> None:
    """Reject a state its phase forbids: only opaque passes write depth and every one tests and
    writes it (the
    sky is drawn after them where the depth is still clear: an opaque pass that wrote none
    would vanish under it), opaque passes do not blend (they are drawn before the depth copy
    and must stay order-independent)."""
    if state.depth_write and phase is not Phase.OPAQUE:
        raise ValueError(f"pass {name}: only opaque passes may write depth")
    if phase is Phase.OPAQUE and not (state.depth_write and state.depth_test):
        raise ValueError(f"pass {name}: opaque passes test and write depth (the sky is drawn "
                         "after them where the depth is still clear; GL writes no depth "
                         "without the test)")
    if state.blend is not None and phase is Phase.OPAQUE:
        raise ValueError(f"pass {name}: opaque passes do not blend (use the translucent phase)")


@dataclass(frozen=True)
class PassSpec:
    """A pass as the host, the scene schema and the command line see it.

    ``settings`` is the frozen dataclass of its scene section ``[name]`` (fields made with
    :func:`noisefx.schema.fields.setting`); ``factory(build, settings)`` makes the pass.
    ``scene`` names the bundled scene that shows it (tests render its golden); ``glsl_root``
    is an extra folder searched for its shaders before ``glsl/`` (passes that live outside the
    package). What it offers the other passes (the host gathers it into
    :class:`~noisefx.passes.api.Services` before building any pass): ``point_lights(settings)``
    how many point lights it emits (the fire), ``solids(settings)`` the solids it places in the
    world (the occluders), ``ground(settings, seed)`` the height field it is (the
    landscape). ``studies`` is its studies package (``<package>.studies``) holding its
    ``SWEEPS`` and ``BENCHES`` (:mod:`noisefx.study.harness`), imported only by ``noisefx
    report`` and ``noisefx bench``; ``extremes`` the module holding its ``EXTREMES``
    (``<package>.studies.extremes``), its stiff and extreme cases
    (:mod:`noisefx.study.extreme`), imported only by ``noisefx report`` and the tests.
    ``requires`` is what it needs of the GL context beyond the OpenGL 4.0 core every context
    has (:class:`~noisefx.gl.caps.GLNeed`: a version, extensions, limits); the host checks
    every pass's before it builds any (:meth:`unmet`).
    Its docs page is ``docs/effects/<name>.md`` (tests/test_docs.py checks every built-in
    effect has one, linked from the README).
    """

    name: str
    settings: type
    factory: Callable[[BuildContext, Any], Pass]
    phase: Phase
    scene: str = ""
    glsl_root: Path | None = None
    point_lights: Callable[[Any], int] | None = None
    solids: Callable[[Any], Sequence[Solid]] | None = None
    ground: Callable[[Any, int], Ground] | None = None
    studies: str = ""
    extremes: str = ""
    requires: tuple[GLNeed, ...] = ()

    def unmet(self, caps: Capabilities) -> list[str]:
        """One line per need of :attr:`requires` that ``caps`` lacks (empty: it can be
        built on that context)."""
        return unmet_needs(self.requires, caps)

    def lights_of(self, settings: Any) -> int:
        """How many point lights this pass emits with ``settings`` (0 unless it declares
        ``point_lights``; see :mod:`noisefx.passes.lights`)."""
        return int(self.point_lights(settings)) if self.point_lights is not None else 0

    def ground_of(self, settings: Any, seed: int) -> Ground | None:
        """The ground this pass offers with ``settings`` and its own ``seed`` (the landscape's
        height field), or None."""
        return self.ground(settings, seed) if self.ground is not None else None

    def solids_of(self, settings: Any) -> tuple[Solid, ...]:
        """The solids this pass offers with ``settings`` (none unless it declares
        ``solids``)."""
        return tuple(self.solids(settings)) if self.solids is not None else ()

    @property
    def scene_name(self) -> str:
        """The scene that shows this pass (``scene``, else the pass's name)."""
        return self.scene or self.name


def unbuildable(specs: Sequence[PassSpec], caps: Capabilities) -> dict[str, str]:
    """The passes of ``specs`` that ``caps`` cannot build, each with what it lacks (its unmet
    needs joined by ``; and ``), in order."""
    out = {}
    for spec in specs:
        lines = spec.unmet(caps)
        if lines:
            out[spec.name] = "; and ".join(lines)
    return out


def refusal(missing: dict[str, str], caps: Capabilities, total: int) -> str:
    """The one line a scene with the ``missing`` passes (of ``total``) fails with."""
    where = f"OpenGL {caps.version_text}" + (f" on {caps.renderer}" if caps.renderer else "")
    listed = "; ".join(f"{name} needs {line}" for name, line in missing.items())
    return f"this context ({where}) cannot build {len(missing)} of {total} passes: {listed}"


def pass_seed(render_seed: int, name: str) -> int:
    """The seed of pass ``name`` in a scene with ``render.seed``: 31 bits of SHA-256 of both,
    so passes get unrelated seeds, and the same scene seed always gives the same ones."""
    digest = hashlib.sha256(f"noisefx:{int(render_seed)}:{name}".encode()).digest()
    return int.from_bytes(digest[:4], "little") & 0x7FFFFFFF
