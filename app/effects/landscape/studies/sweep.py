"""The ``landscape`` sweep: screen-space LOD against uniform tessellation (issue goal: at equal
screen-space error, >= 3x fewer primitives and >= 2x less time than the cheapest uniform level
that reaches that error).

One view - frame 180 of the bundled ``landscape`` flight (t = 6 s, 640x360, or the user's
``--set``) - rendered with: uniform levels (every edge at level N, all octaves everywhere);
screen-space LOD over target triangle sizes; and the octave cut-off over its projected
wavelength. Each row: the landscape pass's ms/frame (wall clock around ``ctx.finish()``,
median), primitives generated, the screen-space geometric error against the float64 height
field (:mod:`noisefx.effects.landscape.studies.error`: max and 95th percentile, px) and the
image RMSE against the reference render. The reference: the same view on a patch grid 4x
finer with target 0.5 px, levels up to 64 and every octave everywhere (a uniform level-64
grid fine enough to resolve the noise would be ~1e9 triangles here: it did not finish in 10
minutes).
"""

from __future__ import annotations

import math
import statistics
from typing import Any

from noisefx.effects.landscape.studies import far, look
from noisefx.effects.landscape.studies.error import ViewInfo, geometric_error, image_rmse
from noisefx.passes.spec import pass_seed
from noisefx.schema.override import Override
from noisefx.study.harness import Case, Row, Session, Sweep

SCENE = "landscape"
FRAME = 180
GOAL_PRIMITIVES, GOAL_TIME = 3.0, 2.0
GOAL_ERROR_PX = 2.0     # the goal is judged on the LOD rows at most this p95 error
UNIFORM_FULL = (1, 2, 3, 4, 6, 8, 12, 16, 24, 32, 48, 64)
UNIFORM_QUICK = (2, 4, 8, 16)
TARGETS_FULL = (2.0, 3.0, 4.0, 6.0, 8.0, 10.0, 14.0, 20.0, 30.0)
TARGETS_QUICK = (4.0, 10.0, 20.0)
OCTAVE_PX_FULL = (1.0, 2.0, 4.0, 12.0, 24.0)
OCTAVE_PX_QUICK = (2.0, 12.0)
GRID_TARGETS_FULL = (4.0, 6.0, 8.0)    # the one-size grid (the scene's layout before the rings)
GRID_TARGETS_QUICK = (6.0,)
COLUMNS = ("primitives", "max_px", "p95_px", "rmse", "coverage_px", "frame_ms",
           "patches", "patches_culled", "vs_uniform", "prim_ratio", "time_ratio", "goal", "met",
           "max_levels")


def _cases(quick: bool) -> list[Case]:
    uniform = UNIFORM_QUICK if quick else UNIFORM_FULL
    targets = TARGETS_QUICK if quick else TARGETS_FULL
    octave_px = OCTAVE_PX_QUICK if quick else OCTAVE_PX_FULL
    cases = [Case("reference", {"kind": "reference"})]
    cases += [Case(f"uniform {n}", {"kind": "uniform", "uniform_level": n}) for n in uniform]
    cases += [Case(f"lod {t:g} px", {"kind": "lod", "target_px": t}) for t in targets]
    cases += [Case(f"octaves {p:g} px", {"kind": "octaves", "octave_px": p})
              for p in octave_px]
    cases.append(Case("lod no octave lod", {"kind": "octaves", "octave_lod": False}))
    cases += [Case(f"grid lod {t:g} px", {"kind": "layout", "layout": "grid", "target_px": t})
              for t in (GRID_TARGETS_QUICK if quick else GRID_TARGETS_FULL)]
    cases.append(Case("GOAL", {"kind": "goal"}))
    return cases + far.cases(quick) + look.cases(quick)


def _base(session: Session):
    return session.cached("base", lambda: session.scene(SCENE))


