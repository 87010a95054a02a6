"""Frames of a scene as numpy arrays, from anyone's script: :func:`render` and :class:`Renderer`.

The same host, the same fixed clock and the same output step as ``noisefx capture``, so
``render(scene, i)`` equals the PNG ``capture --frame i`` writes, pixel for pixel (a test
checks it). A :class:`Renderer` keeps its host (programs, targets, simulations) for many
frames; :func:`render` makes one, renders and releases it. Both run on the process's shared
headless context (:func:`noisefx.gl.shared.shared_context`) unless given a moderngl context;
every call makes that context current and leaves it so (see :mod:`noisefx.gl.shared` for why
nothing can restore the caller's).

Bad input raises ``ValueError`` with one line naming what is allowed: an unknown scene, a bad
``--set`` style override, a size out of range, a negative frame index.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from types import TracebackType
from typing import Any

import moderngl
import numpy as np

from noisefx.gl.shared import shared_context
from noisefx.scene.config import SceneConfig
from noisefx.scene.host import SceneHost
from noisefx.scene.loader import load_scene
from noisefx.scene.overrides import apply_sets, apply_values, with_overrides
from noisefx.schema.kinds import SceneError

__all__ = ["Renderer", "SceneLike", "Sets", "render"]

SceneLike = str | Path | SceneConfig
"""A bundled scene's name (``"sky"``), a path to a ``.toml`` file, or a loaded scene."""

Sets = Sequence[str] | Mapping[str, Any]
"""Overrides: ``"section.key=value"`` strings as ``--set`` takes them, or a mapping from the
dotted key to a value (``{"fire.steps": 64, "render.exposure": 1.5}``)."""


def scene_config(scene: SceneLike, size: tuple[int, int] | None = None,
                 sets: Sets = ()) -> SceneConfig:
    """``scene`` loaded, with ``sets`` applied, then ``size`` (width, height); each validated as
    the scene file is. Raises ``ValueError`` (one line) for anything it cannot use."""
    try:
        config = scene if isinstance(scene, SceneConfig) else load_scene(scene)
        if isinstance(sets, Mapping):
            config = apply_values(config, [(str(k).split("."), v) for k, v in sets.items()],
                                  "sets")
        else:
            config = apply_sets(config, [str(s) for s in sets], "sets")
        if size is not None:
            w, h = _size(size)
            config = with_overrides(config, size=(w, h))
    except SceneError as exc:
        raise ValueError(str(exc)) from None
    return config


def _size(size: Any) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in size)
    except (TypeError, ValueError):
        raise ValueError(f"size must be (width, height) in pixels, got {size!r}") from None
    return w, h


def _index(i: Any) -> int:
    if isinstance(i, bool) or not isinstance(i, int | np.integer) or i < 0:
        raise ValueError(f"a frame index is an int >= 0, got {i!r}")
    return int(i)


class Renderer:
    """A scene kept ready for many frames: ``with Renderer("fire_campfire") as r: r.frame(45)``.

    ``scene``: a bundled name, a ``.toml`` path or a :class:`~noisefx.scene.config.SceneConfig`;
    ``size``: (width, height), default the scene's ``render.size``; ``sets``: overrides,
    ``"section.key=value"`` strings as ``--set`` takes them or a mapping from the dotted key
    to a value (``{"fire.steps": 64}``), validated as the scene file is; ``backend``:
    ``"auto"`` (EGL, then OSMesa; ``NOISEFX_BACKEND`` decides), ``"egl"`` or ``"osmesa"``;
    ``ctx``: render in this moderngl context instead (GL >= 4.0
    core; the renderer does not release it). Frame ``i`` is the scene at ``t = i / fps``,
    whatever was rendered before it. :meth:`close` (or leaving the ``with`` block) releases
    every GL object the scene made.
    """

    def __init__(self, scene: SceneLike, *, size: tuple[int, int] | None = None,
                 sets: Sets = (), backend: str = "auto",
                 ctx: moderngl.Context | None = None) -> None:
        self.config = scene_config(scene, size, sets)
        if ctx is None:
            gl = shared_context(backend)
            ctx, self.renderer = gl.ctx, gl.renderer
        else:
            self.renderer = str(ctx.info["GL_RENDERER"])
        self.ctx = ctx
        ctx.__enter__()               # current (and left so: see the module docstring)
        self._host: SceneHost | None = SceneHost(ctx, self.config)

    @property
    def size(self) -> tuple[int, int]:
        """(width, height) of every frame, in pixels."""
        return self.config.render.size

    @property
    def fps(self) -> float:
        """Frames per second of the scene's clock: frame ``i`` is at ``t = i / fps``."""
        return float(self.config.render.fps)

    def _draw(self, index: Any) -> SceneHost:
        """The host after rendering frame ``index`` in the renderer's context, made current."""
        if self._host is None:
            raise ValueError("this Renderer is closed")
        self.ctx.__enter__()
        self._host.frame(_index(index))
        return self._host

    def frame(self, index: int) -> np.ndarray:
        """Frame ``index`` as (height, width, 3) uint8 sRGB, top row first."""
        return self._draw(index).read_rgb()

    def frames(self, start: int, stop: int) -> np.ndarray:
        """Frames ``start`` .. ``stop - 1`` as (N, height, width, 3) uint8."""
        first, last = _index(start), _index(stop)
        if last <= first:
            raise ValueError(f"frames({start}, {stop}): stop must be greater than start")
        return self.stack(range(first, last))

    def stack(self, indices: Iterable[int]) -> np.ndarray:
        """The frames of ``indices`` (any order) as (N, height, width, 3) uint8."""
        w, h = self.size
        images = [self.frame(i) for i in indices]
        if not images:
            return np.empty((0, h, w, 3), dtype=np.uint8)
        return np.stack(images)

    def hdr(self, index: int) -> np.ndarray:
        """Frame ``index`` before exposure, tone map and sRGB: (height, width, 3) float32 linear
        light, top row first (the RGBA16F target's values, exactly; at the render size,
        ``render.scale`` x the size)."""
        hdr = self._draw(index).targets.read_hdr()
        return np.ascontiguousarray(hdr[::-1, :, :3].astype(np.float32))

    def close(self) -> None:
        """Release the scene's GL objects (idempotent); the context stays."""
        if self._host is not None:
            self.ctx.__enter__()
            self._host.release()
            self._host = None

    def __enter__(self) -> Renderer:
        return self

    def __exit__(self, kind: type[BaseException] | None, value: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()


def render(scene: SceneLike, frames: int | Iterable[int] = 0, *,
           size: tuple[int, int] | None = None, sets: Sets = (),
           backend: str = "auto") -> np.ndarray:
    """Render ``scene`` headless and return the pixels.

    ``frames``: one index → (height, width, 3) uint8; a range or other iterable of indices →
    (N, height, width, 3). Equal to ``noisefx capture SCENE --frame i`` pixel for pixel.
    ``scene``, ``size``, ``sets``, ``backend`` as :class:`Renderer`.
    """
    with Renderer(scene, size=size, sets=sets, backend=backend) as r:
        if isinstance(frames, int | np.integer) and not isinstance(frames, bool):
            return r.frame(int(frames))
        if isinstance(frames, bool | float | str):
            raise ValueError(f"frames is an int or an iterable of ints, got {frames!r}")
        return r.stack(frames)
