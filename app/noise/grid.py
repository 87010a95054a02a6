"""Noise over a regular grid, with the points made on the GPU from the pixel position.

This is how effects and noise images sample noise: pixel (i, j) of a W x H pass evaluates the
point ``start + (i * step_x, j * step_y, 0, 0)`` (further coordinates fixed by ``start``), so no
point texture is read. :func:`grid_points` gives the same points in float64 (as the GPU forms
them in float32) for the twin and for CPU peers in benchmarks.
"""

from __future__ import annotations

import statistics
from collections.abc import Sequence
from typing import Any

import moderngl
import numpy as np

from app.gl.timing import time_gpu
from app.noise.registry import NoiseFunction, get
from app.noise.sampler import NoiseSampler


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
    """Evaluates registry functions over pixel grids through a :class:`NoiseSampler`."""

    def __init__(self, sampler: NoiseSampler) -> None:
        self.sampler = sampler
        self.ctx: moderngl.Context = sampler.ctx
        self._target: tuple[tuple[int, int, int], Any, Any] | None = None

    def _fbo(self, size: tuple[int, int], components: int) -> Any:
        # scalar functions write R32F: a quarter of the memory traffic of RGBA32F
        key = (size[0], size[1], components)
        if self._target is None or self._target[0] != key:
            old = self._target
            tex = self.ctx.texture(size, components, dtype="f4")
            self._target = (key, tex, self.ctx.framebuffer(color_attachments=[tex]))
            self.sampler._note("texture", f"noise_grid:{size[0]}x{size[1]}x{components}", tex)
            if old is not None:
                self.ctx.detect_framebuffer(0).use()
                old[2].release()
                old[1].release()
        return self._target[2]

    def _setup(self, name: str | NoiseFunction, size: tuple[int, int], start: Sequence[float],
               step: tuple[float, float], params: dict[str, Any]) -> tuple[Any, Any, Any]:
        if min(size) < 1:
            raise ValueError(f"grid size must be positive, got {size}")
        dim = (name if isinstance(name, NoiseFunction) else get(name)).dim
        first = np.zeros((1, dim))
        first[0, : min(dim, len(start))] = np.asarray(start, dtype=np.float64)[:dim]
        fn, p, first, safe = self.sampler._prepare(name, first, params, grid=True)
        prog, vao = self.sampler._bind(fn, p, safe, grid=True)
        q = np.zeros(4)
        q[: fn.dim] = first[0]
        prog["u_grid_start"].value = tuple(float(v) for v in q)
        prog["u_grid_step"].value = (float(step[0]), float(step[1]))
        fbo = self._fbo((int(size[0]), int(size[1])), 1 if fn.out == 1 else 4)
        fbo.use()
        fbo.viewport = (0, 0, *size)
        return fn, vao, fbo

    def evaluate(self, name: str | NoiseFunction, size: tuple[int, int],
                 start: Sequence[float], step: tuple[float, float], **params: Any) -> np.ndarray:
        """(H, W) or (H, W, out) float64; row 0 is j = 0 (y = start[1]). Params as the sampler's
        ``evaluate`` (``origin`` = far-origin path, ``start`` then absolute)."""
        fn, vao, fbo = self._setup(name, size, start, step, dict(params))
        vao.render(moderngl.TRIANGLES, vertices=3)
        comps = 1 if fn.out == 1 else 4
        raw = fbo.read(viewport=(0, 0, *size), components=comps, dtype="f4")
        values = np.frombuffer(raw, dtype=np.float32).reshape(size[1], size[0], comps)
        out = values[..., : fn.out].astype(np.float64)
        return out[..., 0] if fn.out == 1 else out

    def time(self, name: str | NoiseFunction, size: tuple[int, int], start: Sequence[float],
             step: tuple[float, float], repeats: int = 5, **params: Any) -> dict[str, float]:
        """Median seconds of the pass alone (wall clock around ``ctx.finish()``)."""
        _, vao, _ = self._setup(name, size, start, step, dict(params))
        seconds = statistics.median(time_gpu(
            self.ctx, lambda: vao.render(moderngl.TRIANGLES, vertices=3), repeats, warmup=1))
        n = size[0] * size[1]
        return {"seconds": seconds, "samples": float(n), "samples_per_s": n / seconds}

    def release(self) -> None:
        if self._target is not None:
            self.ctx.detect_framebuffer(0).use()
            self._target[2].release()
            self._target[1].release()
            self._target = None