def _overrides_for(case: Case, base) -> list[Override]:
    s, at = case.settings, Override.at
    kind = s["kind"]
    if kind.startswith("far"):
        return far.overrides_for(case, base.passes["landscape"].patch_size)
    grid = at("landscape.layout", "grid")      # uniform levels and the reference: one size
    if kind == "reference":
        ls = base.passes["landscape"]
        return [grid, at("landscape.patch_size", ls.patch_size / 4),
                at("landscape.target_px", 0.5), at("landscape.max_level", 64),
                at("landscape.uniform_level", 0), at("landscape.octave_lod", False),
                at("landscape.culling", True)]
    if kind == "uniform":
        return [grid, at("landscape.uniform_level", s["uniform_level"]),
                at("landscape.max_level", 64), at("landscape.octave_lod", False)]
    out = [at("landscape.uniform_level", 0)]
    if "layout" in s:
        out.append(at("landscape.layout", s["layout"]))
    for key in ("target_px", "octave_px"):
        if key in s:
            out.append(at(f"landscape.{key}", s[key]))
    if "octave_lod" in s:
        out.append(at("landscape.octave_lod", bool(s["octave_lod"])))
    return out


def _render(session: Session, cfg, repeats: int) -> dict[str, Any]:
    """Render the view ``repeats`` + 1 times (the first warms up); medians and read-backs."""
    with session.host(cfg) as host:
        host.collect_stats = True
        ms, frame_ms = [], []
        for k in range(repeats + 1):
            host.frame(FRAME)
            stats = host.stats
            land = next(p for p in stats.passes if p.name == "landscape")
            if k:
                ms.append(land.ms)
                frame_ms.append(stats.ms)
        t = host.clock.time(FRAME)
        state = host.camera_at(t)
        inputs = host.inputs(FRAME, t, state)
        view = ViewInfo(host.targets.size, inputs.camera_position, inputs.view_relative,
                        inputs.projection, state.near, state.far, host.depth)
        return {"ms": statistics.median(ms), "frame_ms": statistics.median(frame_ms),
                "primitives": land.primitives, "counters": dict(land.counters),
                "depth": host.targets.read_depth(), "rgb": host.read_rgb(), "view": view}


def _case_config(session: Session, case: Case):
    base = _base(session)
    return session.with_overrides(base, _overrides_for(case, base))


def _reference(session: Session) -> dict[str, Any]:
    case = Case("reference", {"kind": "reference"})
    return session.cached("reference",
                          lambda: _render(session, _case_config(session, case), 1))


def _far_reference(session: Session, distance: float) -> dict[str, Any]:
    case = Case("far reference", {"kind": "far-reference", "distance": distance})
    return session.cached(f"far-reference {distance:g}",
                          lambda: _render(session, _case_config(session, case), 1))


def _run(session: Session, case: Case) -> Row | list[Row]:
    kind = case.settings["kind"]
    if kind == "goal":
        return _goal(session)
    if kind == "far-goal":
        return far.goal(session.state.get("rows", []))
    if kind == "look":
        return look.rows(session, _base(session), FRAME)
    far_view = kind.startswith("far")
    ref = (_far_reference(session, case.settings["distance"]) if far_view
           else _reference(session))
    cfg = _case_config(session, case)
    if kind in ("reference", "far-reference"):
        got = ref
    else:
        heavy = kind == "uniform" and case.settings["uniform_level"] >= 16
        got = _render(session, cfg, 1 if session.quick or heavy else 3)
    seed = pass_seed(cfg.render.seed, "landscape")
    geo = geometric_error(got["depth"], ref["depth"], got["view"], cfg.passes["landscape"], seed)
    extra: dict[str, Any] = {
        "primitives": got["primitives"], "max_px": geo["max_px"],
        "p95_px": geo["p95_px"], "rmse": image_rmse(got["rgb"], ref["rgb"]),
        "coverage_px": geo["coverage_px"], "frame_ms": got["frame_ms"],
        "patches": got["counters"].get("patches", math.nan),
        "patches_culled": got["counters"].get("patches_culled", math.nan)}
    row = Row(case.label, dict(case.settings), got["ms"] / 1000.0, geo["p95_px"], extra)
    if kind in ("lod", "octaves", "layout"):
        row = _compare(session, row)
    session.state.setdefault("rows", []).append(row)
    return row


