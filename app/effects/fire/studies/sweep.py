"""The ``fire`` sweep: ray-march steps against error, with and without jitter, the banding at
an occluder (adaptive vs fixed last step), the flicker jitter costs and the brightness drift.

Issue goals: RMSE <= 2 % of peak at <= 32 steps with jitter; adaptive stepping lowers the
error near an occluder's intersection with the flame by a measured factor; the mean
brightness at 16, 64 and 256 steps within 5 %. Reported beside them: the mean SSIM of
consecutive frames with the jitter changing every frame (users of other volumetric renderers
ask for >= 0.98) and the same without (exactly 1: a check that time is frozen).

Everything is compared in linear HDR (the host's RGBA16F target), as the fire's contribution:
the frame with the fire minus the same frame with ``fire.intensity = 0`` (no fire built), so
the background does not dilute the error. The reference: the same frame at 1024 steps without
jitter. Peak: the largest channel value of the reference's contribution. RMSE: over every
channel of the pixels where the reference's contribution is non-zero (blending leaves every
other pixel exactly the background), relative to the peak; PSNR = 20 log10(peak / RMSE).
"""

from __future__ import annotations

import itertools
import math
import statistics
from collections.abc import Sequence
from typing import Any

import numpy as np

from noisefx.passes.transform import rotation_matrix
from noisefx.schema.override import Override
from noisefx.study.depthview import ViewInfo, surface_points, terrain_mask
from noisefx.study.harness import Case, Row, Session, Sweep
from noisefx.study.metrics import luma, psnr, rmse, ssim
from noisefx.study.probe import read_hdr

SCENE = "fire_sweep"                    # one unit, static camera, no point light
OCCLUDER_SCENE = "fire_sweep_occluder"  # the same with a sphere through the flame
FRAME = 30                              # t = 1 s
REFERENCE_STEPS = 1024
QUICK_SIZE = (320, 180)
STEPS_FULL = (4, 8, 16, 32, 64, 128, 256)
STEPS_QUICK = (8, 16, 32, 64, 256)      # still every row a goal reads
OCCLUDER_STEPS_FULL = (8, 16, 32)
OCCLUDER_STEPS_QUICK = (16,)
FLICKER_STEPS_FULL = (8, 16, 32, 64)
FLICKER_STEPS_QUICK = (16,)
FLICKER_PAIRS_FULL, FLICKER_PAIRS_QUICK = 8, 3
GOAL_RMSE_PCT, GOAL_RMSE_STEPS = 2.0, 32
GOAL_BRIGHTNESS_PCT, BRIGHTNESS_STEPS, BRIGHTNESS_BASE = 5.0, (16, 64), 256
ASKED_SSIM = 0.98
COLUMNS = ("ms", "pixels", "mask_px", "peak", "rmse_pct", "psnr_db", "mean", "mean_vs_ref",
           "factor", "ssim", "ssim_min", "ssim_frame", "goal", "met")


def _jit(on: bool) -> str:
    return "jitter" if on else "no jitter"


def _cases(quick: bool) -> list[Case]:
    steps = STEPS_QUICK if quick else STEPS_FULL
    occ = OCCLUDER_STEPS_QUICK if quick else OCCLUDER_STEPS_FULL
    flicker = FLICKER_STEPS_QUICK if quick else FLICKER_STEPS_FULL
    cases = [Case("reference", {"kind": "reference", "steps": REFERENCE_STEPS, "jitter": False})]
    # interleaved (each step count with, then without jitter): the machine's load drifts,
    # neighbours in time see about the same
    cases += [Case(f"steps {n} {_jit(j)}", {"kind": "steps", "steps": n, "jitter": j})
              for n in steps for j in (True, False)]
    # the occluder rows (measured where the occluder scene loads: a pass offers solids)
    cases.append(Case("occluder reference", {"kind": "occluder", "steps": REFERENCE_STEPS,
                                             "jitter": False, "adaptive": True}))
    for j in ((False,) if quick else (False, True)):
        for n in occ:
            for a in (False, True):      # fixed first: the adaptive row's factor needs it
                cases.append(Case(f"occluder {n} {'adaptive' if a else 'fixed'} {_jit(j)}",
                                  {"kind": "occluder", "steps": n, "jitter": j,
                                   "adaptive": a}))
    for animate in (True, False):
        cases += [Case(f"{'flicker' if animate else 'frozen'} {n}",
                       {"kind": "flicker", "steps": n, "jitter": True, "animate_jitter": animate})
                  for n in flicker]
    cases += [Case(label, {"kind": "goal"}) for label in
              ("GOAL rmse", "GOAL adaptive", "GOAL brightness", "SSIM asked", "frozen check")]
    return cases


