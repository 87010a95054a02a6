"""The fire's knobs for the frame-budget tuner: samples per unit diameter (``steps``, 0.5x
to 1.5x the scene's) and the march resolution (half or full). The reference: twice the most
steps, at full resolution."""

from __future__ import annotations

from typing import Any

from noisefx.passes.tuning import Tuning, scaled

FACTORS = (0.5, 0.75, 1.0, 1.5)


def _points(s: Any) -> list[dict[str, Any]]:
    steps = scaled(s.steps, FACTORS, lo=2.0, whole=True)
    return [{"steps": float(n), "resolution": r} for n in steps for r in ("half", "full")]


def _reference(s: Any) -> dict[str, Any]:
    return {"steps": float(2 * max(scaled(s.steps, FACTORS, lo=2.0, whole=True))),
            "resolution": "full"}


TUNING = Tuning("fire", _points, _reference,
                "steps (samples per unit diameter) and resolution (half / full)")
