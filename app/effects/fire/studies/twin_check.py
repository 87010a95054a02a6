"""A rendered fire frame against the float64 march, pixel for pixel: the scene it is measured in,
the rays, the jitter, the occluder distances and the comparison.

The scene (:func:`document`) is the fire alone over a black background without a sky, so the
linear HDR target holds exactly what the fire adds: with premultiplied blending over black,
the HDR pixel is the march's radiance ``L``. The HDR target is RGBA16F and is read back as
float16 (:func:`noisefx.study.probe.read_hdr`: row 0 = the bottom row, as ``gl_FragCoord``);
each pixel's ray is built from the host's camera-relative inverse view-projection through the
pixel centre (:func:`noisefx.study.probe.pixel_rays`, in the same bottom-up order), as the
rasterizer interpolates the unit box's back face. :func:`twin_march` marches the same rays
through :func:`noisefx.effects.fire.twin.march.march` (float64), with the pass's float64
turbulence twin when asked. The extreme cases (:mod:`noisefx.effects.fire.studies.extremes`) and
``tests/test_fire.py`` measure with it; the tolerances were measured on llvmpipe (Mesa 22.3.6,
LLVM 15) first.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Any

import numpy as np

from noisefx.effects.fire.profile import load_profile
from noisefx.effects.fire.twin import march
from noisefx.effects.fire.twin.march import jitter_of
from noisefx.passes.camera import CameraState
from noisefx.passes.transform import rotation_matrix
from noisefx.study.probe import pixel_rays, read_hdr

SIZE = (160, 90)
FPS = 30.0
CAMERA = {"position": [0.3, 0.8, 2.2], "target": [0.0, 0.5, 0.0], "fov": 45.0,
          "near": 0.05, "far": 100.0}
UNIT = {"position": [0.1, -0.1, 0.0], "size": 1.1, "light": 0.0}
FLAT = {"weights": [0.0]}               # all octave weights zero: the undisplaced profile

# |GPU - twin| <= REL |L| + ABS per channel. The HDR target stores float16: round-to-nearest
# is within 2^-11 relative, and llvmpipe's float -> half conversion was measured at up to one
# ulp (4.9e-4 at L = 0.93, i.e. up to 2^-10 = 9.8e-4 relative just above a power of two); the
# float32 march itself (box slab test, exp, bilinear lookup) adds ~1e-6 relative. ABS covers
# the float32 rounding of the faintest pixels (the subnormal float16 range starts at 6e-5).
REL, ABS = 2e-3, 2e-5


def document(fire: dict[str, Any] | None = None, units: list[dict[str, Any]] | None = None,
             noise: dict[str, Any] | None = None, camera: dict[str, Any] | None = None,
             occluders: list[dict[str, Any]] | None = None, size: tuple[int, int] = SIZE
             ) -> dict[str, Any]:
    """A scene document: black background, no sky, one [fire] section (keys ``fire``, its
    ``units`` (default: one :data:`UNIT`) and ``[fire.noise]``), optional ``[[occluders]]``."""
    section: dict[str, Any] = {"steps": 16, "jitter": False, **(fire or {})}
    section["units"] = copy.deepcopy(units if units is not None else [UNIT])
    if noise is not None:
        section["noise"] = dict(noise)
    raw: dict[str, Any] = {
        "render": {"size": list(size), "fps": FPS, "seed": 5, "background": [0.0, 0.0, 0.0]},
        "camera": dict(camera or CAMERA),
        "fire": section,
    }
    if occluders is not None:
        raw["occluders"] = copy.deepcopy(occluders)
    return raw


def fire_pass(host: Any) -> Any:
    """The host's fire pass."""
    return next(p for spec, p, _ in host.passes if spec.name == "fire")


@dataclass
class Shot:
    """One frame: HDR radiance and window depth (both bottom row first), the camera."""

    hdr: np.ndarray
    depth: np.ndarray
    camera: CameraState


