"""Scene access for studies: the scene layer's side of :class:`noisefx.study.harness.Scenes`.

An effect's sweeps and benchmarks live in its package, below the scene layer, so they cannot
import the loader or the host; the harness (:mod:`noisefx.analysis`) hands them a
:class:`SceneStudies` in their session instead.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import moderngl

from noisefx.passes.api import BuildContext, Services
from noisefx.paths import SCENES_ROOT
from noisefx.scene.config import SceneConfig
from noisefx.scene.host import SceneHost
from noisefx.scene.loader import load_scene, parse_document
from noisefx.scene.overrides import apply_overrides
from noisefx.scene.services import scene_services
from noisefx.scene.standalone import standalone_build
from noisefx.schema.kinds import SceneError
from noisefx.schema.override import Override


class SceneStudies:
    """Loading, overriding and hosting scenes, and standalone build contexts."""

    def load(self, ref: str) -> SceneConfig:
        return load_scene(ref)

    def with_overrides(self, config: SceneConfig, overrides: Sequence[Override]
                       ) -> SceneConfig:
        return apply_overrides(config, list(overrides))

    def document(self, raw: Mapping[str, Any], source: str = "") -> SceneConfig:
        return parse_document(dict(raw), Path(source) if source else SCENES_ROOT / "document.toml")

    def available(self, ref: str) -> bool:
        try:
            load_scene(ref)
        except SceneError:
            return False
        return True

    @contextmanager
    def host(self, ctx: moderngl.Context, config: SceneConfig) -> Iterator[SceneHost]:
        made = SceneHost(ctx, config)
        try:
            yield made
        finally:
            made.release()

    def services(self, config: SceneConfig) -> Services:
        return scene_services(config)

    def build_context(self, ctx: moderngl.Context, name: str, seed: int = 0,
                      services: Any = None) -> BuildContext:
        return standalone_build(ctx, name, seed, services)
