"""The public noise API: :func:`functions` (what is registered) and :func:`sample` (values at
points, on the GPU or from the float64 twin).

:func:`sample` without a context uses the process's shared headless one
(:func:`noisefx.gl.shared.shared_context`, made once; it stays current afterwards) and one
cached :class:`~noisefx.noise.sampler.NoiseSampler` for it; a context of the caller's gets its
own cached sampler (kept in ``ctx.extra``, so it lives as long as the context), is made
current, and gets its bound framebuffer back after the evaluation.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

import moderngl
import numpy as np

from noisefx.gl.shared import shared_context
from noisefx.noise.export import check_function
from noisefx.noise.params import DEFAULT_HASH
from noisefx.noise.reference import evaluate
from noisefx.noise.registry import NoiseFunction, registry
from noisefx.noise.sampler import NoiseSampler

__all__ = ["NoiseInfo", "functions", "sample"]

_SAMPLER_KEY = "noisefx.noise.sample"      # ctx.extra[...] holds the context's sampler
_TYPES = {1: "float", 2: "vec2", 3: "vec3", 4: "vec4"}


@dataclass(frozen=True)
class NoiseInfo:
    """One registered noise function, as a user of :func:`sample` / :func:`glsl` sees it."""

    name: str                     #: registry name == GLSL entry point == twin name
    dim: int                      #: components of an input point (2, 3 or 4)
    out: int                      #: components of a value: 1, 3 (curl, 2D gradients) or 4
    call: str                     #: GLSL over ``p``: an expression, or statements setting ``r``
    params: tuple[str, ...]       #: parameters beyond seed and hash, sorted
    hashes: tuple[int, ...]       #: hash back-ends it supports
    doc: str                      #: one line: what it computes, its range

    @property
    def point_type(self) -> str:
        """The GLSL type of ``p``: ``vec2``, ``vec3`` or ``vec4``."""
        return _TYPES[self.dim]

    @property
    def result_type(self) -> str:
        """The GLSL type of a value (of ``call``, or of ``r``): ``float`` ... ``vec4``."""
        return _TYPES[self.out]


def _info(fn: NoiseFunction) -> NoiseInfo:
    return NoiseInfo(fn.name, fn.dim, fn.out, fn.call.strip(), tuple(sorted(fn.params)),
                     tuple(fn.hashes), fn.doc)


def functions() -> tuple[NoiseInfo, ...]:
    """Every registered noise function, by name."""
    return tuple(_info(fn) for fn in registry().values())


def sample(name: str, points: Any, *, hash: int = DEFAULT_HASH, seed: int = 0,
           device: Literal["gpu", "cpu"] = "gpu", ctx: moderngl.Context | None = None,
           **params: Any) -> np.ndarray:
    """``name`` at ``points`` (N, dim): float64, (N,) for one component, else (N, out).

    ``device="gpu"``: float32 on the GPU (``ctx``, or the shared headless context; see the
    module); ``"cpu"``: the float64 twin (:func:`noisefx.noise.reference.evaluate`), the same
    function to ~2e-5 at |x| <= 1000 (the library's GPU-vs-twin tolerance). ``params``: the
    function's own (:attr:`NoiseInfo.params`: ``time``, ``period``, ``weights``,
    ``lacunarity``, ``octaves``) and, on the GPU, ``origin`` (a float64 point near the points:
    the precision-safe far-origin path; the twin, float64 already, ignores it). Bad input is a
    one-line ``ValueError`` naming what is allowed.
    """
    fn = check_function(name)
    if device not in ("gpu", "cpu"):
        raise ValueError(f"device must be 'gpu' or 'cpu', got {device!r}")
    given = {**params, "hash": hash, "seed": seed}
    try:
        if device == "cpu":
            given.pop("origin", None)
            return evaluate(fn.name, points, **given)
        if ctx is None:
            return _sampler(shared_context().ctx).evaluate(fn.name, points, **given)
        ctx.__enter__()          # make it current (and leave it so)
        bound = ctx.fbo
        try:
            return _sampler(ctx).evaluate(fn.name, points, **given)
        finally:
            if bound is not None:
                bound.use()
    except TypeError as exc:      # parameter checks (noisefx.noise.params.normalize)
        raise ValueError(str(exc)) from None


def _sampler(ctx: moderngl.Context) -> NoiseSampler:
    """The cached sampler of ``ctx`` (made on first use, kept in ``ctx.extra``)."""
    extra = ctx.extra
    if extra is None:
        extra = ctx.extra = {}
    if not isinstance(extra, dict):
        raise ValueError("sample(ctx=...): ctx.extra holds something else than a dict; noisefx "
                         f"keeps its sampler there under {_SAMPLER_KEY!r}")
    sampler = extra.get(_SAMPLER_KEY)
    if sampler is None:
        sampler = extra[_SAMPLER_KEY] = NoiseSampler(ctx)
    return sampler
