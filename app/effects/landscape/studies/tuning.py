"""The landscape's knobs for the frame-budget tuner: the target triangle size on screen
(the tessellation level of detail; the octave cut-off buys little on llvmpipe: the report's
``octaves`` rows). Candidates 0.75x to 3x the scene's target; the reference is half of it."""

from __future__ import annotations

from typing import Any

from noisefx.passes.tuning import Tuning, scaled

FACTORS = (0.75, 1.0, 1.5, 2.0, 3.0)


def _points(s: Any) -> list[dict[str, Any]]:
    return [{"target_px": t} for t in scaled(s.target_px, FACTORS, lo=0.5)]


def _reference(s: Any) -> dict[str, Any]:
    return {"target_px": max(0.25, 0.5 * s.target_px)}


TUNING = Tuning("landscape", _points, _reference,
                "target_px: the target triangle edge on screen (tessellation level of detail)")
