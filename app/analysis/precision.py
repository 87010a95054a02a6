"""Error of the naive and the far-origin GPU paths against float64, from |x| = 1e2 to 1e9.

For each magnitude a cluster of points is drawn around a random centre of that size (a camera
far from the world origin looks at nearby points). The float64 reference is the twin at the
point reduced by true lattice periods (:func:`noisefx.noise.origin.wrap`, exact: the twins clamp
|x| to 2^28 like the GPU, and a period shift does not change the value - tested); fractal sums
use the fractal twin's octave sum with float64, period-reduced octave coordinates (the
default twin rounds each octave's coordinate to float32, as the GPU's naive path does).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from noisefx.noise import reference
from noisefx.noise.origin import function_periods, wrap
from noisefx.noise.params import DEFAULT_HASH, normalize
from noisefx.noise.ref_fractal import octave_sum
from noisefx.noise.registry import get

MAGNITUDES = (1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9)
DEFAULT_FUNCTIONS = ("simplex3", "simplex4", "perlin3_improved", "flow2", "curl3", "fbm3",
                     "turbulence4")
SPREAD = 4.0   # half-width of each cluster, lattice units
POINTS = 20000  # points per cluster


@dataclass(frozen=True)
class PrecisionRow:
    name: str
    hash: int
    magnitude: float
    naive: float    # max |GPU - float64| with the raw float32 points
    safe: float     # the same through the far-origin path


def supported(name: str) -> bool:
    """Whether :func:`float64_reference` knows ``name``: every single noise, and the octave sums
    of simplex noise (the period-reduced octave sum is built on the simplex twins; an octave sum
    of flow noise, ``flow_turbulence3``, would need its own)."""
    fn = get(name)
    return "octaves" not in fn.params or fn.lattice == "simplex"


def float64_reference(name: str, points: np.ndarray, **params: Any) -> np.ndarray:
    """The function at float64 ``points`` of any size (see the module docstring)."""
    fn = get(name)
    if not supported(name):
        raise ValueError(f"{name}: the precision reference has no float64 octave sum for it")
    h = int(params.get("hash", DEFAULT_HASH))   # pcg (the default) has no period: refused below
    if "octaves" in fn.params:
        gradient = fn.out > 1          # fbm2_grad, turbulence2_grad: (sum, gradient)
        base = get(f"simplex{fn.dim}_grad" if gradient else f"simplex{fn.dim}")
        p = normalize(fn, params)
        periods = function_periods(base, h)
        return octave_sum(points, base.twin, seed=p.seed, hash=h, weights=p.weights,
                          lacunarity=p.lacunarity, octaves=p.octaves,
                          absolute=fn.name.startswith("turbulence"), gradient=gradient,
                          octave_point=lambda q, f: wrap(q * f, periods))
    return reference.evaluate(name, wrap(points, function_periods(fn, h)), **params)


def cluster(dim: int, magnitude: float, n: int, rng: np.random.Generator
            ) -> tuple[np.ndarray, np.ndarray]:
    """(centre, points): a centre with coordinates of about ``magnitude``, points around it."""
    centre = rng.choice([-1.0, 1.0], dim) * magnitude * rng.uniform(0.5, 1.0, dim)
    return centre, centre + rng.uniform(-SPREAD, SPREAD, (n, dim))


def measure(sampler: Any, names: Sequence[str] = DEFAULT_FUNCTIONS, hashes: Sequence[int] = (1,),
            magnitudes: Sequence[float] = MAGNITUDES, n: int = POINTS, seed: int = 2026
            ) -> list[PrecisionRow]:
    """Max abs error of both GPU paths per function, back-end and magnitude."""
    rng = np.random.default_rng(seed)
    rows = []
    for name in names:
        fn = get(name)
        params: dict[str, Any] = {"time": 1000.25} if "time" in fn.params else {}
        for h in hashes:
            for magnitude in magnitudes:
                centre, points = cluster(fn.dim, magnitude, n, rng)
                ref = float64_reference(name, points, hash=h, **params)
                naive = sampler.evaluate(name, points, hash=h, **params)
                safe = sampler.evaluate(name, points, hash=h, origin=centre, **params)
                rows.append(PrecisionRow(name, h, magnitude, float(np.max(np.abs(naive - ref))),
                                         float(np.max(np.abs(safe - ref)))))
    return rows


def table(rows: Sequence[PrecisionRow]) -> str:
    """Markdown: one line per function/back-end, 'naive / safe' per magnitude."""
    mags = sorted({r.magnitude for r in rows})
    head = "| function | hash | " + " | ".join(f"{m:.0e}" for m in mags) + " |"
    lines = [head, "|---|---|" + "---|" * len(mags)]
    keys = list(dict.fromkeys((r.name, r.hash) for r in rows))
    for name, h in keys:
        cells = {r.magnitude: r for r in rows if (r.name, r.hash) == (name, h)}
        text = " | ".join(f"{cells[m].naive:.1e} / {cells[m].safe:.1e}" for m in mags)
        lines.append(f"| {name} | {h} | {text} |")
    return "\n".join(lines)
