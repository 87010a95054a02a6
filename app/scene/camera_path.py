"""Camera paths: keyframes (``[[camera.path]]``) and how a keyframed track is sampled in time
(piecewise linear, or a C1 cubic Hermite through every key)."""

# setting() returns dataclasses.Field objects (like field()); RUF009 cannot see that.
# ruff: noqa: RUF009

from __future__ import annotations

import bisect
from dataclasses import dataclass
from typing import ClassVar

from noisefx.passes.world import POINT
from noisefx.schema.fields import Differ, Rule, setting
from noisefx.schema.kinds import REQUIRED, Float

Vec3 = tuple[float, float, float]
# World coordinates are bounded so that they stay exact enough in the shaders' float32.
FOV = Float(1.0, 179.0)


@dataclass(frozen=True)
class Keyframe:
    """One camera keyframe: where the camera is at ``time`` seconds."""

    time: float = setting(REQUIRED, Float(0.0), "seconds; strictly increasing across keyframes")
    position: Vec3 = setting(REQUIRED, POINT, "eye point in world units")
    target: Vec3 = setting(REQUIRED, POINT, "point looked at; must differ from position")
    fov: float | None = setting(None, FOV, "vertical field of view in degrees",
                                default_doc="`camera.fov`")

    RULES: ClassVar[tuple[Rule, ...]] = (Differ("position", "target"),)


def lerp(a: tuple[float, ...], b: tuple[float, ...], u: float) -> tuple[float, ...]:
    return tuple(x + (y - x) * u for x, y in zip(a, b, strict=True))


def track(times: list[float], values: list[tuple[float, ...]], t: float,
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
        return lerp(values[i], values[i + 1], u)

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