def _compare(session: Session, row: Row) -> Row:
    """Fill vs_uniform / prim_ratio / time_ratio: the cheapest (fastest) uniform row whose
    p95 error is at most this row's (or, if none reaches it, the finest uniform row: then the
    ratios are lower bounds and ``vs_uniform`` says so)."""
    uniform = [r for r in session.state.get("rows", []) if r.settings["kind"] == "uniform"]
    if not uniform:
        return row
    reach = [r for r in uniform if r.error <= row.error]
    if reach:
        peer = min(reach, key=lambda r: r.seconds)
        label = peer.label
    else:
        peer = min(uniform, key=lambda r: r.error)
        label = f"none reaches it; finest: {peer.label}"
    extra = {**row.extra, "vs_uniform": label,
             "prim_ratio": peer.extra["primitives"] / max(row.extra["primitives"], 1),
             "time_ratio": peer.seconds / row.seconds}
    return Row(row.label, row.settings, row.seconds, row.error, extra)


def _goal(session: Session) -> Row:
    """The goal (>= 3x fewer primitives and >= 2x less time than the cheapest uniform level
    reaching the same p95 error) over the target-size rows with p95 <= GOAL_ERROR_PX; the row
    shown is the one with the smallest time ratio (the closest call)."""
    rows = [r for r in session.state.get("rows", []) if r.settings["kind"] == "lod"
            and "prim_ratio" in r.extra and r.error <= GOAL_ERROR_PX]
    if not rows:
        return Row("GOAL", {"kind": "goal"}, math.nan, math.nan,
                   {"goal": f"no LOD row with p95 <= {GOAL_ERROR_PX:g} px"})
    meets = [r for r in rows if r.extra["prim_ratio"] >= GOAL_PRIMITIVES
             and r.extra["time_ratio"] >= GOAL_TIME]
    worst = min(rows, key=lambda r: r.extra["time_ratio"])
    return Row(f"GOAL (closest: {worst.label})", {"kind": "goal"}, worst.seconds, worst.error,
               {**worst.extra,
                "goal": f">= {GOAL_PRIMITIVES:g}x fewer primitives and >= {GOAL_TIME:g}x less "
                        f"time at p95 <= {GOAL_ERROR_PX:g} px: {len(meets)}/{len(rows)} rows",
                "met": len(meets) == len(rows)})


SWEEP = Sweep(
    name="landscape",
    doc="landscape: screen-space tessellation + octave LOD vs uniform levels, "
        "geometric error (px) and image RMSE against a resolved reference",
    cases=_cases,
    run=_run,
    time_label="landscape pass seconds per frame (median, wall clock around ctx.finish())",
    error_label="p95 screen-space geometric error, px",
    columns=COLUMNS,
    group_by="kind",
    takes_sets=True,
    highlight=lambda row: row.settings.get("kind") in ("goal", "far-goal"),
    notes=("View: frame 180 of the `landscape` flight (t = 6 s) at the scene's size (640x360 "
           "unless `--set render.size=...`). `uniform N`: every edge at level N with all octaves "
           "everywhere; `lod T px`: screen-space tessellation with target T px and the scene's "
           "octave LOD on the scene's layout (the rings); `grid lod T px`: the same on the "
           "one-size grid (the layout before the rings); `octaves P px`: octaves dropped below P "
           "px of projected wavelength at the scene's target; `reference`: the grid with patches "
           "4x smaller, target 0.5 px, levels up to 64, every octave (its own error shows how "
           "well it resolves the field). `seconds`: the landscape pass's wall time around "
           "`ctx.finish()` (median of 3, 1 for levels >= 16 and in --quick; `frame_ms` the whole "
           "frame); error: 95th percentile of the screen-space distance between the rendered "
           "surface and the float64 height field with every octave (vertical segment projected "
           "to the screen; silhouette pixels count their column's coverage difference), `max_px` "
           "its maximum; `rmse`: 8-bit RGB RMSE against the reference image. `vs_uniform`: the "
           "fastest uniform row whose p95 error is at most this row's; `prim_ratio` and "
           "`time_ratio`: its primitives and time / this row's. GOAL: every `lod` row with p95 "
           "<= 2 px against its uniform row (shown: the smallest time ratio). `far D`: a static "
           "view 500 m up towards a point D away on the grid of one patch size and on the rings "
           "(`layout = \"rings\"`) at the scene's target, fog at D; its reference is the rings "
           "with patches 4x smaller at target 0.5 px (noisefx.effects.landscape.studies.far). "
           "FAR GOAL: at 30 km the rings cost <= 1/4 of the grid's ms at no worse p95 error."),
)
SWEEPS = (SWEEP,)
