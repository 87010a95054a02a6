"""The one list of passes: the scene schema (one optional section each), the draw order (by
phase, then by position here), the services, ``noisefx report`` and ``noisefx bench`` all come
from it.

A new effect adds exactly one line to :data:`BUILTIN` (its ``SPEC``) beside its package under
``app/effects/``, its GLSL folder, a bundled scene, a golden image and its docs page
(docs/adding-an-effect.md). Passes that live outside the package (plugins, the test suite's
test passes) are named in the environment variable ``NOISEFX_PASS_MODULES`` (comma-separated
modules, each with a ``SPECS`` tuple); they join the schema of scenes loaded in that process
(and ``report`` / ``bench``), never the generated reference.
"""

from __future__ import annotations

import importlib
import os
from collections.abc import Sequence

from noisefx.effects import fire, landscape, occluders, particles, sky
from noisefx.passes.spec import PassSpec

BUILTIN: tuple[PassSpec, ...] = (
    sky.SPEC,
    landscape.SPEC,
    occluders.SPEC,
    fire.SPEC,
    particles.SPEC,
)

ENV_MODULES = "NOISEFX_PASS_MODULES"
RESERVED = frozenset({"render", "camera", "light"})


def check_specs(specs: Sequence[PassSpec]) -> tuple[PassSpec, ...]:
    """``specs`` as a tuple, after checking the names are unique and not a fixed section."""
    seen: set[str] = set()
    for spec in specs:
        if spec.name in RESERVED or spec.name in seen:
            raise ValueError(f"pass name {spec.name!r} is taken (fixed section or registered "
                             "twice)")
        seen.add(spec.name)
    return tuple(specs)


def plugin_specs(modules: str) -> tuple[PassSpec, ...]:
    """The ``SPECS`` of each comma-separated module name in ``modules``."""
    found: list[PassSpec] = []
    for name in filter(None, (m.strip() for m in modules.split(","))):
        try:
            module = importlib.import_module(name)
        except ImportError as exc:
            raise ValueError(f"{ENV_MODULES}: cannot import {name!r} ({exc})") from None
        specs = getattr(module, "SPECS", None)
        if not isinstance(specs, tuple | list):
            raise ValueError(f"{ENV_MODULES}: module {name!r} has no SPECS tuple")
        found += specs
    return tuple(found)


def active_specs() -> tuple[PassSpec, ...]:
    """The built-in passes plus those of ``NOISEFX_PASS_MODULES`` (if set)."""
    return check_specs(BUILTIN + plugin_specs(os.environ.get(ENV_MODULES, "")))


def draw_order(specs: Sequence[PassSpec]) -> list[PassSpec]:
    """Specs sorted by phase; within a phase, in list order."""
    return sorted(specs, key=lambda s: (int(s.phase), list(specs).index(s)))
