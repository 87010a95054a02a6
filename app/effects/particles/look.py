"""The sprites' look over age and their light (the emitters' ``size``, ``grow``, ``fade_in``
and ``albedo``; ``glsl/particles/sprite.glsl``), shared by the GL points and the compute splat.

Only what a scene turns on is compiled: ``SPRITE_LOOK`` when an emitter's ``size`` is not 1
or its ``grow`` or ``fade_in`` not 0, ``SPRITE_LIT`` (with the scene's ``POINT_LIGHTS``) when
an emitter's ``albedo`` is not black. With every key at its default neither is defined and
the sprites are the plain ones, bit for bit. A lit sprite takes the point lights' irradiance
(isotropic: a puff faces every way, so the light below brightens the plume's underside by
distance alone) and the light from above: ``light.ambient`` (the sky) plus the sun's on an
up-facing receiver; each channel at most
:data:`~noisefx.effects.particles.limits.SPRITE_LIGHT_MAX`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from noisefx.effects.particles.limits import MAX_EMITTERS, SPRITE_LIGHT_MAX
from noisefx.passes.api import FrameInputs, linear_rgb
from noisefx.passes.lights import point_light_uniforms


def looks(settings: Any) -> bool:
    """Whether any emitter of ``settings`` (ParticlesSettings) has its own size, grows or
    fades in."""
    return any(e.grow != 0.0 or e.fade_in != 0.0 or e.size != 1.0 for e in settings.emitters)


def lit(settings: Any) -> bool:
    """Whether any emitter of ``settings`` scatters light (a non-black ``albedo``)."""
    return any(any(c != 0.0 for c in e.albedo) for e in settings.emitters)


def look_defines(settings: Any, point_lights: int) -> dict[str, int]:
    """The sprite programs' defines for ``settings`` with the scene's ``point_lights``."""
    out: dict[str, int] = {}
    if looks(settings):
        out["SPRITE_LOOK"] = 1
    if lit(settings):
        out["SPRITE_LIT"] = 1
        if point_lights > 0:
            out["POINT_LIGHTS"] = int(point_lights)
    return out


def look_uniforms(settings: Any) -> dict[str, Any]:
    """The emitters' look arrays (``u_emitter_look``, ``u_emitter_albedo``) for what is on."""
    pad = MAX_EMITTERS - len(settings.emitters)
    out: dict[str, Any] = {}
    if looks(settings):
        look = [(e.grow, e.fade_in, e.size) for e in settings.emitters] + [(0.0, 0.0, 1.0)] * pad
        out["u_emitter_look"] = np.array(look, dtype=np.float32)
    if lit(settings):
        albedo = [tuple(e.albedo) for e in settings.emitters] + [(0.0, 0.0, 0.0)] * pad
        out["u_emitter_albedo"] = np.array(albedo, dtype=np.float32)
    return out


def sky_light(frame: FrameInputs) -> tuple[float, float, float]:
    """The light from above on an up-facing receiver (linear): ``ambient`` (the sky, grey as
    the occluders' and the landscape's) + the sun's colour x intensity x max(its y, 0)."""
    up = max(float(frame.light_direction[1]), 0.0)
    sun = linear_rgb(frame.light_color)
    return tuple(float(frame.ambient + c * frame.light_intensity * up) for c in sun)


def frame_light_uniforms(settings: Any, frame: FrameInputs, point_lights: int
                         ) -> dict[str, Any]:
    """This frame's light uniforms of a lit sprite program (none when nothing is lit)."""
    if not lit(settings):
        return {}
    out: dict[str, Any] = {"u_sky_light": sky_light(frame)}
    if point_lights > 0:
        out.update(point_light_uniforms(frame.point_lights, frame.camera_position,
                                        point_lights))
    return out


def light_bound(settings: Any) -> list[tuple[float, ...]]:
    """Per emitter, the most its sprite's colour can reach per channel before the brightness
    (its colour or the smoke's, + albedo x SPRITE_LIGHT_MAX): what the splat's fixed point
    must hold. Empty when nothing is lit (the plain sprites' bound is unchanged)."""
    if not lit(settings):
        return []
    return [tuple(max(c, s) + a * SPRITE_LIGHT_MAX
                  for c, s, a in zip(e.color, settings.smoke, e.albedo, strict=True))
            for e in settings.emitters]