def _occluders_available(session: Session) -> bool:
    """Whether the occluder scene loads (it needs a pass that offers solids)."""
    return session.cached("occluders", lambda: session.need_scenes().available(OCCLUDER_SCENE))


# -- rendering ---------------------------------------------------------------------------------

def _base(session: Session, scene: str):
    def make():
        size = [Override.at("render.size", list(QUICK_SIZE))] if session.quick else []
        return session.scene(scene, size)
    return session.cached(f"base:{scene}", make)


def _config(session: Session, scene: str, settings: dict[str, Any], frozen: bool = False):
    overrides = [Override.at("fire.steps", settings["steps"]),
                 Override.at("fire.jitter", bool(settings["jitter"]))]
    for key in ("adaptive", "animate_jitter"):
        if key in settings:
            overrides.append(Override.at(f"fire.{key}", bool(settings[key])))
    if frozen:
        overrides += [Override.at("fire.speed", 0), Override.at("fire.rise", 0)]
    return session.with_overrides(_base(session, scene), overrides)


def _hdr(host: Any) -> np.ndarray:
    """The HDR target as (H, W, 3) float32 at the render size, top row first."""
    return np.ascontiguousarray(read_hdr(host, top_first=True), dtype=np.float32)


def _at_size(mask: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    """A render-size boolean mask at the output's ``shape`` (h, w), nearest pixel centre."""
    h, w = shape[:2]
    if mask.shape == (h, w):
        return mask
    rows = np.minimum(((np.arange(h) + 0.5) * mask.shape[0] / h).astype(int), mask.shape[0] - 1)
    cols = np.minimum(((np.arange(w) + 0.5) * mask.shape[1] / w).astype(int), mask.shape[1] - 1)
    return mask[np.ix_(rows, cols)]


def _fire_ms(host: Any) -> float:
    return next(p.ms for p in host.stats.passes if p.name == "fire")


def _repeats(session: Session, steps: int) -> int:
    if session.quick or steps >= REFERENCE_STEPS:
        return 1
    return 3 if steps >= 128 else 5


def _still(session: Session, cfg, repeats: int, view: bool = False) -> dict[str, Any]:
    """Frame FRAME rendered ``repeats`` + 1 times (the first warms up): the fire pass's
    median ms, the HDR image and (``view``) the depth buffer with what it takes to read it."""
    with session.host(cfg) as host:
        host.collect_stats = True
        ms = []
        for k in range(repeats + 1):
            host.frame(FRAME)
            if k:
                ms.append(_fire_ms(host))
        out: dict[str, Any] = {"ms": statistics.median(ms) if ms else math.nan,
                               "hdr": _hdr(host)}
        if view:
            t = host.clock.time(FRAME)
            state = host.camera_at(t)
            inputs = host.inputs(FRAME, t, state)
            out["view"] = ViewInfo(host.targets.size, inputs.camera_position, inputs.view_relative,
                                   inputs.projection, state.near, state.far, host.depth)
            out["depth"] = host.targets.read_depth()
        return out


def _sequence(session: Session, cfg, pairs: int) -> dict[str, Any]:
    """Frames 0..pairs: the 8-bit outputs, the first frame's HDR, the median fire ms."""
    with session.host(cfg) as host:
        host.collect_stats = True
        ms, rgb, hdr = [], [], None
        for i in range(pairs + 1):
            host.frame(i)
            ms.append(_fire_ms(host))
            rgb.append(host.read_rgb())
            if hdr is None:
                hdr = _hdr(host)
        return {"ms": statistics.median(ms), "rgb": rgb, "hdr": hdr}


def _background(session: Session, scene: str) -> np.ndarray:
    """The scene's HDR frame without fire (static camera and sky: any frame)."""
    return session.cached(f"background:{scene}", lambda: _still(
        session, session.with_overrides(_base(session, scene),
                                        [Override.at("fire.intensity", 0)]), 0)["hdr"])


def _reference(session: Session, scene: str) -> dict[str, Any]:
    """The reference's contribution, peak, covered pixels and mean (cached per scene)."""
    def make():
        settings = {"steps": REFERENCE_STEPS, "jitter": False}
        if scene == OCCLUDER_SCENE:
            settings["adaptive"] = True
        got = _still(session, _config(session, scene, settings), 1, view=scene == OCCLUDER_SCENE)
        contrib = got["hdr"] - _background(session, scene)
        return {**got, "contrib": contrib, "peak": float(contrib.max()),
                "mask": np.any(contrib != 0.0, axis=-1), "mean": float(contrib.mean())}
    return session.cached(f"reference:{scene}", make)


def _covered(contrib: np.ndarray) -> int:
    return int(np.any(contrib != 0.0, axis=-1).sum())


# -- cases -------------------------------------------------------------------------------------

def _run(session: Session, case: Case) -> Row:
    kind = case.settings["kind"]
    if kind == "goal":
        row = GOALS[case.label](session, case)
    elif kind == "flicker":
        row = _flicker(session, case)
    elif kind == "occluder":
        row = _occluder(session, case)
    else:
        row = _steps(session, case)
    session.state.setdefault("rows", []).append(row)
    return row


def _steps(session: Session, case: Case) -> Row:
    ref = _reference(session, SCENE)
    if case.settings["kind"] == "reference":
        got = ref
    else:
        got = _still(session, _config(session, SCENE, dict(case.settings)),
                     _repeats(session, case.settings["steps"]))
    contrib = got["hdr"] - _background(session, SCENE)
    error = rmse(contrib, ref["contrib"], ref["mask"]) / ref["peak"]
    mean = float(contrib.mean())
    extra = {"ms": got["ms"], "pixels": _covered(contrib), "mask_px": int(ref["mask"].sum()),
             "peak": ref["peak"], "rmse_pct": 100.0 * error,
             "psnr_db": psnr(1.0, error), "mean": mean, "mean_vs_ref": mean / ref["mean"]}
    return Row(case.label, dict(case.settings), got["ms"] / 1000.0, 100.0 * error, extra)


def occluder_mask(depth: np.ndarray, view: ViewInfo, units: Sequence[Any],
                  rotations: Sequence[np.ndarray]) -> np.ndarray:
    """Pixels where an opaque surface (depth written: the sky writes none) lies inside a fire
    unit's box [-w, w] x [0, 1] x [-w, w] (local, unit heights): where the march ends on it."""
    solid = terrain_mask(depth, view.depth)
    world = surface_points(depth, view) + view.camera          # float64 world points
    inside = np.zeros(depth.shape, dtype=bool)
    for unit, rot in zip(units, rotations, strict=True):
        local = (world - np.asarray(unit.position, dtype=np.float64)) @ rot / unit.size
        inside |= ((np.abs(local[..., 0]) <= unit.width) & (np.abs(local[..., 2]) <= unit.width)
                   & (local[..., 1] >= 0.0) & (local[..., 1] <= 1.0))
    return solid & inside


def _intersection(session: Session) -> dict[str, Any]:
    """The occluder reference and its mask: surface inside the box, fire in front of it."""
    def make():
        ref = _reference(session, OCCLUDER_SCENE)
        units = _base(session, OCCLUDER_SCENE).passes["fire"].drawn
        rotations = [rotation_matrix(u.rotation) for u in units]
        mask = occluder_mask(ref["depth"], ref["view"], units, rotations) & ref["mask"]
        return {**ref, "near": mask}
    return session.cached("intersection", make)


def _occluder(session: Session, case: Case) -> Row:
    s = case.settings
    if not _occluders_available(session):
        return Row(case.label, dict(s), math.nan, math.nan,
                   {"goal": f"scene {OCCLUDER_SCENE} does not load (no pass offers solids)"})
    ref = _intersection(session)
    if s["steps"] >= REFERENCE_STEPS:
        got = ref
    else:
        got = _still(session, _config(session, OCCLUDER_SCENE, dict(s)),
                     _repeats(session, s["steps"]))
    contrib = got["hdr"] - _background(session, OCCLUDER_SCENE)
    error = rmse(contrib, ref["contrib"], ref["near"]) / ref["peak"]
    extra: dict[str, Any] = {"ms": got["ms"], "pixels": _covered(contrib),
                             "mask_px": int(ref["near"].sum()), "peak": ref["peak"],
                             "rmse_pct": 100.0 * error, "psnr_db": psnr(1.0, error)}
    if s["adaptive"] and s["steps"] < REFERENCE_STEPS:
        fixed = _find(session, kind="occluder", steps=s["steps"], jitter=s["jitter"],
                      adaptive=False)
        if fixed is not None:
            extra["factor"] = fixed.extra["rmse_pct"] / max(extra["rmse_pct"], 1e-12)
    return Row(case.label, dict(s), math.nan, math.nan, extra)


def _flicker(session: Session, case: Case) -> Row:
    s = dict(case.settings)
    pairs = FLICKER_PAIRS_QUICK if session.quick else FLICKER_PAIRS_FULL
    got = _sequence(session, _config(session, SCENE, s, frozen=True), pairs)
    covered = np.any(got["hdr"] - _background(session, SCENE) != 0.0, axis=-1)
    grey = [luma(img) for img in got["rgb"]]
    covered = _at_size(covered, grey[0].shape)       # render scale < 1: the HDR is smaller
    values = [ssim(a, b, 255.0, covered) for a, b in itertools.pairwise(grey)]
    frame = [ssim(a, b, 255.0) for a, b in itertools.pairwise(grey)]
    extra = {"ms": got["ms"], "pixels": int(covered.sum()), "ssim": statistics.fmean(values),
             "ssim_min": min(values), "ssim_frame": statistics.fmean(frame)}
    return Row(case.label, s, math.nan, math.nan, extra)


# -- goals -------------------------------------------------------------------------------------

def _rows(session: Session, kind: str) -> list[Row]:
    return [r for r in session.state.get("rows", []) if r.settings.get("kind") == kind]


def _find(session: Session, **settings: Any) -> Row | None:
    for r in session.state.get("rows", []):
        if all(r.settings.get(k) == v for k, v in settings.items()):
            return r
    return None


def _goal(label: str, goal: str, met: bool | None, **extra: Any) -> Row:
    return Row(label, {"kind": "goal"}, math.nan, math.nan,
               {**extra, "goal": goal, "met": met})


def _goal_rmse(session: Session, case: Case) -> Row:
    rows = [r for r in _rows(session, "steps")
            if r.settings["jitter"] and r.settings["steps"] <= GOAL_RMSE_STEPS]
    want = f"RMSE <= {GOAL_RMSE_PCT:g} % of peak at <= {GOAL_RMSE_STEPS} steps with jitter"
    if not rows:
        return _goal(case.label, f"{want}: no row", None)
    meets = sorted((r for r in rows if r.error <= GOAL_RMSE_PCT),
                   key=lambda r: r.settings["steps"])
    at = max(rows, key=lambda r: r.settings["steps"])
    text = ", ".join(f"{r.settings['steps']}: {r.error:.2f} %" for r in rows)
    first = f"; met from {meets[0].settings['steps']} steps" if meets else ""
    return _goal(case.label, f"{want}: {text}{first}", bool(meets), rmse_pct=at.error)


def _goal_adaptive(session: Session, case: Case) -> Row:
    rows = [r for r in _rows(session, "occluder") if "factor" in r.extra]
    want = "adaptive stepping lowers the RMSE near the intersection (fixed / adaptive)"
    if not rows:
        why = "" if _occluders_available(session) else f" ({OCCLUDER_SCENE} does not load)"
        return _goal(case.label, f"{want}: no occluder rows{why}", None)
    text = ", ".join(f"{r.settings['steps']} {_jit(r.settings['jitter'])}: "
                     f"{r.extra['factor']:.2f}x" for r in rows)
    low = min(r.extra["factor"] for r in rows)
    return _goal(case.label, f"{want}: {text}", low > 1.0, factor=low)


def _goal_brightness(session: Session, case: Case) -> Row:
    want = (f"mean brightness at {', '.join(map(str, BRIGHTNESS_STEPS))} steps within "
            f"{GOAL_BRIGHTNESS_PCT:g} % of {BRIGHTNESS_BASE}")
    parts, worst = [], 0.0
    for jitter in (True, False):
        base = _find(session, kind="steps", steps=BRIGHTNESS_BASE, jitter=jitter)
        for n in BRIGHTNESS_STEPS:
            row = _find(session, kind="steps", steps=n, jitter=jitter)
            if base is None or row is None:
                return _goal(case.label, f"{want}: no {n} / {BRIGHTNESS_BASE} rows", None)
            dev = 100.0 * (row.extra["mean"] / base.extra["mean"] - 1.0)
            worst = max(worst, abs(dev))
            parts.append(f"{n} {_jit(jitter)}: {dev:+.2f} %")
    return _goal(case.label, f"{want}: {', '.join(parts)}; largest {worst:.2f} %",
                 worst <= GOAL_BRIGHTNESS_PCT)


def _flicker_rows(session: Session, animate: bool) -> list[Row]:
    return [r for r in _rows(session, "flicker") if r.settings["animate_jitter"] == animate]


def _ssim_asked(session: Session, case: Case) -> Row:
    rows = _flicker_rows(session, True)
    want = (f"mean SSIM of consecutive frames >= {ASKED_SSIM:g} with the jitter changing "
            f"per frame (asked by users, not an issue goal)")
    if not rows:
        return _goal(case.label, f"{want}: no rows", None)
    text = ", ".join(f"{r.settings['steps']}: {r.extra['ssim']:.4f}" for r in rows)
    meets = [r.settings["steps"] for r in rows if r.extra["ssim"] >= ASKED_SSIM]
    return _goal(case.label, f"{want}: {text}; met at {meets or 'none'}",
                 len(meets) == len(rows), ssim=min(r.extra["ssim"] for r in rows))


def _frozen_check(session: Session, case: Case) -> Row:
    rows = _flicker_rows(session, False)
    want = "SSIM of consecutive frames without animate_jitter is exactly 1 (time frozen)"
    if not rows:
        return _goal(case.label, f"{want}: no rows", None)
    low = min(min(r.extra["ssim_min"], r.extra["ssim_frame"]) for r in rows)
    return _goal(case.label, f"{want}: lowest {low!r}", low == 1.0, ssim=low)


GOALS = {"GOAL rmse": _goal_rmse, "GOAL adaptive": _goal_adaptive,
         "GOAL brightness": _goal_brightness, "SSIM asked": _ssim_asked,
         "frozen check": _frozen_check}


SWEEP = Sweep(
    name="fire",
    doc="fire: ray-march steps with/without jitter against a 1024-step reference (linear "
        "HDR), banding at an occluder (adaptive vs fixed), jitter flicker (SSIM), brightness",
    cases=_cases,
    run=_run,
    time_label="fire pass seconds per frame (median, wall clock around ctx.finish())",
    error_label="RMSE of the fire's contribution over its pixels, % of the reference's peak",
    columns=COLUMNS,
    group_by="jitter",
    takes_sets=True,
    highlight=lambda row: row.label == f"steps {GOAL_RMSE_STEPS} jitter",
    notes=(
        f"Scene `{SCENE}` (one `blaze` unit 1 m high filling the middle of the frame, static "
        f"camera, no point light) at frame {FRAME} (t = 1 s), 640x360 (--quick: 320x180, "
        "fewer cases, one timing each); `steps` = `fire.steps` (samples per unit diameter). "
        "Images are compared in linear HDR as the fire's contribution: the frame minus the "
        "same frame with `fire.intensity = 0`. `reference`: 1024 steps, no jitter. `peak`: the "
        "largest channel of the reference's contribution; `mask_px`: the pixels it covers "
        "(non-zero contribution), over which `rmse_pct` (every channel, % of `peak`, also the "
        "`error` column) and `psnr_db` = 20 log10(peak / RMSE) are taken; `pixels`: the "
        "pixels this row's fire covers. `ms` (= `seconds`): the fire pass's wall time around "
        "`ctx.finish()`, median of 5 frames (3 at >= 128 steps, 1 for references and in "
        "--quick), renderer in the header. `mean`: the contribution's mean over the frame "
        "and channels; `mean_vs_ref`: / the reference's. Occluder rows: scene "
        f"`{OCCLUDER_SCENE}` (a sphere through the flame), reference at 1024 steps without "
        "jitter, adaptive; the error is taken only near the intersection: `mask_px` = pixels "
        "whose depth-buffer surface point lies inside the unit's box (where the march ends on "
        "the solid) and where the reference's fire is non-zero; `factor` (adaptive rows) = "
        "the fixed row's RMSE / the adaptive row's at the same steps and jitter. Flicker "
        "rows: `fire.speed = fire.rise = 0` (time frozen), jitter on, frames 0..8 (--quick "
        "0..3); `ssim`: mean over consecutive pairs of the SSIM (Wang et al. 2004: 11x11 "
        "Gaussian window, sigma 1.5, K1 0.01, K2 0.03, L = 255) of the 8-bit output's luma "
        "(0.2989 R + 0.5870 G + 0.1140 B), averaged over the window centres the fire covers; "
        "`ssim_min` the lowest pair; `ssim_frame` the mean over the whole frame; `frozen`: "
        "the same with `animate_jitter = false` (must be exactly 1). Occluder, flicker and "
        "goal rows have no `seconds`/`error` (not on the plot: different images); their "
        "time is in `ms`. Goal rows: `met` True/False with the measured numbers in `goal`."),
)
SWEEPS = (SWEEP,)
