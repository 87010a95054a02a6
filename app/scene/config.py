"""A whole scene, validated once: :class:`SceneConfig` (the fixed sections and one optional
section per pass spec) and the document's declarations (:func:`scene_decls`).

Scene files are TOML in ``assets/scenes/``; :mod:`noisefx.scene.loader` parses and validates
them, :mod:`noisefx.scene.overrides` applies ``--set section.key=value``, and
:mod:`noisefx.scene.docs` generates the scene-file reference from the same declarations. Fields
are made with :func:`~noisefx.schema.fields.setting` (kind, doc, default) and checked by the
generic validator in :mod:`noisefx.schema.fields`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from noisefx.passes.spec import PassSpec, Phase
from noisefx.scene.registry import BUILTIN
from noisefx.scene.sections import CameraSection, LightSection, RenderSection
from noisefx.schema.fields import SectionDecl, items_kind


@dataclass(frozen=True)
class SceneConfig:
    """A whole scene, validated once.

    ``passes`` holds the present pass sections by name, in draw order (phase, then registry
    order); ``config.<pass name>`` is that pass's settings, or None when its table is absent.
    ``specs`` is the pass list the scene was validated against; ``raw`` the TOML document
    (with ``--set`` overrides merged), kept so overrides are validated like the file.
    """

    source: Path
    render: RenderSection = field(default_factory=RenderSection)
    camera: CameraSection = field(default_factory=CameraSection)
    light: LightSection = field(default_factory=LightSection)
    passes: Mapping[str, Any] = field(default_factory=dict)
    specs: tuple[PassSpec, ...] = field(default=BUILTIN, compare=False, repr=False)
    raw: Mapping[str, Any] = field(default_factory=dict, compare=False, repr=False)

    def __getattr__(self, name: str) -> Any:
        # only called for names that are not fields: pass sections by name
        if name.startswith("__"):
            raise AttributeError(name)
        specs = self.__dict__.get("specs", ())
        if any(s.name == name for s in specs):
            return self.__dict__["passes"].get(name)
        raise AttributeError(f"{type(self).__name__} has no section or pass {name!r}")

    def pass_sections(self) -> dict[str, Any]:
        """The present pass sections, by name, in draw order (not the order in the file)."""
        return dict(self.passes)

    def spec(self, name: str) -> PassSpec:
        return next(s for s in self.specs if s.name == name)

    def with_pass(self, name: str, settings: Any) -> SceneConfig:
        """This scene with pass ``name``'s section replaced (the same draw order)."""
        passes = {n: settings if n == name else s for n, s in self.passes.items()}
        return dataclasses.replace(self, passes=passes)


FIXED: tuple[SectionDecl, ...] = (
    SectionDecl("render", RenderSection),
    SectionDecl("camera", CameraSection),
    SectionDecl("light", LightSection),
)


def scene_decls(specs: Sequence[PassSpec]) -> tuple[SectionDecl, ...]:
    """The document's sections: the fixed ones, then one optional section per pass spec."""
    phase = {int(p): p.name.lower() for p in Phase}

    def intro(s: PassSpec) -> str:
        if items_kind(s.settings) is not None:     # written as [[name]], one table per entry
            return (f"Optional: when the array is present the pass is built "
                    f"({phase[int(s.phase)]} phase; `{s.name} = []` builds it with none), "
                    f"when absent it is not.")
        return (f"Optional: when the table is present the pass is built "
                f"({phase[int(s.phase)]} phase), when absent it is not.")

    return FIXED + tuple(SectionDecl(s.name, s.settings, optional=True, intro=intro(s))
                         for s in specs)
