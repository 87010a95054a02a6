"""The panel in the window: its ImGui session, glfw input feeding and visibility (Tab).

:func:`open_overlay` returns None (and says :data:`~noisefx.demo.imgui_import.PANEL_HINT`
once) when imgui_bundle is not installed, so the demo runs exactly as without a panel. The
overlay draws onto the window's framebuffer after the scene was presented (the 8-bit image,
after tone mapping); the host's own image, which F12 writes, never sees it.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from types import ModuleType

import moderngl

from noisefx.demo.imgui_import import PANEL_HINT, load_imgui
from noisefx.demo.imgui_input import GlfwInput
from noisefx.demo.imgui_session import ImGuiSession
from noisefx.demo.panel import Change, FrameInfo, Panel
from noisefx.scene.config import SceneConfig

MAX_DT = 0.25          # ImGui's delta time after a pause (the panel hidden, a slow rebuild)


class PanelOverlay:
    """The panel over the window (``glfw``: the glfw module the window uses)."""

    def __init__(self, ctx: moderngl.Context, imgui: ModuleType, glfw: ModuleType,
                 scenes: Sequence[str], load: Callable[[str], SceneConfig]) -> None:
        self.ctx = ctx
        self.session = ImGuiSession(ctx, imgui)
        self.input = GlfwInput(self.session, glfw)
        self.panel = Panel(imgui, scenes, load)
        self.visible = True

    def toggle(self, cursor: tuple[float, float] | None = None) -> None:
        """Hide, or show again: ImGui then gets the cursor and every button and modifier up
        (the viewer feeds no events while the panel is hidden, so none pile up)."""
        self.visible = not self.visible
        if self.visible:
            self.input.reset(cursor)

    @property
    def wants_mouse(self) -> bool:
        """The visible panel is under the cursor or being dragged: the camera ignores it."""
        return self.visible and self.session.wants_mouse

    @property
    def wants_keyboard(self) -> bool:
        """A panel widget is being typed into or dragged: the camera and hotkeys ignore keys."""
        return self.visible and self.session.wants_keyboard

    @property
    def wants_text(self) -> bool:
        return self.visible and self.session.wants_text

    def draw(self, config: SceneConfig, info: FrameInfo, window_size: tuple[int, int],
             framebuffer_size: tuple[int, int], dt: float) -> Change | None:
        """Draw the panel onto the window's framebuffer (when visible); the user's change."""
        if not self.visible or min(window_size) <= 0:
            return None
        scale = (framebuffer_size[0] / window_size[0], framebuffer_size[1] / window_size[1])
        self.ctx.screen.use()           # present() leaves the host's output bound
        self.session.begin_frame(window_size, min(dt, MAX_DT), scale)
        change = self.panel.draw(config, info)
        self.session.end_frame()
        return change

    def close(self) -> None:
        self.session.close()


def open_overlay(ctx: moderngl.Context, glfw: ModuleType, scenes: Sequence[str],
                 load: Callable[[str], SceneConfig], say: Callable[[str], None]
                 ) -> PanelOverlay | None:
    """The panel overlay, or None (after one hint line) without the demo extra."""
    imgui = load_imgui()
    if imgui is None:
        say(PANEL_HINT)
        return None
    return PanelOverlay(ctx, imgui, glfw, scenes, load)