def shoot(host: Any, index: int = 0) -> Shot:
    """Render frame ``index`` on ``host`` and read it back."""
    host.frame(index)
    cam = host.camera_at(host.clock.time(index))
    return Shot(read_hdr(host), host.targets.read_depth()[::-1].astype(np.float64), cam)


def occluder_distance(host: Any, shot: Shot, dirs: np.ndarray, forward: np.ndarray
                      ) -> np.ndarray:
    """Distance along each ray to the opaque surface, from the depth buffer as the shader
    computes it (view distance / cos); inf where the depth is the clear value."""
    cam = shot.camera
    view = host.depth.distance(shot.depth.ravel(), cam.near, cam.far)
    s = view / np.maximum(dirs @ forward, 1e-6)
    return np.where(shot.depth.ravel() == host.depth.clear, np.inf, s)


def twin_unit(host: Any, cfg: Any, index: int = 0, **over: Any
              ) -> march.UnitParams:
    """The reference's parameters of unit ``index`` of ``cfg`` (``over`` replaces fields);
    the marched box's half side is the pass's (the profile's non-empty radius)."""
    s = cfg.fire
    u = s.units[index]
    values = dict(profile=load_profile(u.profile_path), position=np.asarray(u.position),
                  size=u.size, width=u.width, rotation=rotation_matrix(u.rotation),
                  roughness=s.roughness, density=s.density, intensity=s.intensity * u.intensity,
                  mode=s.integration, steps=s.steps, adaptive=s.adaptive,
                  box_width=u.width * fire_pass(host).radius[u.profile_path])
    values.update(over)
    return march.UnitParams(**values)


def twin_march(host: Any, cfg: Any, shot: Shot, *, index: int = 0,
               turbulence: bool = False, occluded: bool = False, jitter: bool | None = None,
               alpha: bool = False, turbulence_shift: float = 0.0, frame: int = 0,
               **over: Any) -> Any:
    """(L (h, w, 3), usable (h, w)) of the reference for every pixel of ``shot`` (frame
    ``frame``; with ``alpha``: (L, alpha (h, w), usable)): the host's rays, the IGN jitter when
    ``jitter`` (default ``fire.jitter``), the occluder distance from the depth buffer when
    ``occluded``, the pass's float64 turbulence twin at the frame's time (plus
    ``turbulence_shift``) when ``turbulence``. ``usable`` drops the pixels whose jitter sits at
    its fract wrap."""
    w, h = host.targets.size
    dirs, forward = pixel_rays(host, shot.camera)
    if not (dirs @ forward > 0.0).all():
        raise ValueError("a pixel's ray points behind the camera")
    origins = np.broadcast_to(np.asarray(shot.camera.position, dtype=np.float64), dirs.shape)
    jittered = cfg.fire.jitter if jitter is None else jitter
    j, usable = jitter_of(host.targets.size) if jittered else (0.5, np.ones(w * h, bool))
    s_occ = occluder_distance(host, shot, dirs, forward) if occluded else None
    turb = None
    if turbulence:
        p, t = fire_pass(host), host.clock.time(frame)

        def turb(points: np.ndarray) -> np.ndarray:
            return p.turbulence_at(points, index, t) + turbulence_shift
    unit = twin_unit(host, cfg, index, **over)
    radiance, opacity = march.march(unit, origins, dirs, s_occ=s_occ, jitter=j,
                                        turbulence=turb, t_min=1e-4)
    if alpha:
        return radiance.reshape(h, w, 3), opacity.reshape(h, w), usable.reshape(h, w)
    return radiance.reshape(h, w, 3), usable.reshape(h, w)


def twin_error(gpu: np.ndarray, twin: np.ndarray, usable: np.ndarray) -> tuple[float, float]:
    """(largest |gpu - twin| / (REL |twin| + ABS), largest |gpu - twin|) over usable pixels."""
    err = np.abs(gpu - twin)[usable]
    return float((err / (REL * np.abs(twin[usable]) + ABS)).max()), float(err.max())


