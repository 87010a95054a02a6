"""The scene host: builds exactly the passes a scene asks for and renders frames offscreen.

``SceneHost(ctx, config)`` -> one pass per present section (in the registry's order) -> each
``frame(i)`` sets the fixed clock (``t = i / fps``), computes the camera with pyrr and renders all
passes into the offscreen target. ``built()`` lists every GL object the scene allocated.
"""

from __future__ import annotations

import moderngl
import numpy as np
from pyrr import matrix44

from app.gl.resources import Built, Resources
from app.gl.targets import OffscreenTarget
from app.passes.base import FrameInputs, Pass
from app.passes.registry import ORDER, PASSES
from app.scene.camera import CameraState
from app.scene.clock import FixedClock
from app.scene.config import SceneConfig


class SceneHost:
    """Owns the passes and the render target of one scene on one context."""

    def __init__(self, ctx: moderngl.Context, config: SceneConfig,
                 size: tuple[int, int] | None = None) -> None:
        self.ctx, self.config = ctx, config
        self.clock = FixedClock(config.render.fps)
        self.res = Resources(ctx)
        sections = config.pass_sections()
        self.passes: list[Pass] = [PASSES[name](self.res, sections[name])
                                   for name in ORDER if name in sections]
        self.size = tuple(size or config.render.size)
        self.target = OffscreenTarget(self.res, self.size)

    def camera_at(self, t: float) -> CameraState:
        cam = self.config.camera
        position, target, up, fov = cam.at(t)
        return CameraState(tuple(position), tuple(target), tuple(up), fov, cam.near, cam.far)

    def frame(self, index: int, camera: CameraState | None = None) -> None:
        """Render frame ``index`` (at ``t = index / fps``) into :attr:`target`."""
        self.render(index, self.clock.time(index), camera)

    def render(self, index: int, t: float, camera: CameraState | None = None) -> None:
        """Render scene time ``t`` into :attr:`target` (``camera`` overrides the scene's)."""
        state = camera or self.camera_at(t)
        aspect = self.size[0] / self.size[1]
        view, proj = state.view(), state.projection(aspect)
        view_proj = matrix44.multiply(view, proj)
        light = self.config.light
        inputs = FrameInputs(
            index=index, time=t, size=self.size, camera=state, view=view, projection=proj,
            view_projection=view_proj,
            inverse_view_projection=matrix44.inverse(view_proj).astype(np.float32),
            light_direction=tuple(light.direction), light_color=tuple(light.color),
            light_intensity=light.intensity, ambient=light.ambient)
        self.target.use()
        self.ctx.depth_mask = True
        self.ctx.clear(*self.config.render.background, 1.0, depth=1.0)
        for p in self.passes:
            p.render(inputs)

    def read_rgb(self) -> np.ndarray:
        """The last frame as (height, width, 3) uint8, top row first."""
        return self.target.read_rgb()

    def resize(self, size: tuple[int, int]) -> None:
        """Re-create the target at a new size (the window's framebuffer changed)."""
        size = (int(size[0]), int(size[1]))
        if size == self.size or min(size) <= 0:
            return
        self.res.release_prefix("target/")
        self.size = size
        self.target = OffscreenTarget(self.res, size)

    def built(self) -> list[Built]:
        """Every GL object this scene allocated: programs, buffers, textures, framebuffers."""
        return self.res.built()

    def pass_names(self) -> list[str]:
        return [p.name for p in self.passes]

    def release(self) -> None:
        self.res.release()

