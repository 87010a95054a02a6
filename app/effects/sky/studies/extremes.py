"""The sky's extreme case: a camera 9.9e6 m out, near the edge of the world's range (+-1e7 m).
The view rays come from the camera-relative inverse view-projection, so the sky cannot depend
on where the camera is: the image must be bit for bit the one at the scene's own camera. Run
by ``tests/test_extremes.py`` and ``noisefx report extremes``.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from noisefx.passes.extreme import ExtremeCase, Measured
from noisefx.passes.metrics import levels_apart
from noisefx.passes.study import Session

SHIFT = np.array([9.9e6, 0.0, -9.9e6])
FRAME = 45


def _run_far(session: Session) -> Measured:
    """The sky scene at 256x144, frame 45, seen from its own camera and from the same camera
    moved by :data:`SHIFT` (position and target: the same view direction)."""
    config = session.scene("sky", ["render.size=[256, 144]"])
    images = []
    with session.host(config) as host:
        cam = host.camera_at(host.clock.time(FRAME))
        far = dataclasses.replace(
            cam, position=tuple(np.asarray(cam.position, dtype=np.float64) + SHIFT),
            target=tuple(np.asarray(cam.target, dtype=np.float64) + SHIFT))
        for camera in (cam, far):
            host.frame(FRAME, camera=camera)
            images.append(host.read_rgb())
    d = levels_apart(images[1], images[0])
    v = {**d, "identical": bool(np.array_equal(images[0], images[1])),
         "camera_x": float(far.position[0])}
    return Measured(v, f"camera at x = {v['camera_x']:.7g} m: "
                       + ("bit for bit the same" if v["identical"]
                          else f"largest difference {d['max']:g} levels"))


EXTREMES: tuple[ExtremeCase, ...] = (
    ExtremeCase(
        "camera 9.9e6 m out", "the sky seen from a camera moved by (9.9e6, 0, -9.9e6) m is bit "
        "for bit the sky seen from the scene's camera (camera-relative view rays)", _run_far,
        {"moved": lambda v: v["camera_x"] > 9.8e6, "bit-identical": lambda v: v["identical"]}),
)
