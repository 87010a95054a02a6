"""Headless capture: frames to PNG (:mod:`.frames`), frame ranges as shards (:mod:`.ranges`),
simulation snapshots kept on disk between shards (:mod:`noisefx.scene.state_store`),
supersampling (:mod:`.supersample`), and animations / videos from frames (:mod:`.encode`)."""

from noisefx.capture.frames import (
    CaptureError,
    CaptureResult,
    Progress,
    capture,
    frame_name,
    write_json_atomic,
)
from noisefx.capture.signals import Terminated, terminate_as_interrupt

__all__ = ["CaptureError", "CaptureResult", "Progress", "Terminated", "capture", "frame_name",
           "terminate_as_interrupt", "write_json_atomic"]
