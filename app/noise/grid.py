"""Noise over a regular grid, with the points made on the GPU from the pixel position.

This is how noise images (and bulk bakes) sample noise: column i, row j of a W x H grid is the
point ``start + (i * step_x, j * step_y, 0, 0)`` (further coordinates fixed by ``start``), made
in the shader, so no point texture is read. Scalar functions evaluate 4 columns per texel of a
``ceil(W / 4)`` x H RGBA32F target (see :func:`noisefx.noise.sampler.points_per_texel`).
:func:`grid_points` gives the same points in float64 (as the GPU forms them in float32) for the
twin and for CPU peers in benchmarks.
"""

from __future__ import annotations

import statistics
from collections.abc import Sequence
from typing import Any

import moderngl
import numpy as np

from noisefx.gl.timing import WARMUP_S, time_gpu
from noisefx.noise.registry import NoiseFunction, get
from noisefx.noise.sampler import NoiseSampler, points_per_texel


def grid_points(dim: int, size: tuple[int, int], start: Sequence[float],
                step: tuple[float, float]) -> np.ndarray:
    """(H*W, dim) float64 points, row j = 0 first; x, y rounded like the GPU's float32 math."""
    width, height = size
    s = np.zeros(4, dtype=np.float32)
    s[: len(start)] = np.asarray(start, dtype=np.float32)
    i = np.arange(width, dtype=np.float32) * np.float32(step[0]) + s[0]
    j = np.arange(height, dtype=np.float32) * np.float32(step[1]) + s[1]
    gx, gy = np.meshgrid(i, j)
    cols = [gx.ravel(), gy.ravel(), np.full(gx.size, s[2]), np.full(gx.size, s[3])]
    return np.stack(cols[:dim], axis=1).astype(np.float64)


class GridSampler:
    """Evaluates registry functions over pixel grids through a :class:`NoiseSampler`: its
    programs, its :class:`noisefx.noise.bindings.NoiseBindings` (:meth:`NoiseSampler.prepare`) and
    its accounting (:meth:`NoiseSampler.record`)."""

    def __init__(self, sampler: NoiseSampler) -> None:
        self.sampler = sampler
        self.ctx: moderngl.Context = sampler.ctx
        self._target: tuple[tuple[int, int], Any, Any] | None = None

    def _fbo(self, size: tuple[int, int]) -> Any:
        # one RGBA32F target: 4 values of a scalar function or 1-4 components of one point
        if self._target is None or self._target[0] != size:
            old = self._target
            tex = self.ctx.texture(size, 4, dtype="f4")
            self._target = (size, tex, self.ctx.framebuffer(color_attachments=[tex]))
            self.sampler.record("texture", f"noise_grid:{size[0]}x{size[1]}x4", tex)
            if old is not None:
                self.ctx.detect_framebuffer(0).use()
                old[2].release()
                old[1].release()
        return self._target[2]

    def _setup(self, name: str | NoiseFunction, size: tuple[int, int], start: Sequence[float],
               step: tuple[float, float], params: dict[str, Any]
               ) -> tuple[NoiseFunction, Any, Any, tuple[int, int]]:
        if min(size) < 1:
            raise ValueError(f"grid size must be positive, got {size}")
        dim = (name if isinstance(name, NoiseFunction) else get(name)).dim
        first = np.zeros((1, dim))
        first[0, : min(dim, len(start))] = np.asarray(start, dtype=np.float64)[:dim]
        prep = self.sampler.prepare(name, first, params, grid=True)
        fn, prog = prep.fn, prep.program
        q = np.zeros(4)
        q[: fn.dim] = prep.points[0]
        prog["u_grid_start"].value = tuple(float(v) for v in q)
        prog["u_grid_step"].value = (float(step[0]), float(step[1]))
        texels = (-(-int(size[0]) // points_per_texel(fn.out)), int(size[1]))
        fbo = self._fbo(texels)
        fbo.use()
        fbo.viewport = (0, 0, *texels)
        return fn, prep.vao, fbo, texels

    def evaluate(self, name: str | NoiseFunction, size: tuple[int, int],
                 start: Sequence[float], step: tuple[float, float], **params: Any) -> np.ndarray:
        """(H, W) or (H, W, out) float64; row 0 is j = 0 (y = start[1]). Params as the sampler's
        ``evaluate`` (``origin`` = far-origin path, ``start`` then absolute)."""
        fn, vao, fbo, texels = self._setup(name, size, start, step, params)
        vao.render(moderngl.TRIANGLES, vertices=3)
        raw = fbo.read(viewport=(0, 0, *texels), components=4, dtype="f4")
        per = points_per_texel(fn.out)
        values = np.frombuffer(raw, dtype=np.float32).reshape(size[1], texels[0] * per, 4 // per)
        out = values[:, : size[0], : fn.out].astype(np.float64)
        return out[..., 0] if fn.out == 1 else out

    def time(self, name: str | NoiseFunction, size: tuple[int, int], start: Sequence[float],
             step: tuple[float, float], repeats: int = 5, **params: Any) -> dict[str, float]:
        """Median seconds of the pass alone (wall clock around ``ctx.finish()``)."""
        _, vao, _, _ = self._setup(name, size, start, step, params)
        seconds = statistics.median(time_gpu(
            self.ctx, lambda: vao.render(moderngl.TRIANGLES, vertices=3), repeats, warmup=1,
            warmup_s=WARMUP_S))
        n = size[0] * size[1]
        return {"seconds": seconds, "samples": float(n), "samples_per_s": n / seconds}

    def release(self) -> None:
        """Release the grid target (the sampler's objects stay with the sampler)."""
        if self._target is not None:
            self.ctx.detect_framebuffer(0).use()
            self._target[2].release()
            self._target[1].release()
            self._target = None
