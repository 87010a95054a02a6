"""The render-scale sweep (``noisefx report render-scale``): every scene's frame at render
scales 1, 0.75 and 0.5 with each upscaler, its frame time against its distance from the frame
at scale 1 (SSIM and RMSE), and the upscale pass's own ms.

Effect-independent (it changes ``render.scale`` and ``render.upscaler`` only), so it lives
beside the noise library's sweeps (:data:`noisefx.analysis.studies.OWN_MODULES`). Each scene
is hosted once and brought to its frame once; the cases change the scale live on that host
(the live path equals a fresh host bit for bit: ``tests/test_upscale.py``), so no case
replays the simulations.
"""

from __future__ import annotations

import statistics
from typing import Any

from noisefx.schema.override import Override
from noisefx.study.harness import Case, Row, Session, Sweep
from noisefx.study.metrics import luma, rmse, ssim

SCENES = ("showcase", "landscape", "particles_fire")
QUICK_SCENES = ("landscape",)
SCALES = (1.0, 0.75, 0.5)
UPSCALERS = ("bilinear", "easu", "easu_rcas")
SIZE, QUICK_SIZE = (320, 180), (160, 90)
FRAME = 60
REPEATS, QUICK_REPEATS = 5, 2
COLUMNS = ("ms", "upscale_ms", "ssim", "rmse")


def _cases(quick: bool) -> list[Case]:
    out = []
    for scene in QUICK_SCENES if quick else SCENES:
        for scale in SCALES:
            for up in (UPSCALERS[-1],) if scale == 1.0 else UPSCALERS:
                label = f"{scene} scale 1" if scale == 1.0 else f"{scene} {scale:g} {up}"
                out.append(Case(label, {"scene": scene, "scale": scale, "upscaler": up}))
    return out


def _host(session: Session, scene: str) -> Any:
    """The scene hosted once at the sweep's size and brought to :data:`FRAME`."""

    def make() -> tuple[Any, Any]:
        size = QUICK_SIZE if session.quick else SIZE
        config = session.scene(scene, [Override.at("render.size", list(size))])
        hosting = session.host(config)
        host = hosting.__enter__()
        host.collect_stats = True
        host.frame(FRAME)                  # compiles and replays the simulations once
        return hosting, host

    return session.cached(f"host {scene}", make, lambda made: made[0].__exit__(None, None,
                                                                              None))[1]


def _measure(session: Session, host: Any, scale: float, upscaler: str) -> dict[str, Any]:
    config = session.with_overrides(host.config, [Override.at("render.scale", scale),
                                                  Override.at("render.upscaler", upscaler)])
    host.set_fixed(config)
    host.frame(FRAME)                      # warm: the new targets, the upscale programs
    frames, upscale = [], []
    for _ in range(QUICK_REPEATS if session.quick else REPEATS):
        host.frame(FRAME)
        frames.append(host.stats.ms)
        upscale.append(sum(p.ms for p in host.stats.passes if p.name == "upscale"))
    return {"ms": statistics.median(frames), "upscale_ms": statistics.median(upscale),
            "rgb": host.read_rgb()}


def _run(session: Session, case: Case) -> Row:
    s = case.settings
    host = _host(session, s["scene"])
    reference = session.cached(f"reference {s['scene']}",
                               lambda: _measure(session, host, 1.0, UPSCALERS[-1]))
    got = reference if s["scale"] == 1.0 else _measure(session, host, s["scale"],
                                                       s["upscaler"])
    similarity = ssim(luma(got["rgb"]), luma(reference["rgb"]))
    extra = {"ms": got["ms"], "upscale_ms": got["upscale_ms"], "ssim": similarity,
             "rmse": rmse(got["rgb"], reference["rgb"])}
    return Row(case.label, dict(s), got["ms"] / 1000.0, 1.0 - similarity, extra)


SWEEP = Sweep(
    name="render-scale",
    doc="render scale x upscaler per scene: frame ms against 1 - SSIM to the frame at scale 1",
    cases=_cases,
    run=_run,
    time_label="frame seconds (median, wall clock around ctx.finish() per pass)",
    error_label="1 - SSIM (luma) against the frame at render scale 1",
    columns=COLUMNS,
    group_by="upscaler",
    takes_sets=True,
    front_by="scene",
    notes=(f"Frame {FRAME} of each scene at {SIZE[0]}x{SIZE[1]} (quick: "
           f"{QUICK_SIZE[0]}x{QUICK_SIZE[1]}, landscape only) unless `--set render.size=...`, "
           "hosted once and changed live. `ms`: the whole frame (the simulations are already at "
           "the frame: no step); `upscale_ms`: the output step below scale 1 (tone map at the "
           "render size, upscale, sharpen); `ssim`: luma SSIM (Wang et al. 2004, 11x11 "
           "Gaussian) and `rmse`: 8-bit RMSE, both against the same frame at scale 1 - which "
           "also measures what the passes themselves draw differently at fewer pixels (LOD, "
           "ray-march jitter, sprite footprints), not the upscaler alone."),
)

SWEEPS = (SWEEP,)
