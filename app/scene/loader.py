"""Loading scenes: TOML text or a parsed document -> one validated, frozen
:class:`~noisefx.scene.config.SceneConfig`; bundled scenes by name."""

from __future__ import annotations

import tomllib
from collections.abc import Sequence
from pathlib import Path
from types import MappingProxyType
from typing import Any

from noisefx import paths
from noisefx.passes.spec import PassSpec
from noisefx.scene.config import SceneConfig, scene_decls
from noisefx.scene.registry import active_specs, draw_order
from noisefx.schema.fields import validate_document
from noisefx.schema.kinds import Context, SceneError, suggest


def context(source: Path, label: str | None = None) -> Context:
    base = source.resolve().parent
    return Context(label or str(source), base, (base, paths.ASSETS_ROOT))


def build(raw: dict[str, Any], ctx: Context, source: Path,
           specs: tuple[PassSpec, ...]) -> SceneConfig:
    values = validate_document(scene_decls(specs), raw, ctx)
    passes = {s.name: values[s.name] for s in draw_order(specs) if values[s.name] is not None}
    return SceneConfig(source=source, render=values["render"], camera=values["camera"],
                       light=values["light"], passes=MappingProxyType(passes), specs=specs,
                       raw=MappingProxyType(raw))


def parse_scene(text: str, source: Path, specs: Sequence[PassSpec] | None = None
                ) -> SceneConfig:
    """Parse and validate scene TOML; relative asset paths resolve from ``source``'s folder.

    ``specs``: the passes the scene may use (default: :func:`noisefx.scene.registry.active_specs`).
    """
    source = Path(source)
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SceneError(str(source), "", None, f"TOML syntax error: {exc}") from None
    return parse_document(raw, source, specs)


def parse_document(raw: dict[str, Any], source: Path, specs: Sequence[PassSpec] | None = None
                   ) -> SceneConfig:
    """Validate an already parsed TOML document (as :func:`parse_scene` does with text)."""
    source = Path(source)
    chosen = active_specs() if specs is None else tuple(specs)
    return build(raw, context(source), source.resolve(), chosen)


DEFAULT_SCENE = "showcase"  # what `noisefx demo` and `tools/run` show without a scene


def bundled_scenes() -> list[str]:
    """Names of the scenes shipped in ``assets/scenes/`` (file stems), sorted."""
    return sorted(p.stem for p in paths.SCENES_ROOT.glob("*.toml") if p.is_file())


def load_scene(ref: str | Path, specs: Sequence[PassSpec] | None = None) -> SceneConfig:
    """Load a scene from a ``.toml`` path, or by bundled name (``"sky"``).

    A ``Path``, or a string that ends in ``.toml`` or contains a path separator, is a file; any
    other string is a bundled scene name.
    """
    text_ref = str(ref)
    is_path = isinstance(ref, Path) or text_ref.endswith(".toml") or "/" in text_ref \
        or "\\" in text_ref
    if is_path:
        path = Path(ref)
    else:
        names = bundled_scenes()
        if text_ref not in names:
            near = suggest(text_ref, names)
            hint = f"did you mean '{near}'? " if near else ""
            raise SceneError(text_ref, "", text_ref,
                             f"not a bundled scene; {hint}bundled scenes: {', '.join(names)} "
                             f"(or give a path to a .toml file)")
        path = paths.SCENES_ROOT / f"{text_ref}.toml"
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise SceneError(str(path), "", None, "scene file not found") from None
    except UnicodeDecodeError as exc:
        raise SceneError(str(path), "", None, f"not UTF-8 text ({exc.reason})") from None
    except OSError as exc:
        raise SceneError(str(path), "", None, f"cannot read: {exc.strerror}") from None
    return parse_scene(text, path, specs)
