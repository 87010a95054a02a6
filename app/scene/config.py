"""Scene files: TOML in ``assets/scenes/`` -> one frozen, validated :class:`SceneConfig`.

Each ``[table]`` of the file is a frozen dataclass below whose fields are declared with
:func:`~app.scene.schema.setting` (kind, doc, default); the generic validator in
:mod:`app.scene.schema` walks them. To add a section: write its dataclass here and add one
``section(...)`` line to :class:`SceneConfig` (``is_pass=True`` for an effect the host builds
only when the table is present). The README's scene-file reference is
:func:`reference_markdown`, generated from the same declarations.
"""

# setting()/section() return dataclasses.Field objects (like field()); RUF009 cannot see that.
# ruff: noqa: RUF009

from __future__ import annotations

import bisect
import dataclasses
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar

from app import paths
from app.scene.schema import (
    REQUIRED,
    Asset,
    Choice,
    Context,
    Differ,
    Float,
    Greater,
    Increasing,
    Int,
    NotParallel,
    Rule,
    SceneError,
    Tables,
    Vec,
    markdown_reference,
    section,
    section_fields,
    setting,
    suggest,
    validate_document,
    validate_section,
)

__all__ = [
    "CameraSection", "Keyframe", "LightSection", "RenderSection", "SceneConfig", "SceneError",
    "SkySection", "bundled_scenes", "load_scene", "parse_scene", "reference_markdown",
    "with_overrides",
]

Vec3 = tuple[float, float, float]

RGB = Vec(3, Float(0.0, 1.0), label="RGB")
# World coordinates are bounded so that they stay exact enough in the shaders' float32.
POINT = Vec(3, Float(-1e6, 1e6))
DIRECTION = Vec(3, Float(), nonzero=True, normalize=True)
FOV = Float(1.0, 179.0)


@dataclass(frozen=True)
class RenderSection:
    """Output image and fixed clock (frame ``i`` is rendered at ``t = i / fps``)."""

    size: tuple[int, int] = setting((640, 360), Vec(2, Int(16, 8192)),
                                    "image width and height in pixels")
    fps: float = setting(30.0, Float(1.0, 240.0), "frames per second of the fixed clock")
    seed: int = setting(0, Int(0, 2**31 - 1), "seed of every random source (jitter, particles)")
    background: Vec3 = setting((0.0, 0.0, 0.0), RGB,
                               "sRGB colour behind everything when no pass covers a pixel")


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
class SkySection:
    """Gradient sky with a sun disc drawn where ``light.direction`` points."""

    zenith: Vec3 = setting((0.18, 0.36, 0.72), RGB, "colour straight up")
    horizon: Vec3 = setting((0.70, 0.80, 0.92), RGB, "colour at the horizon")
    ground: Vec3 = setting((0.30, 0.28, 0.25), RGB, "colour below the horizon")
    sun_size: float = setting(1.5, Float(0.05, 20.0), "angular radius of the sun disc, degrees")
    sun_glow: float = setting(0.35, Float(0.0, 1.0), "strength of the halo around the sun")
    sun_intensity: float = setting(4.0, Float(0.0, 100.0), "brightness of the disc (x color)")
    exposure: float = setting(1.0, Float(0.01, 16.0), "scale applied before tone mapping")
    gradient: Path | None = setting(
        "", Asset((".png",)),
        "PNG whose column 0 (top to bottom) replaces the zenith-to-horizon blend")


@dataclass(frozen=True)
class SceneConfig:
    """A whole scene, validated once. Pass sections are None when their table is absent."""

    source: Path
    render: RenderSection = section(RenderSection)
    camera: CameraSection = section(CameraSection)
    light: LightSection = section(LightSection)
    sky: SkySection | None = section(SkySection, is_pass=True)

    def pass_sections(self) -> dict[str, object]:
        """The present pass sections, by name, in the fixed order declared above (draw order).

        The order does not depend on the order of tables in the file.
        """
        return {f.name: getattr(self, f.name) for f in section_fields(type(self))
                if f.metadata["is_pass"] and getattr(self, f.name) is not None}


# ---------------------------------------------------------------------------------------------
# loading


def _context(source: Path, label: str | None = None) -> Context:
    base = source.resolve().parent
    return Context(label or str(source), base, (base, paths.ASSETS_ROOT))


def parse_scene(text: str, source: Path) -> SceneConfig:
    """Parse and validate scene TOML; relative asset paths resolve from ``source``'s folder."""
    source = Path(source)
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SceneError(str(source), "", None, f"TOML syntax error: {exc}") from None
    cfg: SceneConfig = validate_document(SceneConfig, raw, _context(source),
                                         source=source.resolve())
    return cfg


def bundled_scenes() -> list[str]:
    """Names of the scenes shipped in ``assets/scenes/`` (file stems), sorted."""
    return sorted(p.stem for p in paths.SCENES_ROOT.glob("*.toml") if p.is_file())


def load_scene(ref: str | Path) -> SceneConfig:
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
    return parse_scene(text, path)


def with_overrides(cfg: SceneConfig, *, size: tuple[int, int] | None = None,
                   fps: float | None = None, seed: int | None = None) -> SceneConfig:
    """``cfg`` with ``[render]`` values replaced (e.g. from the command line), validated like
    file values; errors name ``render.<key>`` and the file as ``<source> (override)``."""
    raw: dict[str, Any] = {k: v for k, v in (("size", size), ("fps", fps), ("seed", seed))
                           if v is not None}
    if not raw:
        return cfg
    ctx = _context(cfg.source, f"{cfg.source} (override)")
    render = validate_section(RenderSection, raw, ctx, "render", base=cfg.render)
    return dataclasses.replace(cfg, render=render)


_PREAMBLE = """
Scenes are TOML files; `noisefx` takes a path or the name of a bundled scene
(`assets/scenes/<name>.toml`). Every key is optional unless marked *required*.
Floats accept integers; integers accept neither floats nor booleans; NaN and ±inf are
rejected; arrays must have exactly the listed length; unknown keys and tables are errors.
Asset paths resolve relative to the scene file's folder, then the bundled assets folder,
and must stay inside one of them (no `../` or symlink escapes). Colours are sRGB (display)
values 0..1, as a colour picker shows them; passes decode them to linear light.
"""


def reference_markdown() -> str:
    """The README's scene-file reference (every section and key), generated from the schema."""
    return markdown_reference(SceneConfig, _PREAMBLE)
