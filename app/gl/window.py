"""A glfw window with an OpenGL >= 4.1 core context (resizable; 0x0 when minimized is fine).

The window never renders a scene itself: the host draws into its offscreen target and
:meth:`Window.present` blits that to the window, so the pixels equal a headless capture.
"""

from __future__ import annotations

import os
from typing import Any

import moderngl

from noisefx.gl.context import MIN_GL, ContextError, GLContext


class Window:
    """One glfw window and the moderngl context that lives in it."""

    def __init__(self, size: tuple[int, int], title: str, visible: bool = True) -> None:
        try:
            import glfw
        except Exception as exc:  # ImportError, or the glfw library missing
            raise ContextError(f"glfw unavailable ({exc}): install libglfw3 or use "
                               "`noisefx capture`") from None
        self.glfw = glfw
        glfw.ERROR_REPORTING = "ignore"
        if not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
            raise ContextError("no display: use `noisefx capture` (or run under Xvfb)")
        if not glfw.init():
            raise ContextError("no display (glfw could not initialise): use `noisefx capture`")
        glfw.window_hint(glfw.CONTEXT_VERSION_MAJOR, 4)
        glfw.window_hint(glfw.CONTEXT_VERSION_MINOR, 1)
        glfw.window_hint(glfw.OPENGL_PROFILE, glfw.OPENGL_CORE_PROFILE)
        glfw.window_hint(glfw.OPENGL_FORWARD_COMPAT, True)
        glfw.window_hint(glfw.RESIZABLE, True)
        glfw.window_hint(glfw.VISIBLE, visible)
        handle = glfw.create_window(int(size[0]), int(size[1]), title, None, None)
        if not handle:
            glfw.terminate()
            raise ContextError("could not open an OpenGL 4.1 core window on this display: "
                               "use `noisefx capture`")
        self.handle = handle
        glfw.make_context_current(handle)
        glfw.swap_interval(0)
        try:
            ctx = moderngl.create_context(require=MIN_GL)
        except ValueError as exc:
            self.close()
            raise ContextError(f"window: {exc}; noisefx needs OpenGL 4.0 core") from None
        self.gl = GLContext(ctx, "window", lambda name: glfw.get_proc_address(name) or 0,
                            [self.close])

    @property
    def ctx(self) -> moderngl.Context:
        return self.gl.ctx

    def framebuffer_size(self) -> tuple[int, int]:
        """Pixels of the default framebuffer; (0, 0) while minimized."""
        width, height = self.glfw.get_framebuffer_size(self.handle)
        return int(width), int(height)

    def window_size(self) -> tuple[int, int]:
        """The window's size in screen coordinates (the cursor's units; (0, 0) minimized)."""
        width, height = self.glfw.get_window_size(self.handle)
        return int(width), int(height)

    def present(self, source: Any) -> None:
        """Blit ``source`` (a framebuffer of the current framebuffer size) to the window."""
        self.ctx.copy_framebuffer(self.ctx.screen, source)

    def read_screen_rgb(self) -> Any:
        """What the window's back buffer holds, (height, width, 3) uint8, top row first."""
        import numpy as np

        width, height = self.framebuffer_size()
        data = self.ctx.screen.read(viewport=(0, 0, width, height), components=3, alignment=1)
        return np.ascontiguousarray(
            np.frombuffer(data, dtype=np.uint8).reshape(height, width, 3)[::-1])

    def swap(self) -> None:
        self.glfw.swap_buffers(self.handle)

    def should_close(self) -> bool:
        return bool(self.glfw.window_should_close(self.handle))

    def set_title(self, title: str) -> None:
        self.glfw.set_window_title(self.handle, title)

    def close(self) -> None:
        if getattr(self, "handle", None) is not None:
            self.glfw.destroy_window(self.handle)
            self.handle = None
            self.glfw.terminate()
