"""The ``landscape_normals`` sweep: the normal split (``landscape.normal_split``: the low
octaves' gradient per vertex in the evaluation shader, interpolated, the rest per pixel)
against every octave per pixel (``normal_split = "off"``, the reference of each view).

Views: frame 180 of the ``landscape`` flight (t = 6 s) and frame 0 of ``landscape_grazing``
(near the ground, where the triangles stop shrinking at ``max_level``), at the scene's size
(640x360 unless ``--set render.size=...``). Rows: ``auto`` over ``split_triangles`` (triangle
edges an octave's wavelength spans to go per vertex) and ``fixed`` over ``split_octaves``.
Each row: the landscape pass's ms (wall clock around ``ctx.finish()``, median), the angle
between its shading normal and the reference's at every terrain pixel (the normals read from
the linear HDR target with ``show_normals = true``; float16, about 0.05 degrees of
resolution): mean, 95th and 99th percentile and maximum, degrees; and the shaded image's 8-bit
RGB RMSE against the reference's. :func:`normal_angles` is what the tests measure with.
"""

from __future__ import annotations

import math
import statistics
from typing import Any

import numpy as np

from noisefx.schema.override import Override
from noisefx.study.depthview import terrain_mask
from noisefx.study.harness import Case, Row, Session, Sweep
from noisefx.study.probe import read_hdr

VIEWS = (("landscape", 180), ("landscape_grazing", 0))
TRIANGLES_FULL = (4.0, 8.0, 16.0, 32.0, 64.0)
TRIANGLES_QUICK = (8.0, 32.0)
OCTAVES_FULL = (2.0, 3.0, 4.0, 6.0)
OCTAVES_QUICK = (3.0,)
COLUMNS = ("mean_deg", "p99_deg", "max_deg", "rmse", "ms", "off_ms", "frame_ms", "speedup")


def normal_mask(hdr: np.ndarray) -> np.ndarray:
    """The pixels of a ``show_normals`` HDR image (h, w, 3 or 4) that hold a unit normal
    (terrain; the sky's colours are not unit length)."""
    return np.abs(np.linalg.norm(np.asarray(hdr, np.float64)[..., :3], axis=-1) - 1.0) < 0.01


def normal_angles(normals: np.ndarray, reference: np.ndarray,
                  terrain: np.ndarray | None = None) -> np.ndarray:
    """Angles in degrees between two ``show_normals`` HDR images' normals (h, w, 3) at the
    ``terrain`` pixels (h, w) (default: where the reference holds a unit normal,
    :func:`normal_mask`; a sky gradient can pass through unit length, a depth mask cannot)."""
    a, b = np.asarray(normals, np.float64)[..., :3], np.asarray(reference, np.float64)[..., :3]
    terrain = normal_mask(b) if terrain is None else terrain
    a, b = a[terrain], b[terrain]
    # atan2(|a x b|, a . b): exact 0 for equal vectors, accurate for small angles
    return np.degrees(np.arctan2(np.linalg.norm(np.cross(a, b), axis=-1), (a * b).sum(-1)))


def split_sets(mode: str, value: float | None = None) -> list[Override]:
    """Overrides for one split setting: ``off``, ``auto`` (``value``: split_triangles) or
    ``fixed`` (``value``: split_octaves)."""
    out = [Override.at("landscape.normal_split", mode)]
    if mode == "auto" and value is not None:
        out.append(Override.at("landscape.split_triangles", float(value)))
    if mode == "fixed" and value is not None:
        out.append(Override.at("landscape.split_octaves", float(value)))
    return out


def _cases(quick: bool) -> list[Case]:
    triangles = TRIANGLES_QUICK if quick else TRIANGLES_FULL
    octaves = OCTAVES_QUICK if quick else OCTAVES_FULL
    views = VIEWS[:1] if quick else VIEWS
    cases = []
    for scene, frame in views:
        base = {"scene": scene, "frame": frame}
        cases.append(Case(f"{scene}: off", {**base, "mode": "off"}))
        cases += [Case(f"{scene}: auto {k:g} triangles", {**base, "mode": "auto", "value": k})
                  for k in triangles]
        cases += [Case(f"{scene}: fixed {n:g} octaves", {**base, "mode": "fixed", "value": n})
                  for n in octaves]
    return cases


def _normals(session: Session, settings: dict[str, Any]) -> dict[str, Any]:
    """The view's normals (``show_normals``, top row first) and its terrain pixels."""
    sets = split_sets(settings["mode"], settings.get("value"))
    cfg = session.scene(settings["scene"], [*sets, Override.at("landscape.show_normals", True)])
    with session.host(cfg) as host:
        host.frame(settings["frame"])
        return {"normals": read_hdr(host, top_first=True),
                "terrain": terrain_mask(host.targets.read_depth(), host.depth)}


