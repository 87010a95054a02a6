"""The fire's stiff and extreme cases, each measured in the twin scene of
:mod:`noisefx.effects.fire.studies.twin_check` (one 1.1 m unit alone over black, 160x90, two octaves
of turbulence, jitter on unless said): step counts 1 and 4096, roughness 100, density 1e4,
units that draw nothing, a camera inside a unit, a week-long run and a unit 1e7 m out.

Where a case can draw, its image is compared with the float64 march pixel for pixel
(``err/tol``: the largest |GPU - twin| / (REL |twin| + ABS), the float16 target's rounding;
must be <= 1). The tolerances were measured on llvmpipe (Mesa 22.3.6, LLVM 15) first: the
measured values are in the docstrings. Run by ``tests/test_extremes.py`` and ``noisefx report
extremes``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from noisefx.effects.fire.settings import VARIANTS
from noisefx.effects.fire.studies.twin_check import (
    ABS,
    REL,
    UNIT,
    document,
    shoot,
    twin_error,
    twin_march,
    twin_unit,
)
from noisefx.passes.extreme import ExtremeCase, Measured
from noisefx.passes.study import Session

TWO_OCTAVES = {"weights": [1.0, 0.5]}
WEEK_S = 604_800.0                      # seconds in a week
FAR = np.array([9.9e6, 0.0, -9.9e6])    # within the world range, +-1e7 m

# name -> (fire keys, units): the settings the finite and twin checks share
SETTINGS: dict[str, tuple[dict[str, Any], list[dict[str, Any]]]] = {
    "roughness 100": ({"roughness": 100.0}, [UNIT]),
    "steps 1": ({"steps": 1}, [UNIT]),
    "steps 4096, tiny unit": ({"steps": 4096}, [{**UNIT, "size": 0.2}]),
    "zero-size unit": ({}, [{**UNIT, "size": 0.0}]),
    "unit behind the camera": ({}, [{**UNIT, "position": [0.5, 0.3, 5.0]}]),
    "intensity 0": ({"intensity": 0.0}, [UNIT]),
    "huge density": ({"density": 1e4}, [UNIT]),
}


def _config(session: Session, name: str) -> Any:
    fire, units = SETTINGS[name]
    return session.document(document(fire={**fire, "jitter": True}, units=units,
                                     noise=TWO_OCTAVES))


def _fire_programs(host: Any) -> list[str]:
    return [b.name for b in host.built() if b.kind == "program" and "fire/" in b.name]


def _finite(session: Session, name: str) -> dict[str, Any]:
    """Frame 3: finite and non-negative, how many pixels are lit, the fire programs built."""
    with session.host(_config(session, name)) as host:
        hdr = shoot(host, 3).hdr
        programs = _fire_programs(host)
    return {"finite": bool(np.isfinite(hdr).all()), "non_negative": bool((hdr >= 0.0).all()),
            "lit_px": int((hdr.max(-1) > 0.0).sum()), "max": float(hdr.max()),
            "fire_programs": len(programs)}


def _against_twin(session: Session, name: str) -> dict[str, Any]:
    """Frame 0 against the float64 march with the pass's turbulence twin. Roughness 100
    multiplies the GPU's float32 noise error (~3e-6 at these |p| <= 8 lattice units) by
    100 sqrt(y) in the lookup height, so there the tolerance adds the twin's own change when
    every turbulence value moves by +-1e-5 (``noise_err_tol``; elsewhere it equals err/tol)."""
    cfg = _config(session, name)
    with session.host(cfg) as host:
        shot = shoot(host)
        twin, usable = twin_march(host, cfg, shot, turbulence=True)
        noise_term = np.zeros_like(twin)
        if name == "roughness 100":
            for shift in (-1e-5, 1e-5):
                moved, _ = twin_march(host, cfg, shot, turbulence=True, turbulence_shift=shift)
                noise_term = np.maximum(noise_term, np.abs(moved - twin))
    ratio, worst = twin_error(shot.hdr, twin, usable)
    err = np.abs(shot.hdr - twin)[usable]
    with_noise = float((err / (REL * np.abs(twin[usable]) + ABS + noise_term[usable])).max())
    return {"err_tol": ratio, "noise_err_tol": with_noise, "max_err": worst,
            "twin_lit_px": int((twin.max(-1) > 1e-3).sum())}


def _drawable(name: str, measured: str) -> ExtremeCase:
    """A case that draws: finite, lit, and the float64 march's image."""
    def run(session: Session) -> Measured:
        v = {**_finite(session, name), **_against_twin(session, name)}
        return Measured(v, f"{v['lit_px']} lit px (max {v['max']:.3g}), finite; against the "
                           f"float64 march err/tol {v['err_tol']:.3f}"
                           + (f", {v['noise_err_tol']:.3f} with the noise term"
                              if name == "roughness 100" else "")
                           + f" (max |err| {v['max_err']:.2e})")

    return ExtremeCase(
        name, f"{measured}: renders finite and non-negative, some pixels lit, and equals the "
        "float64 march pixel for pixel (err/tol <= 1)", run,
        {"finite": lambda v: v["finite"], "non-negative": lambda v: v["non_negative"],
         "lit": lambda v: v["lit_px"] > 0, "equals the twin": lambda v: v["noise_err_tol"] <= 1})


