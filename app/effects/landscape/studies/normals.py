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
COLUMNS = ("mean_deg", "p99_deg", "max_deg", "rmse", "frame_ms", "speedup")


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
    nb = np.linalg.norm(b, axis=-1)
    terrain = normal_mask(b) if terrain is None else terrain
    na = np.maximum(np.linalg.norm(a, axis=-1), 1e-12)
    cos = (a * b).sum(-1) / (na * np.maximum(nb, 1e-12))
    return np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))[terrain]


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


def _render(session: Session, settings: dict[str, Any], repeats: int) -> dict[str, Any]:
    """The view's normals (one frame with ``show_normals``) and its shaded frame timed
    ``repeats`` times after a warm-up (medians)."""
    sets = split_sets(settings["mode"], settings.get("value"))
    frame = settings["frame"]
    cfg = session.scene(settings["scene"], [*sets, Override.at("landscape.show_normals", True)])
    with session.host(cfg) as host:
        host.frame(frame)
        normals = read_hdr(host, top_first=True)
        terrain = terrain_mask(host.targets.read_depth(), host.depth)
    cfg = session.scene(settings["scene"], sets)
    with session.host(cfg) as host:
        host.collect_stats = True
        ms, frame_ms = [], []
        for k in range(repeats + 1):
            host.frame(frame)
            stats = host.stats
            if k:
                ms.append(next(p for p in stats.passes if p.name == "landscape").ms)
                frame_ms.append(stats.ms)
        rgb = host.read_rgb()
    return {"normals": normals, "terrain": terrain, "rgb": rgb, "ms": statistics.median(ms),
            "frame_ms": statistics.median(frame_ms)}


def _run(session: Session, case: Case) -> Row:
    s = case.settings
    repeats = 2 if session.quick else 5
    key = f"off {s['scene']} {s['frame']}"
    ref = session.cached(key, lambda: _render(session, {**s, "mode": "off"}, repeats))
    got = ref if s["mode"] == "off" else _render(session, dict(s), repeats)
    angles = normal_angles(got["normals"], ref["normals"], ref["terrain"])
    d = got["rgb"].astype(np.float64) - ref["rgb"].astype(np.float64)
    pct = (np.percentile(angles, [95, 99]) if angles.size else (math.nan, math.nan))
    extra = {"mean_deg": float(angles.mean()) if angles.size else math.nan,
             "p99_deg": float(pct[1]), "max_deg": float(angles.max()) if angles.size else 0.0,
             "rmse": float(np.sqrt(np.mean(d * d))), "frame_ms": got["frame_ms"],
             "speedup": ref["ms"] / got["ms"]}
    return Row(case.label, dict(s), got["ms"] / 1000.0, float(pct[0]), extra)


SWEEP = Sweep(
    name="landscape_normals",
    doc="landscape normal split: the low octaves of the normal per vertex, the rest per "
        "pixel; normal angle and shaded RMSE against every octave per pixel",
    cases=_cases,
    run=_run,
    time_label="landscape pass seconds per frame (median, wall clock around ctx.finish())",
    error_label="p95 normal angle against every octave per pixel, degrees",
    columns=COLUMNS,
    group_by="mode",
    front_by="scene",
    takes_sets=True,
    notes=("Views: frame 180 of the `landscape` flight and frame 0 of `landscape_grazing` "
           "(near the ground; --quick: the flight only) at the scene's size. `off`: every "
           "octave of the normal per pixel (the reference, error 0); `auto K triangles`: "
           "`normal_split = \"auto\"` with `split_triangles = K` (an octave goes per vertex "
           "where its wavelength spans K triangle edges; the per-pixel octaves are then "
           "log2(K target_px / normal_px) where the edges follow the distance); `fixed N "
           "octaves`: the first N everywhere (never more than the pixel's count). `seconds`: "
           "the landscape pass's wall time around `ctx.finish()` (median of 5, 2 in --quick; "
           "cases run one after another, so a loaded machine moves them: compare `speedup`, "
           "off's ms / the row's, only within one run); error: 95th percentile of the angle "
           "between the row's shading normal and off's over the terrain pixels (read from "
           "the float16 HDR target with `show_normals = true`), `mean_deg`, `p99_deg`, "
           "`max_deg` the same; `rmse`: the shaded images' 8-bit RGB RMSE against off's."),
)
SWEEPS = (SWEEP,)
