"""What a GL context offers, and what a pass needs of it: checked before anything is built.

:class:`Capabilities` is read once from a context: its version (``ctx.version_code``), its
extension strings and the few implementation limits a need names. A :class:`GLNeed` is what
one pass (or one feature of it) requires: an OpenGL version, extensions, and limits whose
minimum the spec allows to be lower than the pass needs (OpenGL 4.3 lets a driver offer no
storage block in the vertex, tessellation and geometry stages: ``GL_MAX_*_SHADER_STORAGE_
BLOCKS`` has minimum 0 there in the implementation-dependent limit tables of the 4.3 to 4.6
core specifications). ``need.unmet(caps)`` is None
when the context has it, else one line naming the first thing missing and why the pass needs
it, e.g. ``OpenGL 4.3 (storage buffers in the step); this context has 4.1``.

The scene host checks every pass's needs (``PassSpec.requires``) before it builds any, so a
scene whose passes cannot all be built fails with the whole list, not at the first; ``noisefx
info`` lists which passes a context can build.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field

import moderngl

from noisefx.gl.rawgl import RawGL

__all__ = ["LIMIT_ENUMS", "Capabilities", "GLNeed", "unmet_needs"]

# glGetIntegerv enums of the limits a need may name (moderngl's ctx.info lacks them)
LIMIT_ENUMS: Mapping[str, int] = {
    "GL_MAX_VERTEX_SHADER_STORAGE_BLOCKS": 0x90D6,
    "GL_MAX_GEOMETRY_SHADER_STORAGE_BLOCKS": 0x90D7,
    "GL_MAX_TESS_CONTROL_SHADER_STORAGE_BLOCKS": 0x90D8,
    "GL_MAX_TESS_EVALUATION_SHADER_STORAGE_BLOCKS": 0x90D9,
    "GL_MAX_FRAGMENT_SHADER_STORAGE_BLOCKS": 0x90DA,
    "GL_MAX_COMPUTE_SHADER_STORAGE_BLOCKS": 0x90DB,
    "GL_MAX_IMAGE_UNITS": 0x8F38,
    "GL_MAX_COMPUTE_IMAGE_UNIFORMS": 0x91BD,
}


@dataclass(frozen=True)
class Capabilities:
    """A context's version (``430`` for 4.3), extension strings and the limits of
    :data:`LIMIT_ENUMS` it reports (0 where it does not know one)."""

    version: int
    extensions: frozenset[str] = field(default=frozenset(), repr=False)
    limits: Mapping[str, int] = field(default_factory=dict)
    renderer: str = ""

    @classmethod
    def of(cls, ctx: moderngl.Context) -> Capabilities:
        """Read ``ctx`` (current). The limits come through the context's own function
        pointers (:class:`noisefx.gl.rawgl.RawGL`); a context without them reports none."""
        version = int(ctx.version_code)
        raw = RawGL.of(ctx)
        limits: dict[str, int] = {}
        if raw is not None:
            for name, enum in LIMIT_ENUMS.items():
                # a limit of a feature the version lacks is 0, whatever a stub answers
                limits[name] = max(raw.integer(enum, 0), 0)
        return cls(version, frozenset(ctx.extensions), limits,
                   str(ctx.info.get("GL_RENDERER", "")))

    @property
    def version_text(self) -> str:
        """``4.1`` for 410."""
        return _version(self.version)

    def has(self, extension: str) -> bool:
        """Whether the context lists ``extension`` (e.g. ``GL_ARB_clip_control``)."""
        return extension in self.extensions

    def limit(self, name: str) -> int:
        """The limit ``name`` (of :data:`LIMIT_ENUMS`), 0 when unknown."""
        return int(self.limits.get(name, 0))


@dataclass(frozen=True)
class GLNeed:
    """What a pass needs of the context: ``version`` (e.g. 430; 0 for none), every one of
    ``extensions`` and each ``limits`` name at least its minimum; ``why`` is what it is for
    (``storage buffers in the step``)."""

    why: str
    version: int = 0
    extensions: tuple[str, ...] = ()
    limits: tuple[tuple[str, int], ...] = ()

    def __post_init__(self) -> None:
        unknown = [name for name, _ in self.limits if name not in LIMIT_ENUMS]
        if unknown:
            raise ValueError(f"GLNeed: unknown limits {unknown} (add them to LIMIT_ENUMS)")

    def unmet(self, caps: Capabilities) -> str | None:
        """None when ``caps`` has all of it, else one line: the first thing missing, why it
        is needed and what the context has."""
        if self.version and caps.version < self.version:
            return (f"OpenGL {_version(self.version)} ({self.why}); this context has "
                    f"{caps.version_text}")
        for ext in self.extensions:
            if not caps.has(ext):
                return f"{ext} ({self.why}); this context does not offer it"
        for name, minimum in self.limits:
            have = caps.limit(name)
            if have < minimum:
                return f"{name} >= {minimum} ({self.why}); this context has {have}"
        return None


def unmet_needs(needs: Iterable[GLNeed], caps: Capabilities) -> list[str]:
    """The :meth:`GLNeed.unmet` line of every need ``caps`` lacks, in order."""
    return [line for need in needs if (line := need.unmet(caps)) is not None]


def _version(code: int) -> str:
    return f"{code // 100}.{code % 100 // 10}"

