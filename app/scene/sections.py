"""The fixed sections of every scene: ``[render]`` (output image, fixed clock, output step),
``[camera]`` (a static pose or a keyframed path, :mod:`noisefx.scene.camera_path`) and
``[light]`` (the sun). Every pass adds one optional section of its own, declared beside the
pass."""

# setting() returns dataclasses.Field objects (like field()); RUF009 cannot see that.
# ruff: noqa: RUF009

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

from noisefx.scene.camera_path import FOV, POINT, Keyframe, track
from noisefx.schema.fields import Differ, Greater, Increasing, NotParallel, Rule, setting
from noisefx.schema.kinds import Choice, Float, Int, Tables, Vec

Vec3 = tuple[float, float, float]

RGB = Vec(3, Float(0.0, 1.0), label="RGB")
MIN_SIZE, MAX_SIZE = 16, 8192      # pixels per side of render.size
MAX_FRAME = 10**9                  # the last frame index a command renders or seeks to: t <= 1e9 s
                                   # (render.fps >= 1), far inside the noise's 64-bit lattice
MIN_SCALE = 0.25                   # render.scale's floor (a quarter of the pixels per side)
UPSCALERS = ("easu_rcas", "easu", "bilinear")   # render.upscaler, noisefx.gl.upscale
DIRECTION = Vec(3, Float(), nonzero=True, normalize=True)


@dataclass(frozen=True)
class RenderSection:
    """Output image, fixed clock (frame `i` is rendered at `t = i / fps`; simulations step by
    `1 / fps`) and the output step."""

    size: tuple[int, int] = setting((640, 360), Vec(2, Int(MIN_SIZE, MAX_SIZE)),
                                    "image width and height in pixels")
    fps: float = setting(30.0, Float(1.0, 240.0), "frames per second of the fixed clock",
                         live="resimulate")
    seed: int = setting(0, Int(0, 2**31 - 1),
                        "scene seed: every pass derives its own from it and its name",
                        live="resimulate")
    background: Vec3 = setting((0.0, 0.0, 0.0), RGB,
                               "sRGB colour behind everything when no pass covers a pixel",
                               live="uniform")
    exposure: float = setting(1.0, Float(0.01, 16.0),
                              "output step: scale on the linear image before tone mapping",
                              live="uniform")
    scale: float = setting(1.0, Float(MIN_SCALE, 1.0),
                           "render scale: every pass draws into targets of scale x size and "
                           "the output step upscales to the full size (render.upscaler); at 1 "
                           "there is no upscale and the image is the unscaled one",
                           live="uniform")
    upscaler: str = setting("easu_rcas", Choice(UPSCALERS),
                            "how the output step upscales below render.scale 1: an "
                            "edge-adaptive upscale then a limited sharpen (easu_rcas), the "
                            "upscale alone (easu), or plain bilinear (the control)",
                            live="uniform")
    snapshot_every: int = setting(0, Int(0, 100_000),
                                  "simulation snapshots every N frames (0: none); rendering "
                                  "an earlier frame then replays at most N steps (without "
                                  "render.snapshot_memory_mb every snapshot is kept: memory "
                                  "grows with the frames reached)", live="uniform")
    snapshot_memory_mb: float = setting(0.0, Float(0.0, 1_000_000.0),
                                        "MiB the simulation snapshots may hold (0: no cap); "
                                        "when over, every other one goes and the interval "
                                        "doubles, so a seek replays fewer steps than the "
                                        "interval, which stays within twice the even spacing "
                                        "of the frames reached", live="uniform")

    @property
    def render_size(self) -> tuple[int, int]:
        """The passes' target size: ``size`` x ``scale``, rounded, at least 1 pixel a side."""
        return scaled_size(self.size, self.scale)

    @property
    def snapshot_budget(self) -> int:
        """``snapshot_memory_mb`` in bytes (0: no cap), the Stepper's ``snapshot_budget``."""
        return int(self.snapshot_memory_mb * 2**20)


def scaled_size(size: tuple[int, int], scale: float) -> tuple[int, int]:
    """``size`` x ``scale`` rounded to whole pixels (at least 1); ``size`` itself at 1."""
    if scale >= 1.0:
        return int(size[0]), int(size[1])
    return max(1, round(size[0] * scale)), max(1, round(size[1] * scale))


@dataclass(frozen=True)
class CameraSection:
    """Perspective camera: a static pose, or a keyframed path (``[[camera.path]]``) in seconds."""

    position: Vec3 = setting((0.0, 1.5, 6.0), POINT, "eye point in world units (static pose)",
                             live="uniform")
    target: Vec3 = setting((0.0, 1.0, 0.0), POINT, "point looked at (static pose)", live="uniform")
    up: Vec3 = setting((0.0, 1.0, 0.0), DIRECTION, "up vector; not parallel to the view",
                       live="uniform")
    fov: float = setting(50.0, FOV, "vertical field of view in degrees", live="uniform")
    near: float = setting(0.1, Float(0.0, lo_open=True), "near clip distance", live="uniform")
    far: float = setting(1000.0, Float(0.0, lo_open=True), "far clip distance; > near",
                         live="uniform")
    path: tuple[Keyframe, ...] = setting((), Tables(Keyframe),
                                         "keyframes; when present they replace the static pose",
                                         default_doc="none", live="uniform")
    path_interp: str = setting("linear", Choice(("linear", "smooth")),
                               "path interpolation: piecewise linear, or smooth (C1 cubic)",
                               live="uniform")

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
        pos = track(times, [k.position for k in self.path], t, smooth)
        tgt = track(times, [k.target for k in self.path], t, smooth)
        fovs = [(self.fov if k.fov is None else k.fov,) for k in self.path]
        (fov,) = track(times, fovs, t, smooth)
        fov = min(max(fov, FOV.lo), FOV.hi)  # type: ignore[type-var]
        return pos, tgt, self.up, fov  # type: ignore[return-value]


@dataclass(frozen=True)
class LightSection:
    """The sun: one directional light shared by every pass."""

    direction: Vec3 = setting((0.4, 0.5, -0.75), DIRECTION,
                              "direction towards the sun", live="uniform")
    color: Vec3 = setting((1.0, 0.96, 0.88), RGB, "sRGB colour of the sunlight", live="uniform")
    intensity: float = setting(1.0, Float(0.0, 100.0), "multiplier on color", live="uniform")
    ambient: float = setting(0.15, Float(0.0, 1.0), "share of uniform sky light in shading",
                             live="uniform")
