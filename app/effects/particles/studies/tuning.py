"""The particles' knobs for the frame-budget tuner: the pool size (``count``: a quarter,
half or all of the scene's, at the same emission rates, so lives shorten with it) and the
integrator (the scene's or Euler). The reference: the scene's count with RK4."""

from __future__ import annotations

from typing import Any

from noisefx.passes.tuning import Tuning, scaled

FACTORS = (0.25, 0.5, 1.0)


def _points(s: Any) -> list[dict[str, Any]]:
    integrators = dict.fromkeys((s.integrator, "euler"))
    return [{"count": n, "integrator": i} for n in scaled(s.count, FACTORS, lo=1, whole=True)
            for i in integrators]


def _reference(s: Any) -> dict[str, Any]:
    return {"count": s.count, "integrator": "rk4"}


TUNING = Tuning("particles", _points, _reference,
                "count (the pool; the same rates) and integrator")
