"""A real build context outside any scene, for a pass's parts run on their own (benchmarks,
sweeps and tests of a simulation or a solver): its own resources, texture units and noise
bindings on the given context, the standard depth convention, no shared targets, and the
services the caller hands in (no solids, no point lights by default).

Release it with ``build.res.release()``, or use :func:`standalone`, which does.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

import moderngl

from noisefx.gl.depth import STANDARD
from noisefx.gl.resources import Resources
from noisefx.gl.slots import Slots
from noisefx.noise.bindings import NoiseBindings
from noisefx.passes.api import BuildContext, Services


def standalone_build(ctx: moderngl.Context, name: str, seed: int = 0,
                     services: Services | None = None) -> BuildContext:
    """A :class:`~noisefx.passes.api.BuildContext` for pass ``name`` on ``ctx`` alone (see the
    module docstring); everything it allocates is recorded in ``build.res``."""
    res = Resources(ctx)
    slots = Slots.for_context(ctx)
    noise = NoiseBindings(ctx, slots, on_build=res.record)
    return BuildContext(name, res, int(seed), noise, slots, None, STANDARD,
                        services=services or Services())


@contextmanager
def standalone(ctx: moderngl.Context, name: str, seed: int = 0,
               services: Services | None = None) -> Iterator[BuildContext]:
    """:func:`standalone_build`, released after the block."""
    build = standalone_build(ctx, name, seed, services)
    try:
        yield build
    finally:
        build.res.release()
