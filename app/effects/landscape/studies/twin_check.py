"""The landscape's frames against its float64 twins: how a frame is taken (:class:`Shot`,
:func:`shoot`: 8-bit output, linear HDR, depth and the pass's statistics), read back as
geometry (:class:`Surface`: the depth buffer's point behind every terrain pixel,
:mod:`noisefx.study.depthview`) and compared with the twin mesh (:func:`mesh_error`,
:mod:`noisefx.effects.landscape.twin.tese`), the height field with every octave
(:func:`field_error`) and the sweep's screen-space error (:func:`screen_error`). The extreme
cases (:mod:`noisefx.effects.landscape.studies.extremes`) and ``tests/test_landscape.py``
measure with it.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from noisefx.effects.landscape.grid import grid_centre
from noisefx.effects.landscape.landscape import GL_MAX_TESS_GEN_LEVEL
from noisefx.effects.landscape.studies import error as le
from noisefx.effects.landscape.twin import tese
from noisefx.gl.rawgl import RawGL
from noisefx.passes.camera import CameraState
from noisefx.passes.spec import pass_seed
from noisefx.study.probe import image_rays, read_hdr

# -- frames ------------------------------------------------------------------------------------

@dataclasses.dataclass
class Shot:
    """One rendered frame: 8-bit output, linear HDR (float64, top row first), window depth,
    landscape stats."""

    rgb: np.ndarray
    hdr: np.ndarray
    depth: np.ndarray
    primitives: int
    counters: dict[str, float]

    def distance(self, host: Any, camera: CameraState) -> np.ndarray:
        """Each pixel's distance from the camera, metres (the host's depth convention)."""
        return host.depth.distance(self.depth, camera.near, camera.far)


def shoot(host: Any, camera: CameraState | None = None, index: int = 0) -> Shot:
    """Frame ``index`` seen from ``camera`` (default the scene's), with its statistics."""
    host.collect_stats = True
    host.frame(index, camera=camera)
    stats = {p.name: p for p in host.stats.passes} if host.stats else {}
    land = stats.get("landscape")
    return Shot(host.read_rgb(), read_hdr(host, top_first=True), host.targets.read_depth(),
                land.primitives if land else 0, dict(land.counters) if land else {})


def landscape_pass(host: Any) -> Any:
    """The host's landscape pass."""
    return next(p for spec, p, _ in host.passes if spec.name == "landscape")


def moved(cam: CameraState, offset: Any) -> CameraState:
    """``cam`` translated by ``offset`` (position and target together: the same view)."""
    o = np.asarray(offset, dtype=np.float64)
    return dataclasses.replace(cam, position=tuple(np.asarray(cam.position) + o),
                               target=tuple(np.asarray(cam.target) + o))


def finite(shot: Shot) -> dict[str, bool]:
    """The frame's HDR and depth are finite and the depth within [0, 1]."""
    return {"hdr_finite": bool(np.isfinite(shot.hdr).all()),
            "depth_ok": bool(np.isfinite(shot.depth).all() and shot.depth.min() >= 0.0
                             and shot.depth.max() <= 1.0)}


def rgb_rms(a: np.ndarray, b: np.ndarray) -> float:
    """Root mean square difference of two 8-bit images, over every channel."""
    d = a.astype(np.float64) - b.astype(np.float64)
    return float(np.sqrt(np.mean(d * d)))


# -- the terrain as geometry ----------------------------------------------------------------

@dataclasses.dataclass(frozen=True)
class Surface:
    """One frame's terrain as float64 geometry: the depth buffer's point behind every terrain
    pixel (noisefx.study.depthview.surface_points), with what the LOD twin needs."""

    shot: Shot
    view: le.ViewInfo
    mask: np.ndarray          # (h, w) terrain pixels, top row first
    world: np.ndarray         # (N, 3) world points of the terrain pixels (mask order)
    distance: np.ndarray      # (N,) metres from the camera
    rays: np.ndarray          # (h, w, 3) unit pixel rays, top row first
    focal: float              # px (the LOD formulas' focal length)
    pass_: Any                # the landscape pass (params, height bounds)
    seed: int                 # the landscape's pass seed

    @property
    def height_mid(self) -> float:
        """The middle of the pass's height bound, metres (where the octave LOD measures its
        distance from)."""
        return 0.5 * (self.pass_.height_lo + self.pass_.height_hi)


def surface_of(host: Any, camera: CameraState | None = None) -> Surface:
    """Render frame 0 from ``camera`` (default the scene's) and read its terrain back."""
    state = camera or host.camera_at(0.0)
    shot = shoot(host, state)
    frame = host.inputs(0, 0.0, state)
    view = le.ViewInfo(host.targets.size, frame.camera_position, frame.view_relative,
                       frame.projection, state.near, state.far, host.depth)
    mask = le.terrain_mask(shot.depth, host.depth)
    rel = le.surface_points(shot.depth, view)[mask]
    return Surface(shot, view, mask, rel + view.camera, np.linalg.norm(rel, axis=1),
                   image_rays(host, state)[0], frame.focal_px, landscape_pass(host),
                   pass_seed(host.config.render.seed, "landscape"))


def mesh_error(cfg: Any, surf: Surface, segments: int) -> np.ndarray:
    """|rendered height - twin mesh| (metres) at every terrain pixel, for patches each
    tessellated into ``segments`` x ``segments`` equal cells whose corners carry the LOD
    heights (:func:`noisefx.effects.landscape.twin.tese.mesh_heights`); of the two ways to
    split a cell into triangles, the smaller error counts."""
    main, anti = tese.mesh_heights(cfg.landscape, surf.pass_.params, surf.world[:, [0, 2]],
                                   surf.view.camera, surf.height_mid, surf.focal, segments)
    y = surf.world[:, 1]
    return np.minimum(np.abs(y - main), np.abs(y - anti))


def field_error(cfg: Any, surf: Surface) -> np.ndarray:
    """|rendered height - the height field with every octave| (metres) at every terrain
    pixel (noisefx.effects.landscape.studies.error.true_heights)."""
    truth = le.true_heights(surf.world[:, [0, 2]], cfg.landscape, surf.seed)
    return np.abs(surf.world[:, 1] - truth)


def screen_error(cfg: Any, surf: Surface) -> dict[str, float]:
    """The sweep's screen-space geometric error of this frame against the full height field
    (its own depth as the coverage reference: only the vertical part)."""
    return le.geometric_error(surf.shot.depth, surf.shot.depth, surf.view, cfg.landscape,
                              surf.seed)


def segments_at(ctx: Any, level: float) -> int:
    """Segments per edge of a patch tessellated at ``level`` on this context
    (:func:`noisefx.effects.landscape.twin.tese.segments_per_edge` with its
    GL_MAX_TESS_GEN_LEVEL)."""
    raw = RawGL.of(ctx)
    gl_max = raw.integer(GL_MAX_TESS_GEN_LEVEL, 64) if raw is not None else 64
    return tese.segments_per_edge(level, gl_max)


def grid_offsets(cfg: Any, surf: Surface, y: float) -> tuple[np.ndarray, np.ndarray]:
    """For every pixel ray: whether it reaches height ``y`` (going that way), and the xz
    where it does, relative to the grid centre, (h, w) and (h, w, 2). The patch grid is the
    square |offset| <= extent / 2."""
    cam = surf.view.camera
    r = surf.rays
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (y - cam[1]) / r[..., 1]
    reaches = np.isfinite(t) & (t > 0.0)
    p = cam[[0, 2]] + np.where(reaches, t, 0.0)[..., None] * r[..., [0, 2]]
    return reaches, p - grid_centre(cam[[0, 2]], cfg.landscape.patch_size)


def on_twin_mesh(mesh: np.ndarray, full: np.ndarray, surf: Surface) -> dict[str, float]:
    """How well the terrain pixels lie on the twin mesh (``mesh``: :func:`mesh_error`), seen
    side-on in px, and how far the full-octave field (``full``: :func:`field_error`) is at
    p95: the extreme cases' ``ON_MESH`` says what must hold (the check tells the tessellated
    mesh from the field it samples)."""
    px = mesh * surf.focal / surf.distance
    return {"mesh_pixels": len(mesh), "mesh_max_m": float(mesh.max()),
            "mesh_max_px": float(px.max()), "mesh_p99_px": float(np.percentile(px, 99)),
            "full_p95_m": float(np.percentile(full, 95))}
