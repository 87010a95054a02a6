"""Scene files: TOML in ``assets/scenes/`` -> one frozen, validated :class:`SceneConfig`.

The fixed sections (``[render]``, ``[camera]``, ``[light]``) are declared here; every pass adds
one optional section, declared beside the pass (its settings dataclass in its
:class:`~noisefx.passes.spec.PassSpec`; the list is :mod:`noisefx.scene.registry`). Fields are made
with :func:`~noisefx.schema.fields.setting` (kind, doc, default) and checked by the generic
validator in :mod:`noisefx.schema.fields`. ``--set section.key=value`` overrides
(:func:`apply_sets`) are merged into the parsed document and validated again with the same
checks and messages. The README's scene-file reference is :func:`reference_markdown`,
generated from the same declarations.
"""

# setting() returns dataclasses.Field objects (like field()); RUF009 cannot see that.
# ruff: noqa: RUF009

from __future__ import annotations

import bisect
import copy
import math
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any, ClassVar

from noisefx import paths
from noisefx.passes.spec import PassSpec
from noisefx.scene.registry import BUILTIN, active_specs, draw_order
from noisefx.schema.fields import (
    Differ,
    Greater,
    Increasing,
    NotParallel,
    Rule,
    SectionDecl,
    items_kind,
    setting,
    validate_document,
)
from noisefx.schema.kinds import (
    REQUIRED,
    Choice,
    Context,
    Float,
    Int,
    SceneError,
    Tables,
    Vec,
    suggest,
)
from noisefx.schema.reference import markdown_reference

__all__ = [
    "CameraSection", "Keyframe", "LightSection", "RenderSection", "SceneConfig", "SceneError",
    "apply_sets", "bundled_scenes", "load_scene", "parse_document", "parse_scene",
    "reference_markdown",
    "scene_decls", "with_overrides",
]

Vec3 = tuple[float, float, float]

RGB = Vec(3, Float(0.0, 1.0), label="RGB")
# World coordinates are bounded so that they stay exact enough in the shaders' float32.
POINT = Vec(3, Float(-1e6, 1e6))
DIRECTION = Vec(3, Float(), nonzero=True, normalize=True)
FOV = Float(1.0, 179.0)


@dataclass(frozen=True)
class RenderSection:
    """Output image, fixed clock (frame `i` is rendered at `t = i / fps`; simulations step by
    `1 / fps`) and the output step."""

    size: tuple[int, int] = setting((640, 360), Vec(2, Int(16, 8192)),
                                    "image width and height in pixels")
    fps: float = setting(30.0, Float(1.0, 240.0), "frames per second of the fixed clock")
    seed: int = setting(0, Int(0, 2**31 - 1),
                        "scene seed: every pass derives its own from it and its name")
    background: Vec3 = setting((0.0, 0.0, 0.0), RGB,
                               "sRGB colour behind everything when no pass covers a pixel")
    exposure: float = setting(1.0, Float(0.01, 16.0),
                              "output step: scale on the linear image before tone mapping")
    snapshot_every: int = setting(0, Int(0, 100_000),
                                  "simulation snapshots every N frames (0: none); rendering "
                                  "an earlier frame then replays at most N steps (every "
                                  "snapshot is kept: memory grows with the frames reached)")


@dataclass(frozen=True)
class Keyframe:
    """One camera keyframe: where the camera is at ``time`` seconds."""

    time: float = setting(REQUIRED, Float(0.0), "seconds; strictly increasing across keyframes")
    position: Vec3 = setting(REQUIRED, POINT, "eye point in world units")
    target: Vec3 = setting(REQUIRED, POINT, "point looked at; must differ from position")
    fov: float | None = setting(None, FOV, "vertical field of view in degrees",
                                default_doc="`camera.fov`")

    RULES: ClassVar[tuple[Rule, ...]] = (Differ("position", "target"),)


def _lerp(a: tuple[float, ...], b: tuple[float, ...], u: float) -> tuple[float, ...]:
    return tuple(x + (y - x) * u for x, y in zip(a, b, strict=True))