def _timed(session: Session, settings: dict[str, Any], rounds: int) -> dict[str, Any]:
    """The shaded frame of ``settings`` and of ``off``, rendered in turn ``rounds`` times
    after a warm-up (one load for both): the landscape pass's and the frame's median ms of
    each, and the image of ``settings``."""
    frame = settings["frame"]
    configs = [session.scene(settings["scene"], split_sets(mode, settings.get("value")))
               for mode in (settings["mode"], "off")]
    with session.host(configs[0]) as case, session.host(configs[1]) as off:
        ms: dict[int, list[float]] = {0: [], 1: []}
        whole: dict[int, list[float]] = {0: [], 1: []}
        for k in range(rounds + 1):
            order = ((0, case), (1, off)) if k % 2 else ((1, off), (0, case))
            for i, host in order:                 # ABBA: neither always goes first
                host.collect_stats = True
                host.frame(frame)
                if k:
                    ms[i].append(next(p for p in host.stats.passes
                                      if p.name == "landscape").ms)
                    whole[i].append(host.stats.ms)
        rgb = case.read_rgb()
    med = {i: statistics.median(ms[i]) for i in ms}
    return {"rgb": rgb, "ms": med[0], "off_ms": med[1],
            "frame_ms": statistics.median(whole[0])}


def _run(session: Session, case: Case) -> Row:
    s = case.settings
    rounds = 2 if session.quick else 9
    view = f"{s['scene']} {s['frame']}"
    ref = session.cached(f"off normals {view}", lambda: _normals(session, {**s, "mode": "off"}))
    off = session.cached(f"off timed {view}",
                         lambda: _timed(session, {**s, "mode": "off"}, rounds))
    got, timed = ref, off
    if s["mode"] != "off":
        got, timed = _normals(session, dict(s)), _timed(session, dict(s), rounds)
    angles = normal_angles(got["normals"], ref["normals"], ref["terrain"])
    d = timed["rgb"].astype(np.float64) - off["rgb"].astype(np.float64)
    p95, p99 = np.percentile(angles, [95, 99]) if angles.size else (math.nan, math.nan)
    speedup = timed["off_ms"] / timed["ms"]
    extra = {"mean_deg": float(angles.mean()) if angles.size else math.nan,
             "p99_deg": float(p99), "max_deg": float(angles.max()) if angles.size else 0.0,
             "rmse": float(np.sqrt(np.mean(d * d))), "ms": timed["ms"],
             "off_ms": timed["off_ms"], "frame_ms": timed["frame_ms"], "speedup": speedup}
    # the time: off's (its own rounds) over the speedup measured beside off in this case's
    # (off's own row: off beside itself, the speedup shows the run's noise)
    ms = off["off_ms"] if s["mode"] == "off" else off["off_ms"] / speedup
    return Row(case.label, dict(s), ms / 1000.0, float(p95), extra)


SWEEP = Sweep(
    name="landscape_normals",
    doc="landscape normal split: the low octaves of the normal per vertex, the rest per "
        "pixel; normal angle and shaded RMSE against every octave per pixel",
    cases=_cases,
    run=_run,
    time_label="landscape pass seconds per frame: off's median / the speedup measured "
               "beside off (wall clock around ctx.finish())",
    error_label="p95 normal angle against every octave per pixel, degrees",
    columns=COLUMNS,
    group_by="mode",
    front_by="scene",
    takes_sets=True,
    notes=("Views: frame 180 of the `landscape` flight and frame 0 of `landscape_grazing` (near "
           "the ground; --quick: the flight only) at the scene's size. `off`: every octave of "
           "the normal per pixel (the reference, error 0); `auto K triangles`: `normal_split = "
           "\"auto\"` with `split_triangles = K` (an octave goes per vertex where its wavelength "
           "spans K triangle edges; the per-pixel octaves are then log2(K target_px / normal_px) "
           "where the edges follow the distance); `fixed N octaves`: the first N everywhere "
           "(never more than the pixel's count). Time: each case is rendered in turn with off, 9 "
           "rounds (2 in --quick; which goes first alternates) after a warm-up, the landscape "
           "pass's wall time around `ctx.finish()`: `ms` and `off_ms` their medians, `speedup` = "
           "off_ms / ms (one load for both: the figure to compare on a loaded machine), "
           "`seconds` = off's own median / speedup (so the front ranks the speedups; off's row: "
           "off beside itself, its speedup the run's noise), `frame_ms` the case's whole frame; "
           "error: 95th percentile of the angle between the row's shading normal and off's over "
           "the terrain pixels (read from the float16 HDR target with `show_normals = true`), "
           "`mean_deg`, `p99_deg`, `max_deg` the same; `rmse`: the shaded images' 8-bit RGB RMSE "
           "against off's."),
)
SWEEPS = (SWEEP,)