def _blank(name: str, measured: str, builds_nothing: bool) -> ExtremeCase:
    """A case that cannot draw anything: black (and, where nothing can be seen at all, no fire
    program built)."""
    def run(session: Session) -> Measured:
        v = _finite(session, name)
        return Measured(v, f"{v['lit_px']} lit px, {v['fire_programs']} fire programs built")

    checks = {"finite": lambda v: v["finite"], "non-negative": lambda v: v["non_negative"],
              "black": lambda v: v["lit_px"] == 0}
    if builds_nothing:
        checks["no fire program built"] = lambda v: v["fire_programs"] == 0
    what = "black, no fire program built" if builds_nothing else "black"
    return ExtremeCase(name, f"{measured}: {what}", run, checks)


INSIDE = {"position": [0.05, 0.35, 0.02], "target": [0.6, 0.55, -0.3], "fov": 60.0,
          "near": 0.01, "far": 100.0}


def _inside(weights: list[float]) -> ExtremeCase:
    """The camera inside the unit's box (and inside the flame), looking out sideways: every
    pixel is drawn (the box's back faces cover the screen), finite, and the image matches the
    twin marched from the same point - flat, and with the default turbulence through the
    pass's float64 noise twin (float32 noise differs by ~1e-6, far below the float16 storage).
    (Measured: flat err/tol 0.445, turbulent 0.473; mean brightness ratio 0.9996, 0.9997.)"""
    turbulent = len(weights) > 1

    def run(session: Session) -> Measured:
        unit = {"position": [0.0, 0.0, 0.0], "size": 1.0, "light": 0.0}
        cfg = session.document(document(units=[unit], camera=INSIDE, noise={"weights": weights},
                                        fire={"jitter": True}))
        with session.host(cfg) as host:
            shot = shoot(host)
            twin, usable = twin_march(host, cfg, shot, turbulence=turbulent)
            b = twin_unit(host, cfg).box_width
        ratio, worst = twin_error(shot.hdr, twin, usable)
        v = {"inside": bool(np.all(np.abs(np.asarray(INSIDE["position"][::2])) < b)),
             "finite": bool(np.isfinite(shot.hdr).all()), "err_tol": ratio, "max_err": worst,
             "brightness": float(shot.hdr.mean() / twin.mean()),
             "lit_share": float((shot.hdr.max(-1) > 1e-3).mean())}
        return Measured(v, f"lit share {v['lit_share']:.2f}, brightness GPU / twin "
                           f"{v['brightness']:.4f}, err/tol {ratio:.3f} (max |err| {worst:.2e})")

    what = "five octaves of turbulence" if turbulent else "flat (no turbulence)"
    return ExtremeCase(
        f"camera inside a unit, {'turbulent' if turbulent else 'flat'}",
        f"{what}, looking out sideways from inside the flame: over half the screen lit, "
        "finite, the float64 march from the same point (err/tol <= 1, mean within 1 %)", run,
        {"the camera is inside the box": lambda v: v["inside"],
         "finite": lambda v: v["finite"], "over half lit": lambda v: v["lit_share"] > 0.5,
         "equals the twin": lambda v: v["err_tol"] <= 1.0,
         "mean within 1 %": lambda v: abs(v["brightness"] - 1.0) < 0.01})


def _frame_change(session: Session, cfg: Any, index: int) -> tuple[float, bool]:
    """Mean |HDR(index + 1) - HDR(index)| on one host, and whether both are finite."""
    with session.host(cfg) as host:
        a = shoot(host, index).hdr
        b = shoot(host, index + 1).hdr
    return float(np.abs(b - a).mean()), bool(np.isfinite(a).all() and np.isfinite(b).all())


