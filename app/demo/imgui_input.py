"""glfw's window events -> ImGui input events (our own feeding; no imgui_bundle glfw backend).

:class:`GlfwInput` translates glfw callbacks' arguments into
:class:`~noisefx.demo.imgui_session.ImGuiSession` events: the cursor (window coordinates, as
ImGui's display size is the window size), buttons, the wheel, typed characters, focus, and the
keys ImGui's widgets use (editing, navigation in text fields, Ctrl+A/C/V/X/Z/Y, digits and
letters) with the modifiers. The viewer calls it from its own callbacks, so both the panel and
the camera see the events and the viewer decides who acts on them.
"""

from __future__ import annotations

from types import ModuleType
from typing import Any

from noisefx.demo.imgui_session import ImGuiSession

_NAMED = {  # glfw constant name -> imgui.Key name
    "KEY_TAB": "tab", "KEY_LEFT": "left_arrow", "KEY_RIGHT": "right_arrow",
    "KEY_UP": "up_arrow", "KEY_DOWN": "down_arrow", "KEY_PAGE_UP": "page_up",
    "KEY_PAGE_DOWN": "page_down", "KEY_HOME": "home", "KEY_END": "end", "KEY_INSERT": "insert",
    "KEY_DELETE": "delete", "KEY_BACKSPACE": "backspace", "KEY_SPACE": "space",
    "KEY_ENTER": "enter", "KEY_ESCAPE": "escape", "KEY_KP_ENTER": "keypad_enter",
    "KEY_LEFT_CONTROL": "left_ctrl", "KEY_RIGHT_CONTROL": "right_ctrl",
    "KEY_LEFT_SHIFT": "left_shift", "KEY_RIGHT_SHIFT": "right_shift",
    "KEY_LEFT_ALT": "left_alt", "KEY_RIGHT_ALT": "right_alt",
    "KEY_LEFT_SUPER": "left_super", "KEY_RIGHT_SUPER": "right_super",
    "KEY_MINUS": "minus", "KEY_PERIOD": "period", "KEY_COMMA": "comma",
}


def key_map(glfw: ModuleType, imgui: ModuleType) -> dict[int, Any]:
    """glfw key code -> imgui.Key for the keys the panel's widgets use."""
    out = {getattr(glfw, g): getattr(imgui.Key, k) for g, k in _NAMED.items()
           if hasattr(glfw, g) and hasattr(imgui.Key, k)}
    for c in "ABCDEFGHIJKLMNOPQRSTUVWXYZ":
        out[getattr(glfw, f"KEY_{c}")] = getattr(imgui.Key, c.lower())
    for d in "0123456789":
        out[getattr(glfw, f"KEY_{d}")] = getattr(imgui.Key, f"_{d}")
    return out


class GlfwInput:
    """Feeds ``session`` from glfw callback arguments (``glfw``: the glfw module)."""

    def __init__(self, session: ImGuiSession, glfw: ModuleType) -> None:
        self.session, self.glfw = session, glfw
        self.keys = key_map(glfw, session.imgui)
        key = session.imgui.Key
        self._mods = ((glfw.MOD_CONTROL, key.mod_ctrl), (glfw.MOD_SHIFT, key.mod_shift),
                      (glfw.MOD_ALT, key.mod_alt), (glfw.MOD_SUPER, key.mod_super))
        # a modifier key's own event: X11 reports the modifier bits from before it
        self._mod_keys = {}
        for bit, names in ((glfw.MOD_CONTROL, "CONTROL"), (glfw.MOD_SHIFT, "SHIFT"),
                           (glfw.MOD_ALT, "ALT"), (glfw.MOD_SUPER, "SUPER")):
            for side in ("LEFT", "RIGHT"):
                self._mod_keys[getattr(glfw, f"KEY_{side}_{names}")] = bit

    def cursor(self, x: float, y: float) -> None:
        self.session.mouse_pos(x, y)

    def cursor_left(self) -> None:
        self.session.mouse_pos(None, None)

    def button(self, button: int, action: int, mods: int) -> None:
        self._modifiers(mods)
        if 0 <= button < 5:
            self.session.mouse_button(button, action == self.glfw.PRESS)

    def scroll(self, dx: float, dy: float) -> None:
        self.session.mouse_wheel(dx, dy)

    def key(self, key: int, action: int, mods: int) -> None:
        if action not in (self.glfw.PRESS, self.glfw.RELEASE):
            return                                      # repeats: ImGui repeats by itself
        bit = self._mod_keys.get(key)
        if bit is not None:
            mods = mods | bit if action == self.glfw.PRESS else mods & ~bit
        self._modifiers(mods)
        if key in self.keys:
            self.session.key(self.keys[key], action == self.glfw.PRESS)

    def char(self, codepoint: int) -> None:
        self.session.character(codepoint)

    def focus(self, focused: bool) -> None:
        self.session.focus(focused)

    def reset(self, cursor: tuple[float, float] | None) -> None:
        """Every button and modifier up, the cursor at ``cursor`` (after events were not fed
        for a while, e.g. while the panel was hidden)."""
        for button in range(5):
            self.session.mouse_button(button, False)
        self._modifiers(0)
        if cursor is None:
            self.session.mouse_pos(None, None)
        else:
            self.session.mouse_pos(*cursor)

    def _modifiers(self, mods: int) -> None:
        for bit, key in self._mods:
            self.session.key(key, bool(mods & bit))
