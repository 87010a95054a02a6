"""The landscape's stiff and extreme cases, and the float64 geometry they are measured with: a
camera below the ground and 10 km up, tessellation targets 0.01 and 1e4 px, 0 and 16
octaves, and far origins 1.0e7 and 1.39e7 m out.

Each renders the grazing scene (a level camera 3 m above fBm hills looking at a 4 km horizon)
at 320x180 without its sky, reads the depth buffer back as world points
(:class:`Surface`, :mod:`noisefx.passes.depthview`) and compares them with float64 twins: the
mesh the tessellator should have made (:func:`mesh_error`: cells with LOD heights at their
corners), the height field with every octave (:func:`field_error`), the sweep's screen-space
error (:func:`screen_error`). Every tolerance was measured on llvmpipe (Mesa 22.3.6, LLVM 15)
first; the measured values are in the docstrings. Run by ``tests/test_extremes.py`` and
``noisefx report extremes``.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from noisefx.effects.landscape import error as le
from noisefx.effects.landscape import lod
from noisefx.effects.landscape.grid import grid_centre
from noisefx.effects.landscape.landscape import GL_MAX_TESS_GEN_LEVEL
from noisefx.gl.rawgl import RawGL
from noisefx.noise import ref_fractal
from noisefx.noise.origin import period_vectors
from noisefx.passes.camera import CameraState
from noisefx.passes.extreme import ExtremeCase, Measured
from noisefx.passes.probe import image_rays, read_hdr
from noisefx.passes.spec import pass_seed
from noisefx.passes.study import Session
from noisefx.schema.fields import plain_document

SIZE = (320, 180)
GRAZING = "landscape_grazing"

# Largest vertical distance from the twin mesh, seen side-on (metres * focal_px / distance),
# px: a twentieth of a pixel is what rasterization's sub-pixel vertex snapping (1/256 px on
# llvmpipe) and float32 depth leave of an exact mesh; measured <= 0.018 px.
MESH_PX = 0.05


# -- scenes and frames -------------------------------------------------------------------------

def scene(session: Session, name: str, *sets: str, size: tuple[int, int] = SIZE) -> Any:
    """Bundled scene ``name`` at ``size`` with ``sets``, its [sky] table dropped from the
    document before it is validated (the pass is then not built at all)."""
    base = session.scene(name)
    raw = plain_document(base.raw)
    raw.pop("sky", None)
    cfg = session.document(raw, str(base.source))
    return session.with_sets(cfg, [f"render.size=[{size[0]}, {size[1]}]", *sets])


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


# -- the terrain as geometry, and its twins ------------------------------------------------------

def twin_height(cfg: Any, params: Any, x: np.ndarray, z: np.ndarray, count: float) -> np.ndarray:
    """float64 twin of the GPU height (grid centre at the origin) with ``count`` octaves."""
    s = cfg.landscape
    pts = np.column_stack([np.ravel(x), np.ravel(z)]) / s.noise.scale
    return s.height_scale * ref_fractal.noise_octaves2(
        pts, count, seed=params.seed, hash=params.hash, weights=params.weights,
        lacunarity=params.lacunarity, octaves=params.octaves)


@dataclasses.dataclass(frozen=True)
class Surface:
    """One frame's terrain as float64 geometry: the depth buffer's point behind every terrain
    pixel (noisefx.passes.depthview.surface_points), with what the LOD twin needs."""

    shot: Shot
    view: le.ViewInfo
    mask: np.ndarray          # (h, w) terrain pixels, top row first
    world: np.ndarray         # (N, 3) world points of the terrain pixels (mask order)
    distance: np.ndarray      # (N,) metres from the camera
    rays: np.ndarray          # (h, w, 3) unit pixel rays, top row first
    focal: float              # px (the LOD formulas' focal length)
    pass_: Any                # the landscape pass (params, height bounds)
    seed: int                 # the landscape's pass seed


def surface_of(host: Any, camera: CameraState | None = None) -> Surface:
    """Render frame 0 from ``camera`` (default the scene's) and read its terrain back."""
    state = camera or host.camera_at(0.0)
    shot = shoot(host, state)
    frame = host.inputs(0, 0.0, state)
    view = le.ViewInfo(host.size, frame.camera_position, frame.view_relative,
                       frame.projection, state.near, state.far, host.depth)
    mask = le.terrain_mask(shot.depth, host.depth)
    rel = le.surface_points(shot.depth, view)[mask]
    return Surface(shot, view, mask, rel + view.camera, np.linalg.norm(rel, axis=1),
                   image_rays(host, state)[0], frame.focal_px, landscape_pass(host),
                   pass_seed(host.config.render.seed, "landscape"))


def lod_heights(cfg: Any, surf: Surface, xz: np.ndarray) -> np.ndarray:
    """float64 twin of the evaluation shader's height at world ``xz`` (N, 2): the fractal
    with the octave count the LOD gives there (``landscape_lod_distance`` and
    ``landscape_octaves`` in glsl/landscape/common.glsl; lod.octave_count). Octave floor(c)
    fades in with frac(c), so between whole counts the height is linear in c."""
    s, lp = cfg.landscape, surf.pass_
    cam = surf.view.camera
    mid = 0.5 * (lp.height_lo + lp.height_hi)
    d = np.sqrt((xz[:, 0] - cam[0]) ** 2 + (cam[1] - mid) ** 2 + (xz[:, 1] - cam[2]) ** 2)
    counts = np.full(len(xz), s.octaves)
    if s.octave_lod:
        counts = lod.octave_count(d, scale=s.noise.scale, focal=surf.focal,
                                  octave_px=s.octave_px, lacunarity=lp.params.lacunarity,
                                  lo=s.min_octaves, hi=s.octaves)
    out = np.empty(len(xz))
    whole = np.floor(counts)
    for k in np.unique(whole):
        at = whole == k
        lo = twin_height(cfg, lp.params, xz[at, 0], xz[at, 1], float(k))
        hi = twin_height(cfg, lp.params, xz[at, 0], xz[at, 1], float(k) + 1.0)
        out[at] = lo + (counts[at] - k) * (hi - lo)
    return out


def mesh_error(cfg: Any, surf: Surface, segments: int) -> np.ndarray:
    """|rendered height - twin mesh| (metres) at every terrain pixel, for patches each
    tessellated into ``segments`` x ``segments`` equal cells whose corners carry
    :func:`lod_heights`. A cell is two flat triangles split along one of its diagonals (which
    one is the tessellator's choice: GL leaves it to the implementation), so the smaller of
    the two diagonals' errors counts."""
    s = cfg.landscape
    centre = grid_centre(surf.view.camera[[0, 2]], s.patch_size)
    cell = s.patch_size / segments
    local = (surf.world[:, [0, 2]] - centre) / cell
    ij = np.floor(local)
    u, v = (local - ij).T
    corners = np.concatenate([(ij + ab) * cell + centre for ab in ((0, 0), (1, 0), (0, 1),
                                                                    (1, 1))])
    unique, back = np.unique(corners, axis=0, return_inverse=True)
    h00, h10, h01, h11 = lod_heights(cfg, surf, unique)[back.ravel()].reshape(4, -1)
    main = np.where(u >= v, h00 + u * (h10 - h00) + v * (h11 - h10),
                    h00 + v * (h01 - h00) + u * (h11 - h01))          # split 00-11
    anti = np.where(u + v <= 1.0, h00 + u * (h10 - h00) + v * (h01 - h00),
                    h11 + (1.0 - u) * (h01 - h11) + (1.0 - v) * (h10 - h11))   # split 10-01
    y = surf.world[:, 1]
    return np.minimum(np.abs(y - main), np.abs(y - anti))


def field_error(cfg: Any, surf: Surface) -> np.ndarray:
    """|rendered height - the height field with every octave| (metres) at every terrain
    pixel (noisefx.effects.landscape.error.true_heights)."""
    truth = le.true_heights(surf.world[:, [0, 2]], cfg.landscape, surf.seed)
    return np.abs(surf.world[:, 1] - truth)


def screen_error(cfg: Any, surf: Surface) -> dict[str, float]:
    """The sweep's screen-space geometric error of this frame against the full height field
    (its own depth as the coverage reference: only the vertical part)."""
    return le.geometric_error(surf.shot.depth, surf.shot.depth, surf.view, cfg.landscape,
                              surf.seed)


def segments_at(ctx: Any, level: float) -> int:
    """Segments per edge of a patch tessellated at ``level`` with fractional_odd_spacing: the
    level clamped to [1, GL_MAX_TESS_GEN_LEVEL - 1] and rounded up to an odd integer (GL 4.6
    section 11.2.2); an odd whole level gives that many equal segments."""
    raw = RawGL.of(ctx)
    gl_max = raw.integer(GL_MAX_TESS_GEN_LEVEL, 64) if raw is not None else 64
    n = math.ceil(min(max(level, 1.0), gl_max - 1.0))
    return n if n % 2 == 1 else n + 1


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
    p95: :data:`ON_MESH` says what must hold (the check tells the tessellated mesh from the
    field it samples)."""
    px = mesh * surf.focal / surf.distance
    return {"mesh_pixels": len(mesh), "mesh_max_m": float(mesh.max()),
            "mesh_max_px": float(px.max()), "mesh_p99_px": float(np.percentile(px, 99)),
            "full_p95_m": float(np.percentile(full, 95))}


ON_MESH = {
    "over 10000 terrain pixels": lambda v: v["mesh_pixels"] > 10000,
    f"on the twin mesh within {MESH_PX} px": lambda v: v["mesh_max_px"] <= MESH_PX,
    "the full field 10x farther off at p95": lambda v: v["full_p95_m"] >= 10 * v["mesh_max_m"],
}
FINITE = {"finite": lambda v: v["hdr_finite"], "depth finite, in [0, 1]": lambda v: v["depth_ok"]}


def _mesh_text(v: Mapping[str, Any]) -> str:
    return (f"twin mesh max {v['mesh_max_m']:.2e} m = {v['mesh_max_px']:.2e} px side-on; full "
            f"field p95 {v['full_p95_m']:.3g} m; {v['mesh_pixels']} px")


# -- the cases ---------------------------------------------------------------------------------

def _run_below(session: Session) -> Measured:
    """60 m under the origin (the terrain is 0 there): the underside is drawn (no back-face
    culling). Every ray that rises to the height bound's top above the grid crosses the
    surface on the way (it starts below it and ends above it), so it must show terrain
    (measured: all of them); against the height field with every octave the sweep's
    screen-space error is p95 <= target_px / 4, max <= target_px: triangles of ~target_px on
    screen cannot sit farther from the field than their own size, and each dropped octave
    (shorter than octave_px on screen) is ~2.4 % of its wavelength high (measured: 25164
    pixels, 44 %, must show terrain; error p95 0.37, max 0.85 px; from 3 m above, 1.23 and
    3.19 px)."""
    cfg = scene(session, GRAZING)
    with session.host(cfg) as host:
        cam = moved(host.camera_at(0.0), (0.0, -63.0, 0.0))
        surf = surface_of(host, cam)
    ground = float(twin_height(cfg, surf.pass_.params, np.array([0.0]), np.array([0.0]),
                               12.0)[0])
    reaches, offset = grid_offsets(cfg, surf, surf.pass_.height_hi)
    must = reaches & (np.abs(offset) <= 0.5 * cfg.landscape.extent).all(axis=-1)
    err = screen_error(cfg, surf)
    v = {**finite(surf.shot), "below": ground > cam.position[1],
         "must_share": float(must.mean()), "must": int(must.sum()),
         "missing": int((must & ~surf.mask).sum()), **err,
         "target_px": cfg.landscape.target_px}
    return Measured(v, f"{v['must']} px ({v['must_share']:.0%}) must show terrain, "
                       f"{v['missing']} do not; screen error p95 {err['p95_px']:.2f}, max "
                       f"{err['max_px']:.2f} px (target {v['target_px']:g})")


def _run_high(session: Session) -> Measured:
    """10 km up looking straight down (fov 40: a 3.6 km radius footprint inside the 4 km
    grid), every drawn edge at level 1: each patch is two flat triangles through its corners'
    LOD heights, so every terrain pixel lies on that twin mesh within MESH_PX (measured 6.3 mm
    at ~10 km, 1.5e-4 px), while the full-octave field is metres off (p95 3.6 m: the mesh
    drops every detail between corners 64 m apart). Coverage: a ray whose points at the
    height bound's top and bottom both lie above the grid shows terrain, one whose points
    both lie past the same grid edge shows none (measured 36000 and 20520 of 57600 pixels;
    1536 patches culled, terrain on 63 % of the pixels)."""
    cam = CameraState((0.0, 10000.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, -1.0), 40.0, 0.1,
                      20000.0)
    cfg = scene(session, GRAZING)
    with session.host(cfg) as host:
        surf = surface_of(host, cam)
    mesh = on_twin_mesh(mesh_error(cfg, surf, 1), field_error(cfg, surf), surf)
    half = 0.5 * cfg.landscape.extent
    _, top = grid_offsets(cfg, surf, surf.pass_.height_hi)         # every ray descends
    _, bottom = grid_offsets(cfg, surf, surf.pass_.height_lo)
    must = (np.abs(top) <= half).all(axis=-1) & (np.abs(bottom) <= half).all(axis=-1)
    none = ((top > half) & (bottom > half) | (top < -half) & (bottom < -half)).any(axis=-1)
    v = {**finite(surf.shot), **mesh, "max_level": surf.shot.counters.get("max_level"),
         "descending": bool((surf.rays[..., 1] < 0.0).all()),
         "must_share": float(must.mean()), "must_shown": bool(surf.mask[must].all()),
         "none_share": float(none.mean()), "none_shown": bool(surf.mask[none].any())}
    return Measured(v, f"max level {v['max_level']:g}; {_mesh_text(v)}; {must.sum()} px must "
                       f"show terrain, {none.sum()} none, of {must.size}")


def _run_target(session: Session, target_px: str) -> Measured:
    """The range ends of target_px, levels at the clamps (64 / 1): every patch is then
    tessellated uniformly - at 0.01 into 63 x 63 equal cells (fractional_odd_spacing clamps
    the level to GL_MAX_TESS_GEN_LEVEL - 1 = 63 on llvmpipe, odd: equal segments), at 1e4
    into one cell - so every terrain pixel lies on the twin mesh of cells with LOD heights
    at their corners within MESH_PX (measured 0.018 px, 2.8 mm at 0.01; 0.0045 px, 1.6 cm at
    1e4; with 64 cells instead of 63 it is 0.2 px, 9 cm), and the full-octave field is 10x
    farther off (p95 5.1 cm at 0.01: the finest octaves, 1.5 m long, alias on 1 m cells;
    2.85 m at 1e4: every 64 m patch is flat). 0.01 on a 4 x 4 grid (the full grid at level 64
    is 25M triangles on llvmpipe)."""
    fine = target_px == "0.01"
    extent = ("landscape.extent=256.0",) if fine else ()
    cfg = scene(session, GRAZING, f"landscape.target_px={target_px}", *extent)
    with session.host(cfg) as host:
        surf = surface_of(host)
        level = surf.pass_.max_level if fine else 1.0
    segments = segments_at(session.ctx, level)
    mesh = on_twin_mesh(mesh_error(cfg, surf, segments), field_error(cfg, surf), surf)
    c = surf.shot.counters
    v = {**finite(surf.shot), **mesh, "level": float(level), "max_level": c.get("max_level"),
         "min_level": c.get("min_level"), "segments": segments,
         "want_segments": 63 if fine else 1}
    cells = f"{segments} segment{'s' if segments != 1 else ''}"
    return Measured(v, f"every edge at level {v['max_level']:g} ({cells} per edge); "
                       f"{_mesh_text(v)}")


def _target_case(target_px: str, label: str, cells: str) -> ExtremeCase:
    return ExtremeCase(
        f"target_px {label}", f"every patch tessellated uniformly at the level clamp ({cells}), "
        f"so every terrain pixel lies on the twin mesh within {MESH_PX} px, and the full-octave "
        "field is 10x farther off", lambda session: _run_target(session, target_px),
        {**FINITE, "levels at the clamp": lambda v: v["max_level"] == v["min_level"]
         == v["level"], f"{cells}": lambda v: v["segments"] == v["want_segments"], **ON_MESH})


def _run_octaves(session: Session) -> Measured:
    """octaves = 0 (with min_octaves = 0) is bit-identical to all weights zero, and its
    surface points are the plane y = 0 within 2e-7 of their distance (float32 depth and
    matrices, ~2 ulps; measured 5.8e-8); 16 octaves (past the scene's 12 weights: the rest are
    zero) is bit-identical to 12 and so is the float64 field (octaves 12-15 weigh nothing,
    and adding 0.0 changes no sum), and its screen-space error against that field is within
    the bounds of the camera below the ground (measured p95 1.23, max 3.19 px)."""
    cfg0 = scene(session, GRAZING, "landscape.octaves=0.0", "landscape.min_octaves=0.0")
    with session.host(cfg0) as host:
        zero = surface_of(host)
    with session.host(scene(session, GRAZING, "landscape.noise.weights=[0.0]")) as host:
        flat = shoot(host)
    cfg16 = scene(session, GRAZING, "landscape.octaves=16.0")
    with session.host(cfg16) as host:
        sixteen = surface_of(host)
    cfg12 = scene(session, GRAZING)
    with session.host(cfg12) as host:
        twelve = shoot(host)
    plane = np.abs(zero.world[:, 1]) / zero.distance
    xz = sixteen.world[:, [0, 2]]
    err = screen_error(cfg16, sixteen)
    shots = [finite(s) for s in (zero.shot, flat, sixteen.shot)]
    v = {"hdr_finite": all(s["hdr_finite"] for s in shots),
         "depth_ok": all(s["depth_ok"] for s in shots),
         "zero_is_flat": bool(np.array_equal(zero.shot.rgb, flat.rgb)),
         "sixteen_is_twelve": bool(np.array_equal(sixteen.shot.rgb, twelve.rgb)),
         "zero_share": float(zero.mask.mean()), "plane": float(plane.max()),
         "fields_equal": bool(np.array_equal(le.true_heights(xz, cfg16.landscape, sixteen.seed),
                                             le.true_heights(xz, cfg12.landscape,
                                                             sixteen.seed))),
         **err, "target_px": cfg16.landscape.target_px}
    return Measured(v, f"0 octaves: the flat image {v['zero_is_flat']}, |y| / distance <= "
                       f"{v['plane']:.2e}; 16: the 12-octave image {v['sixteen_is_twelve']}, "
                       f"screen error p95 {err['p95_px']:.2f}, max {err['max_px']:.2f} px")


def _shift(a: int, b: int, scale: float) -> np.ndarray:
    """World xz of the period combination a v1 + b v2 of 2D simplex noise with hash 2."""
    v = period_vectors("simplex", 2, 2)
    return (a * v[0] + b * v[1]) * scale


def _run_whole_patches(session: Session) -> Measured:
    """hash = 2 (mod 289): 16 (v1 - v2) = 16 * 289 (1, -1) lattice units = (+1.39e7, -1.39e7)
    m, a whole number of 64 m patches, so the grid samples the same terrain points: the image
    must be bit-identical to the view near the origin (measured: identical). The camera is
    off the patch corners (17.3, -5.1) so the float64 grid offset is exercised."""
    cfg = scene(session, GRAZING, "landscape.noise.hash=2")
    shift = _shift(16, -16, cfg.landscape.noise.scale)
    with session.host(cfg) as host:
        near = moved(host.camera_at(0.0), (17.3, 0.0, -5.1))
        a = shoot(host, near)
        b = shoot(host, moved(near, (shift[0], 0.0, shift[1])))
    v = {"shift_x": float(shift[0]), "shift_z": float(shift[1]),
         "whole_patches": bool(np.all(np.mod(shift, cfg.landscape.patch_size) == 0.0)),
         "rgb_equal": bool(np.array_equal(a.rgb, b.rgb)),
         "depth_equal": bool(np.array_equal(a.depth, b.depth))}
    return Measured(v, f"moved by ({shift[0]:.5g}, {shift[1]:.5g}) m: image "
                       f"{'bit-identical' if v['rgb_equal'] else 'DIFFERENT'}, depth "
                       f"{'bit-identical' if v['depth_equal'] else 'DIFFERENT'}")


def _run_off_grid(session: Session) -> Measured:
    """hash = 2, shift 20 (v1 + v2) = (1.0011e7, 1.0011e7) m: the same terrain, but 10.3 m off
    the patch grid, so the tessellation samples other points. Measured rms 3.23 (max 186 on
    silhouettes, 0.10 % pixels > 32 levels) at target_px 10 and rms 2.32 at target_px 3 (it
    falls with finer triangles: sampling, not precision); the pcg hash (no period) gives
    rms 34.3 for the same shift (at this commit: 3.06, 0.06 %, 2.32 and 34.2). Must: rms < 6,
    <= 0.5 % pixels > 32 levels, finer tessellation closer, pcg far off."""
    results, shift = {}, np.zeros(2)
    for key, sets in (("h2", ("landscape.noise.hash=2",)),
                      ("h2fine", ("landscape.noise.hash=2", "landscape.target_px=3.0")),
                      ("pcg", ())):
        cfg = scene(session, GRAZING, *sets)
        shift = _shift(20, 20, cfg.landscape.noise.scale)
        with session.host(cfg) as host:
            near = host.camera_at(0.0)
            a = shoot(host, near).rgb
            b = shoot(host, moved(near, (shift[0], 0.0, shift[1]))).rgb
        d = np.abs(a.astype(int) - b.astype(int)).max(-1)
        results[key] = (rgb_rms(a, b), float((d > 32).mean()))
    v = {"shift_x": float(shift[0]), "off_grid_m": float(np.mod(shift, 64.0).min()),
         **{f"{k}_rms": r[0] for k, r in results.items()},
         **{f"{k}_over_32": r[1] for k, r in results.items()}}
    return Measured(v, f"moved by {shift[0]:.5g} m on x and z, {v['off_grid_m']:.3g} m past a "
                       f"patch line: rms {v['h2_rms']:.2f} levels ({v['h2_over_32']:.2%} px > 32)"
                       f", {v['h2fine_rms']:.2f} at target_px 3; pcg {v['pcg_rms']:.1f}")


EXTREMES: tuple[ExtremeCase, ...] = (
    ExtremeCase(
        "camera below the ground", "60 m under the terrain: the underside is drawn, every ray "
        "that rises through the surface above the grid shows terrain, and the screen-space "
        "error against the full field is p95 <= target_px / 4, max <= target_px", _run_below,
        {**FINITE, "the camera is below the terrain": lambda v: v["below"],
         "over 30 % of the rays must show terrain": lambda v: v["must_share"] > 0.3,
         "all of them do": lambda v: v["missing"] == 0,
         "p95 <= target / 4, max <= target": lambda v: v["p95_px"] <= v["target_px"] / 4
         and v["max_px"] <= v["target_px"]}),
    ExtremeCase(
        "camera 10 km up", "looking straight down from 10 km: every edge at level 1, every "
        f"terrain pixel on the twin mesh within {MESH_PX} px while the full field is metres "
        "off, terrain exactly where the rays meet the grid", _run_high,
        {**FINITE, "every edge at level 1": lambda v: v["max_level"] == 1.0, **ON_MESH,
         "every ray descends": lambda v: v["descending"],
         "over half must show terrain, and do": lambda v: v["must_share"] > 0.5
         and v["must_shown"],
         "over a fifth must show none, and do not": lambda v: v["none_share"] > 0.2
         and not v["none_shown"]}),
    _target_case("0.01", "0.01", "63 x 63 cells"),
    _target_case("10000.0", "1e4", "one cell"),
    ExtremeCase(
        "octaves 0 and 16", "0 octaves is the flat plane (bit-identical to zero weights, y = 0 "
        "within 2e-7 of the distance); 16 octaves (past the 12 weights) is bit-identical to 12, "
        "its error within the below-ground bounds", _run_octaves,
        {**FINITE, "0 octaves = zero weights": lambda v: v["zero_is_flat"],
         "16 octaves = 12": lambda v: v["sixteen_is_twelve"],
         "over 40 % terrain, on the plane": lambda v: v["zero_share"] > 0.4
         and v["plane"] < 2e-7,
         "the fields of 16 and 12 equal": lambda v: v["fields_equal"],
         "p95 <= target / 4, max <= target": lambda v: v["p95_px"] <= v["target_px"] / 4
         and v["max_px"] <= v["target_px"]}),
    ExtremeCase(
        "far origin 1.39e7 m, whole patches", "moved by a period of the hash-2 noise that is "
        "a whole number of patches, (+1.39e7, -1.39e7) m: image and depth bit-identical",
        _run_whole_patches,
        {"shift (1.3872e7, -1.3872e7) m": lambda v: abs(v["shift_x"] - 1.3872e7) <= 13.872
         and abs(v["shift_z"] + 1.3872e7) <= 13.872,
         "whole patches": lambda v: v["whole_patches"],
         "image bit-identical": lambda v: v["rgb_equal"],
         "depth bit-identical": lambda v: v["depth_equal"]}),
    ExtremeCase(
        "far origin 1.0e7 m, off the patch grid", "moved by a hash-2 period 10.3 m off the "
        "patch grid, (1.0011e7, 1.0011e7) m: rms < 6 levels, <= 0.5 % of the pixels > 32 "
        "levels off, closer with finer triangles (sampling, not precision), and the pcg hash "
        "(no period) far off", _run_off_grid,
        {"about 1e7 m out": lambda v: 0.9e7 < v["shift_x"] < 1.1e7,
         "off the patch grid": lambda v: v["off_grid_m"] > 1.0,
         "rms < 6": lambda v: v["h2_rms"] < 6.0,
         "<= 0.5 % over 32 levels": lambda v: v["h2_over_32"] <= 0.005,
         "finer is closer": lambda v: v["h2fine_rms"] < v["h2_rms"],
         "pcg > 4x off": lambda v: v["pcg_rms"] > 4.0 * v["h2_rms"]}),
)