def _run_long(session: Session, seconds: float) -> Measured:
    """Per variant: the change between consecutive frames at t = ``seconds`` against t = 0."""
    v: dict[str, Any] = {}
    parts = []
    for variant in VARIANTS:
        cfg = session.document(document(fire={"variant": variant, "jitter": True}))
        index = round(seconds * cfg.render.fps)
        start, ok0 = _frame_change(session, cfg, 0)
        late, ok1 = _frame_change(session, cfg, index)
        v[variant] = {"start": start, "late": late, "finite": ok0 and ok1,
                      "ratio": late / start if start > 0 else float("nan")}
        parts.append(f"{variant} {v[variant]['ratio']:.2f}")
    return Measured(v, f"change per frame at t = {seconds:g} s / at t = 0: {', '.join(parts)}")


def _animates(v: dict[str, Any]) -> bool:
    return all(r["start"] > 0.0 and r["late"] > 0.0 and r["finite"] for r in v.values())


def _long_run(seconds: float, label: str, measured: str) -> ExtremeCase:
    return ExtremeCase(
        label, f"t = {seconds:g} s, every variant: consecutive frames still differ, by about as "
        "much as frames 0 and 1 (within 3x): the noise time and the rise scroll go through the "
        f"float64 far-origin split, not a float32 that would freeze or jump{measured}",
        lambda session: _run_long(session, seconds),
        {"still animates": _animates,
         "within 3x of t = 0": lambda v: all(1 / 3 < r["ratio"] < 3 for r in v.values())})


def _shifted(raw: dict[str, Any], shift: np.ndarray) -> dict[str, Any]:
    """``raw`` with the camera and every unit moved by ``shift`` (float64 sums)."""
    def moved(p: list[float]) -> list[float]:
        return [float(x) for x in np.asarray(p, dtype=np.float64) + shift]

    raw["camera"] = {**raw["camera"], "position": moved(raw["camera"]["position"]),
                     "target": moved(raw["camera"]["target"])}
    raw["fire"]["units"] = [{**u, "position": moved(u["position"])} for u in raw["fire"]["units"]]
    return raw


def _run_far(session: Session) -> Measured:
    """The twin scene moved by (9.9e6, 0, -9.9e6) m, against the float64 march there (which
    evaluates the turbulence twin at the true world points in float64)."""
    cfg = session.document(_shifted(document(fire={"jitter": True}, noise=TWO_OCTAVES), FAR))
    with session.host(cfg) as host:
        shot = shoot(host)
        twin, usable = twin_march(host, cfg, shot, turbulence=True)
    ratio, worst = twin_error(shot.hdr, twin, usable)
    lit = int((twin.max(-1) > 1e-3).sum())
    v = {"finite": bool(np.isfinite(shot.hdr).all()), "err_tol": ratio, "max_err": worst,
         "twin_lit_px": lit, "camera_x": float(cfg.camera.position[0])}
    return Measured(v, f"{lit} lit px; against the float64 march at 9.9e6 m err/tol "
                       f"{ratio:.3f} (max |err| {worst:.2e})")


EXTREMES: tuple[ExtremeCase, ...] = (
    _drawable("steps 1", "one sample per unit diameter"),
    _drawable("steps 4096, tiny unit", "4096 samples per diameter of a 0.2 m unit (~20 px)"),
    _drawable("roughness 100", "a lookup pulled down by 100 unit heights x turbulence (the "
              "occupancy grid then skips nothing)"),
    _drawable("huge density", "density 1e4 (the early exit at T < 1e-4 after the first dense "
              "sample)"),
    _blank("zero-size unit", "size 0", builds_nothing=True),
    _blank("intensity 0", "fire.intensity 0", builds_nothing=True),
    _blank("unit behind the camera", "the only unit 3 m behind the camera",
           builds_nothing=False),
    _inside([0.0]),
    _inside([1.0, 0.5, 0.25, 0.125, 0.0625]),
    _long_run(WEEK_S, "a week-long run, t = 604800 s", ""),
    _long_run(1e6, "t = 1e6 s", " (measured ratios: turbulence4 0.80, flow_turbulence3 1.46, "
              "turbulence3 0.93)"),
    ExtremeCase("camera and unit 9.9e6 m out",
                "the twin scene moved by (9.9e6, 0, -9.9e6) m equals the float64 march there "
                "(noise at camera-relative points, the origin split per octave in float64; "
                "err/tol <= 1)", _run_far,
                {"finite": lambda v: v["finite"], "lit": lambda v: v["twin_lit_px"] > 300,
                 "moved": lambda v: v["camera_x"] > 9.8e6,
                 "equals the twin": lambda v: v["err_tol"] <= 1.0}),
)