def _track(times: list[float], values: list[tuple[float, ...]], t: float,
           smooth: bool) -> tuple[float, ...]:
    """Sample a keyframed track at ``t`` (clamped to the first/last key).

    linear: piecewise linear. smooth: cubic Hermite through every key, interior tangents from
    the neighbours (Catmull-Rom for uneven spacing), zero tangents at the two ends, so the
    motion is C1 and eases in at the start and out at the end.
    """
    if t <= times[0]:
        return values[0]
    if t >= times[-1]:
        return values[-1]
    i = bisect.bisect_right(times, t) - 1  # times[i] <= t < times[i + 1]
    h = times[i + 1] - times[i]
    u = (t - times[i]) / h
    if not smooth:
        return _lerp(values[i], values[i + 1], u)

    def tangent(k: int) -> tuple[float, ...]:
        if k == 0 or k == len(times) - 1:
            return tuple(0.0 for _ in values[k])
        dt = times[k + 1] - times[k - 1]
        return tuple((b - a) / dt for a, b in zip(values[k - 1], values[k + 1], strict=True))

    m0, m1 = tangent(i), tangent(i + 1)
    u2, u3 = u * u, u * u * u
    h00, h10, h01, h11 = 2 * u3 - 3 * u2 + 1, u3 - 2 * u2 + u, -2 * u3 + 3 * u2, u3 - u2
    return tuple(h00 * p0 + h10 * h * t0 + h01 * p1 + h11 * h * t1
                 for p0, t0, p1, t1 in zip(values[i], m0, values[i + 1], m1, strict=True))


@dataclass(frozen=True)
class CameraSection:
    """Perspective camera: a static pose, or a keyframed path (``[[camera.path]]``) in seconds."""

    position: Vec3 = setting((0.0, 1.5, 6.0), POINT, "eye point in world units (static pose)")
    target: Vec3 = setting((0.0, 1.0, 0.0), POINT, "point looked at (static pose)")
    up: Vec3 = setting((0.0, 1.0, 0.0), DIRECTION, "up vector; not parallel to the view")
    fov: float = setting(50.0, FOV, "vertical field of view in degrees")
    near: float = setting(0.1, Float(0.0, lo_open=True), "near clip distance")
    far: float = setting(1000.0, Float(0.0, lo_open=True), "far clip distance; > near")
    path: tuple[Keyframe, ...] = setting((), Tables(Keyframe),
                                         "keyframes; when present they replace the static pose",
                                         default_doc="none")
    path_interp: str = setting("linear", Choice(("linear", "smooth")),
                               "path interpolation: piecewise linear, or smooth (C1 cubic)")

    RULES: ClassVar[tuple[Rule, ...]] = (
        Greater("far", "near"),
        Differ("position", "target"),
        Increasing("path", "time"),
        NotParallel("up", "position", "target", items="path"),
    )

    @property
    def duration(self) -> float:
        """Time of the last keyframe in seconds (0 without a path)."""
        return self.path[-1].time if self.path else 0.0

    def at(self, t: float) -> tuple[Vec3, Vec3, Vec3, float]:
        """``(position, target, up, fov)`` at ``t`` seconds.

        Without a path: the static pose. With one: interpolated by ``path_interp`` and clamped
        to the first/last keyframe outside their times; a keyframe without ``fov`` uses
        ``camera.fov``. Smooth interpolation can overshoot between keys, so fov is clamped to
        its allowed range.
        """
        if math.isnan(t):
            raise ValueError("camera time is NaN")
        if not self.path:
            return self.position, self.target, self.up, self.fov
        times = [k.time for k in self.path]
        smooth = self.path_interp == "smooth"
        pos = _track(times, [k.position for k in self.path], t, smooth)
        tgt = _track(times, [k.target for k in self.path], t, smooth)
        fovs = [(self.fov if k.fov is None else k.fov,) for k in self.path]
        (fov,) = _track(times, fovs, t, smooth)
        fov = min(max(fov, FOV.lo), FOV.hi)  # type: ignore[type-var]
        return pos, tgt, self.up, fov  # type: ignore[return-value]


@dataclass(frozen=True)
class LightSection:
    """The sun: one directional light shared by every pass."""

    direction: Vec3 = setting((0.4, 0.5, -0.75), DIRECTION,
                              "direction towards the sun")
    color: Vec3 = setting((1.0, 0.96, 0.88), RGB, "sRGB colour of the sunlight")
    intensity: float = setting(1.0, Float(0.0, 100.0), "multiplier on color")
    ambient: float = setting(0.15, Float(0.0, 1.0), "share of uniform sky light in shading")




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


FIXED: tuple[SectionDecl, ...] = (
    SectionDecl("render", RenderSection),
    SectionDecl("camera", CameraSection),
    SectionDecl("light", LightSection),
)


def scene_decls(specs: Sequence[PassSpec]) -> tuple[SectionDecl, ...]:
    """The document's sections: the fixed ones, then one optional section per pass spec."""
    phase = {0: "background", 1: "opaque", 2: "translucent"}

    def intro(s: PassSpec) -> str:
        if items_kind(s.settings) is not None:     # written as [[name]], one table per entry
            return (f"Optional: when the array is present the pass is built "
                    f"({phase[int(s.phase)]} phase; `{s.name} = []` builds it with none), "
                    f"when absent it is not.")
        return (f"Optional: when the table is present the pass is built "
                f"({phase[int(s.phase)]} phase), when absent it is not.")

    return FIXED + tuple(SectionDecl(s.name, s.settings, optional=True, intro=intro(s))
                         for s in specs)


