"""One Dear ImGui context with our renderer, fed by hand: no platform backend needed.

:class:`ImGuiSession` owns an ImGui context (no ``imgui.ini`` written) and an
:class:`~noisefx.demo.imgui_renderer.ImGuiRenderer`. A frame is :meth:`ImGuiSession.begin_frame`
(display size, framebuffer scale, delta time), the widget calls, then
:meth:`ImGuiSession.end_frame`, which renders into the framebuffer bound at that moment.
Input is whatever the caller feeds (:meth:`mouse_pos`, :meth:`mouse_button`, ...): the window
forwards glfw's callbacks (:mod:`noisefx.demo.imgui_input`), tests feed events directly, and a
headless frame needs none at all.
"""

from __future__ import annotations

from types import ModuleType
from typing import Any

import moderngl

from noisefx.demo.imgui_renderer import ImGuiRenderer

_NO_MOUSE = -3.4028234663852886e38     # ImGui's "mouse unavailable" (-FLT_MAX)


class ImGuiSession:
    """An ImGui context and its renderer on ``ctx`` (``imgui``: the imgui_bundle module)."""

    def __init__(self, ctx: moderngl.Context, imgui: ModuleType, **renderer: Any) -> None:
        self.imgui = imgui
        self.context = imgui.create_context()
        imgui.set_current_context(self.context)
        io = imgui.get_io()
        io.set_ini_filename(None)               # no imgui.ini beside the user's files
        # no keyboard navigation: with it a focused panel would take every key (WASD included)
        self.renderer = ImGuiRenderer(ctx, imgui, **renderer)
        self._in_frame = False

    @property
    def io(self) -> Any:
        return self.imgui.get_io()

    def begin_frame(self, display_size: tuple[float, float], delta_time: float,
                    framebuffer_scale: tuple[float, float] = (1.0, 1.0)) -> None:
        """Start an ImGui frame for a display of ``display_size`` (ImGui's units: the
        window's size in screen coordinates), ``delta_time`` seconds after the last one."""
        self.imgui.set_current_context(self.context)
        io = self.io
        io.display_size = (float(display_size[0]), float(display_size[1]))
        io.display_framebuffer_scale = (float(framebuffer_scale[0]),
                                        float(framebuffer_scale[1]))
        io.delta_time = max(float(delta_time), 1e-6)
        self.imgui.new_frame()
        self._in_frame = True

    def end_frame(self, draw: bool = True) -> None:
        """Finish the frame; with ``draw``, render it into the bound framebuffer."""
        self.imgui.set_current_context(self.context)
        self.imgui.render()
        self._in_frame = False
        data = self.imgui.get_draw_data()
        if draw:
            self.renderer.render(data)
        else:
            self.renderer.update_textures(data.textures)

    # -- input ----------------------------------------------------------------------------------

    def mouse_pos(self, x: float | None, y: float | None) -> None:
        """The cursor in display coordinates (None: outside the window)."""
        self.imgui.set_current_context(self.context)
        if x is None or y is None:
            self.io.add_mouse_pos_event(_NO_MOUSE, _NO_MOUSE)
        else:
            self.io.add_mouse_pos_event(float(x), float(y))

    def mouse_button(self, button: int, down: bool) -> None:
        """Button 0 left, 1 right, 2 middle."""
        self.imgui.set_current_context(self.context)
        self.io.add_mouse_button_event(int(button), bool(down))

    def mouse_wheel(self, dx: float, dy: float) -> None:
        self.imgui.set_current_context(self.context)
        self.io.add_mouse_wheel_event(float(dx), float(dy))

    def key(self, key: Any, down: bool) -> None:
        """An ``imgui.Key`` (modifiers included: ``Key.mod_ctrl`` ...)."""
        self.imgui.set_current_context(self.context)
        self.io.add_key_event(key, bool(down))

    def character(self, codepoint: int) -> None:
        self.imgui.set_current_context(self.context)
        self.io.add_input_character(int(codepoint))

    def focus(self, focused: bool) -> None:
        self.imgui.set_current_context(self.context)
        self.io.add_focus_event(bool(focused))

    @property
    def wants_mouse(self) -> bool:
        """ImGui uses the mouse (over a window, dragging a widget): the camera must not."""
        return bool(self.io.want_capture_mouse)

    @property
    def wants_keyboard(self) -> bool:
        """ImGui uses the keyboard (a widget is active or being typed into)."""
        return bool(self.io.want_capture_keyboard)

    @property
    def wants_text(self) -> bool:
        return bool(self.io.want_text_input)

    # -- shutdown -------------------------------------------------------------------------------

    def close(self) -> None:
        """Destroy the renderer's textures and GL objects, then the ImGui context."""
        if self.context is None:
            return
        self.imgui.set_current_context(self.context)
        if self._in_frame:
            self.imgui.end_frame()
        self.renderer.shutdown()
        self.imgui.destroy_context(self.context)
        self.context = None
