"""The noise registry: one :class:`NoiseFunction` per GLSL entry point, with its float64 twin.

A name is the GLSL function, the registry key and the twin's name at once. Families contribute
``ENTRIES`` lists (``ref_simplex``, ``ref_fractal``, ``ref_curl``, ``ref_perlin`` and
``ref_flow``); :data:`REGISTRY` merges them on first access (lazily, so family modules can
import :class:`NoiseFunction` from here without an import cycle).

``call`` contract (see ``glsl/noise/sample.frag`` and :mod:`noisefx.noise.sampler`): a GLSL
expression over ``p`` (``vecN`` of ``dim``) of type float / vec2 / vec3 / vec4 matching ``out``;
or, if it contains ``;``, statements that assign the pre-declared result ``r`` of that type
(e.g. ``"simplex4_grad(p, r);"``).
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

PARAMS = frozenset({"time", "period", "weights", "lacunarity", "octaves"})

# Modules whose ENTRIES are merged (a new family of functions adds its module here).
FAMILIES: tuple[str, ...] = ("noisefx.noise.ref_simplex", "noisefx.noise.ref_fractal",
                             "noisefx.noise.ref_curl", "noisefx.noise.ref_perlin",
                             "noisefx.noise.ref_flow")


@dataclass(frozen=True)
class NoiseFunction:
    """One noise entry point: GLSL include + call, float64 twin, accepted parameters."""

    name: str                 # registry name == GLSL function == twin name
    dim: int                  # components of one input point (2, 3 or 4)
    out: int                  # components of the result: 1 value, 3 curl, 4 value+gradient
    include: str              # e.g. "lib/noise/simplex3d.glsl"
    call: str                 # GLSL expression over `p`, or statements assigning `r`
    twin: Callable[..., np.ndarray]   # twin(points (N, dim), seed=, hash=, **params)
    params: frozenset[str] = frozenset()   # accepted beyond seed/hash, a subset of PARAMS
    hashes: tuple[int, ...] = (1, 2, 3)    # back-ends supported
    doc: str = ""             # one line, for `noisefx noise --help` and the gallery
    lattice: str = "simplex"  # "simplex" (skewed) or "cube": which period vectors wrap it
    unsigned: bool = False    # output >= 0: an abs-sum (turbulence) of the lattice noise
    octave_shifts: bool = True   # a fractal sum whose octave i is shifted by params.octave_shifts
                                 # (the library's octave loop; False: a sum with its own shifts)

    def __post_init__(self) -> None:
        if self.dim not in (2, 3, 4) or self.out not in (1, 2, 3, 4):
            raise ValueError(f"{self.name}: dim must be 2..4 and out 1..4")
        if self.lattice not in ("simplex", "cube"):
            raise ValueError(f"{self.name}: lattice must be 'simplex' or 'cube'")
        unknown = set(self.params) - PARAMS
        if unknown:
            raise ValueError(f"{self.name}: unknown params {sorted(unknown)}")


def _load() -> dict[str, NoiseFunction]:
    merged: dict[str, NoiseFunction] = {}
    for module in FAMILIES:
        for entry in importlib.import_module(module).ENTRIES:
            if entry.name in merged:
                raise ValueError(f"noise function {entry.name!r} registered twice")
            merged[entry.name] = entry
    return dict(sorted(merged.items()))


_registry: dict[str, NoiseFunction] | None = None


def registry() -> dict[str, NoiseFunction]:
    """All registered functions by name (built once)."""
    global _registry
    if _registry is None:
        _registry = _load()
    return _registry


def get(name: str) -> NoiseFunction:
    """The entry for ``name``; ``KeyError`` listing the known names otherwise."""
    table = registry()
    try:
        return table[name]
    except KeyError:
        raise KeyError(f"unknown noise function {name!r}; known: {', '.join(table)}") from None


def __getattr__(attr: str) -> Any:   # REGISTRY is built on first access (PEP 562)
    if attr == "REGISTRY":
        return registry()
    raise AttributeError(f"module {__name__!r} has no attribute {attr!r}")