# ---------------------------------------------------------------------------------------------
# loading


def _context(source: Path, label: str | None = None) -> Context:
    base = source.resolve().parent
    return Context(label or str(source), base, (base, paths.ASSETS_ROOT))


def _build(raw: dict[str, Any], ctx: Context, source: Path,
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
    return _build(raw, _context(source), source.resolve(), chosen)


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


# ---------------------------------------------------------------------------------------------
# overrides


def parse_set(text: str) -> tuple[list[str], object]:
    """``"section.key=value"`` -> (key path, value). The value is read as a TOML value
    (``2``, ``true``, ``[256, 144]``, ``"x"``); anything that is not one is a plain string, so
    ``fire.variant=flow3`` works without quotes."""
    key, sep, value_text = text.partition("=")
    parts = key.strip().split(".")
    if not sep or len(parts) < 2 or not all(p.strip() for p in parts):
        raise SceneError("--set", "", text, "expected section.key=value, e.g. sky.sun_size=2")
    if any(not p.replace("_", "").isalnum() for p in parts):
        raise SceneError("--set", key.strip(), value_text, "keys are names like sky.sun_size "
                         "(arrays of tables such as camera.path cannot be set one entry at a "
                         "time)")
    try:
        value = tomllib.loads(f"v = {value_text.strip()}")["v"]
    except tomllib.TOMLDecodeError:
        value = value_text.strip()
    return [p.strip() for p in parts], value


def apply_sets(cfg: SceneConfig, sets: Sequence[str], label: str = "--set") -> SceneConfig:
    """``cfg`` with ``section.key=value`` overrides, validated exactly like the file (same
    kinds, rules and messages; errors name the key and ``<label>`` as the file)."""
    return _override(cfg, [parse_set(text) for text in sets], label)


def _override(cfg: SceneConfig, items: Sequence[tuple[list[str], object]], label: str
              ) -> SceneConfig:
    """``cfg`` with each (key path, value) merged into its TOML document, validated again."""
    if not items:
        return cfg
    raw = copy.deepcopy(_plain(cfg.raw))
    decls = {d.name: d for d in scene_decls(cfg.specs)}
    for path, value in items:
        section = path[0]
        if section not in decls:
            near = suggest(section, decls)
            tail = f"did you mean '{near}'?" if near else "sections: " + ", ".join(decls)
            raise SceneError(label, ".".join(path), value, f"unknown section; {tail}")
        if decls[section].optional and section not in raw:
            raise SceneError(label, ".".join(path), value,
                             f"this scene has no [{section}] table; add one to the scene file "
                             "to build that pass")
        table = raw.setdefault(section, {})
        if not isinstance(table, dict):
            raise SceneError(label, ".".join(path), value,
                             f"[[{section}]] is an array of tables: change its entries in the "
                             "scene file")
        for part in path[1:-1]:
            sub = table.get(part)
            table = table.setdefault(part, {}) if sub is None else sub
            if not isinstance(table, dict):
                raise SceneError(label, ".".join(path), value, f"{part} is not a table")
        table[path[-1]] = value
    return _build(raw, _context(cfg.source, label), cfg.source, cfg.specs)


def _plain(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {k: _plain(v) for k, v in value.items()}
    return value


def with_overrides(cfg: SceneConfig, *, size: tuple[int, int] | None = None,
                   fps: float | None = None, seed: int | None = None) -> SceneConfig:
    """``cfg`` with ``[render]`` values replaced (e.g. from the command line), validated like
    file values; errors name ``render.<key>`` and the file as ``<source> (override)``."""
    items = [(["render", k], v) for k, v in (("size", size), ("fps", fps), ("seed", seed))
             if v is not None]
    return _override(cfg, items, label=f"{cfg.source} (override)")


_PREAMBLE = """
Scenes are TOML files; `noisefx` takes a path or the name of a bundled scene
(`assets/scenes/<name>.toml`). Every key is optional unless marked *required*.
Floats accept integers; integers accept neither floats nor booleans; NaN and ±inf are
rejected; arrays must have exactly the listed length; unknown keys and tables are errors.
Asset paths resolve relative to the scene file's folder, then the bundled assets folder,
and must stay inside one of them (no `../` or symlink escapes). Colours are sRGB (display)
values 0..1, as a colour picker shows them; passes decode them to linear light.
`noisefx capture|demo|report --set section.key=value` (repeatable) overrides any key with the
same checks and messages; the value is read as TOML (`2`, `true`, `[256, 144]`), else as a
string.
"""


def reference_markdown() -> str:
    """The README's scene-file reference (every section and key of the built-in passes)."""
    from noisefx.noise.settings import TABLE_TITLE, NoiseSettings

    return markdown_reference(scene_decls(BUILTIN), _PREAMBLE,
                              shared_tables=[(TABLE_TITLE, NoiseSettings)])
