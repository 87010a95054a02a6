"""The landscape's stiff and extreme cases: a camera below the ground and 10 km up,
tessellation targets 0.01 and 1e4 px, 0 and 16 octaves, and far origins 1.0e7 and 1.39e7 m
out.

Each renders the grazing scene (a level camera 3 m above fBm hills looking at a 4 km horizon)
at 320x180 without its sky, reads the depth buffer back as world points and compares them
with the float64 twins (:mod:`noisefx.effects.landscape.studies.twin_check`): the mesh the
tessellator should have made (cells with LOD heights at their corners,
:mod:`noisefx.effects.landscape.twin.tese`), the height field with every octave, the sweep's
screen-space error. Every tolerance was measured on llvmpipe (Mesa 22.3.6, LLVM 15) first;
the measured values are in the docstrings. Run by ``tests/test_extremes.py`` and ``noisefx
report extremes``.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from noisefx.effects.landscape.studies import error as le
from noisefx.effects.landscape.studies.twin_check import (
    field_error,
    finite,
    grid_offsets,
    mesh_error,
    moved,
    on_twin_mesh,
    rgb_rms,
    screen_error,
    segments_at,
    shoot,
    surface_of,
)
from noisefx.effects.landscape.twin import tese
from noisefx.noise.origin import period_vectors
from noisefx.passes.camera import CameraState
from noisefx.schema.fields import plain_document
from noisefx.schema.override import Override
from noisefx.study.extreme import ExtremeCase, Measured
from noisefx.study.harness import Session

SIZE = (320, 180)
GRAZING = "landscape_grazing"

# Largest vertical distance from the twin mesh, seen side-on (metres * focal_px / distance),
# px: a twentieth of a pixel is what rasterization's sub-pixel vertex snapping (1/256 px on
# llvmpipe) and float32 depth leave of an exact mesh; measured <= 0.018 px.
MESH_PX = 0.05


# -- scenes ------------------------------------------------------------------------------------

def scene(session: Session, name: str, *overrides: Override,
          size: tuple[int, int] = SIZE) -> Any:
    """Bundled scene ``name`` at ``size`` with ``overrides``, its [sky] table dropped from the
    document before it is validated (the pass is then not built at all)."""
    base = session.scene(name)
    raw = plain_document(base.raw)
    raw.pop("sky", None)
    cfg = session.document(raw, str(base.source))
    return session.with_overrides(cfg, [Override.at("render.size", list(size)), *overrides])


# -- what must hold ---------------------------------------------------------------------------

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
    """60 m under the ground at the origin (the camera 63 m down): the underside is drawn (no
    back-face culling). Every ray that rises to the height bound's top above the grid crosses the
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
    ground = float(tese.height(cfg.landscape, surf.pass_.params, np.array([0.0]),
                               np.array([0.0]), 12.0)[0])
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
    extent = (Override.at("landscape.extent", 256.0),) if fine else ()
    cfg = scene(session, GRAZING, Override.at("landscape.target_px", float(target_px)), *extent)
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
    cfg0 = scene(session, GRAZING, Override.at("landscape.octaves", 0.0),
                 Override.at("landscape.min_octaves", 0.0))
    with session.host(cfg0) as host:
        zero = surface_of(host)
    with session.host(scene(session, GRAZING,
                            Override.at("landscape.noise.weights", [0.0]))) as host:
        flat = shoot(host)
    cfg16 = scene(session, GRAZING, Override.at("landscape.octaves", 16.0))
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
    cfg = scene(session, GRAZING, Override.at("landscape.noise.hash", 2))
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
    h2 = Override.at("landscape.noise.hash", 2)
    for key, overrides in (("h2", (h2,)),
                           ("h2fine", (h2, Override.at("landscape.target_px", 3.0))),
                           ("pcg", ())):
        cfg = scene(session, GRAZING, *overrides)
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
