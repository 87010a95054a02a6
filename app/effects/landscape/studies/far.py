"""The landscape sweep's view-distance rows: the grid of one patch size against the rings
(``layout = "rings"``) at 4, 10 and 30 km.

The view: the bundled ``landscape`` scene's terrain from a static camera 500 m up looking
level-ish at a point on the ground ``D`` metres away, the terrain's square ``2 D`` wide (the
grid's: whole even patches of the scene's size), fog complete at ``D``, far plane ``1.5 D``.
Both layouts use the scene's target size and octave LOD. The error is the same screen-space
geometric error as the other rows, against the float64 height field, with a reference
render per distance (the rings with patches 4x smaller, target 0.5 px, levels up to 64,
every octave) for the silhouette part. The goal (issue 17): at 30 km the rings cost <= 1/4
of the grid's ms at no worse p95 error.
"""

from __future__ import annotations

import math
from typing import Any

from noisefx.schema.override import Override
from noisefx.study.harness import Case, Row

DISTANCES_FULL = (4000.0, 10000.0, 30000.0)
DISTANCES_QUICK = (4000.0, 30000.0)
CAMERA_HEIGHT = 500.0
GOAL_DISTANCE, GOAL_TIME = 30000.0, 4.0


def cases(quick: bool) -> list[Case]:
    out = []
    for d in DISTANCES_QUICK if quick else DISTANCES_FULL:
        km = f"{d / 1000:g} km"
        out.append(Case(f"far {km} reference", {"kind": "far-reference", "distance": d}))
        out += [Case(f"far {km} {layout}", {"kind": "far", "distance": d, "layout": layout})
                for layout in ("grid", "rings")]
    out.append(Case("FAR GOAL", {"kind": "far-goal"}))
    return out


def overrides_for(case: Case, patch_size: float) -> list[Override]:
    """The overrides of a view-distance case on a scene with ``patch_size`` patches."""
    d = case.settings["distance"]
    patches = 2 * math.ceil(d / patch_size)                 # whole, even, >= 2 D
    at = Override.at
    out = [at("camera.path", []), at("camera.position", [0.0, CAMERA_HEIGHT, 0.0]),
           at("camera.target", [0.0, 0.0, -d]), at("camera.far", 1.5 * d),
           at("landscape.extent", patches * patch_size), at("landscape.fog_distance", d),
           at("landscape.uniform_level", 0)]
    if case.settings["kind"] == "far-reference":
        return [*out, at("landscape.layout", "rings"), at("landscape.patch_size", patch_size / 4),
                at("landscape.ring_patches", 64), at("landscape.target_px", 0.5),
                at("landscape.max_level", 64), at("landscape.octave_lod", False)]
    # 16 patches per ring, whatever the scene's: the rings' outer square then matches the
    # reference's (64 x patch / 4 per ring) at every distance, so the horizon's coverage
    # compares like with like (the landscape scene's 12 reach 12 288 m at 4 km, not 8 192)
    return [*out, at("landscape.layout", case.settings["layout"]),
            at("landscape.ring_patches", 16)]


def goal(rows: list[Row]) -> Row:
    """FAR GOAL: the rings' ms against the grid's at GOAL_DISTANCE, and their p95 errors."""
    def find(layout: str) -> Row | None:
        return next((r for r in rows if r.settings.get("kind") == "far"
                     and r.settings["distance"] == GOAL_DISTANCE
                     and r.settings["layout"] == layout), None)
    grid, rings = find("grid"), find("rings")
    if grid is None or rings is None:
        return Row("FAR GOAL", {"kind": "far-goal"}, math.nan, math.nan,
                   {"goal": f"no grid and rings rows at {GOAL_DISTANCE / 1000:g} km"})
    ratio = grid.seconds / rings.seconds
    extra: dict[str, Any] = {
        **rings.extra, "time_ratio": ratio,
        "goal": f"at {GOAL_DISTANCE / 1000:g} km the rings cost <= 1/{GOAL_TIME:g} of the "
                f"grid's ms ({ratio:.1f}x less) at no worse p95 error "
                f"({rings.error:.2f} vs {grid.error:.2f} px)",
        "met": ratio >= GOAL_TIME and rings.error <= grid.error}
    return Row("FAR GOAL", {"kind": "far-goal"}, rings.seconds, rings.error, extra)
