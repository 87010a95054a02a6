"""The occluders' extreme case: the whole scene 9.9e6 m out, near the edge of the world's range
(+-1e7 m, :mod:`noisefx.passes.world`). Everything is drawn relative to the camera and the
solids are ray cast analytically, so the image is the same (measured: bit for bit). Run by
``tests/test_extremes.py`` and ``noisefx report extremes``.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from noisefx.passes.extreme import ExtremeCase, Measured
from noisefx.passes.metrics import levels_apart
from noisefx.passes.study import Session

SHIFT = np.array([9.9e6, 0.0, -9.9e6])
SIZE, FRAME = (256, 144), 45          # the golden's size and frame (tests/scenes.py)


def _moved(point: tuple[float, float, float]) -> tuple[float, ...]:
    return tuple(float(v) for v in np.asarray(point, dtype=np.float64) + SHIFT)


def _frame(session: Session, config: Any) -> np.ndarray:
    with session.host(config) as host:
        host.frame(FRAME)
        return host.read_rgb()


def _run_far(session: Session) -> Measured:
    """The occluders scene at the golden's size and frame, and the same with the camera (and
    its path) and every solid moved by :data:`SHIFT`, compared in 8-bit levels."""
    base = session.scene("occluders", [f"render.size=[{SIZE[0]}, {SIZE[1]}]"])
    cam = base.camera
    path = tuple(dataclasses.replace(k, position=_moved(k.position), target=_moved(k.target))
                 for k in cam.path)
    camera = dataclasses.replace(cam, position=_moved(cam.position),
                                 target=_moved(cam.target), path=path)
    occ = base.occluders
    solids = tuple(dataclasses.replace(s, center=_moved(s.center)) for s in occ.solids)
    far = dataclasses.replace(base, camera=camera).with_pass(
        "occluders", dataclasses.replace(occ, solids=solids))
    d = levels_apart(_frame(session, far), _frame(session, base))
    v = {**d, "camera_x": float(far.camera.position[0])}
    same = "bit for bit the same" if d["max"] == 0 else (
        f"largest difference {d['max']:g} levels, {d['off']:g} px > 2, mean shift "
        f"{d['bias']:.2f}")
    return Measured(v, f"camera at x = {v['camera_x']:.7g} m: {same}")


EXTREMES: tuple[ExtremeCase, ...] = (
    ExtremeCase(
        "the scene 9.9e6 m out", "the occluders scene (camera, its path and every solid) moved "
        "by (9.9e6, 0, -9.9e6) m renders the same image: no pixel more than 2 levels off and "
        "no channel's mean shifted by more than 0.75 (stricter than the golden comparison)",
        _run_far,
        {"moved": lambda v: v["camera_x"] > 9.8e6, "no pixel > 2 levels off": lambda v:
         v["off"] == 0, "mean shift <= 0.75": lambda v: v["bias"] <= 0.75}),
)
