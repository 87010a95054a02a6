"""Helpers for tests that draw Dear ImGui headless: the imgui module (skipping without the
``demo`` extra), a session for a block, and frames drawn into an offscreen 8-bit image.

ImGui hides a new window for its first frame (to size it), so a test draws a few frames and
looks at the last. Images are (height, width, 3) uint8, top row first, like ``host.read_rgb()``.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator
from types import ModuleType
from typing import Any

import moderngl
import numpy as np
import pytest

from noisefx.demo.imgui_import import load_imgui
from noisefx.demo.imgui_session import ImGuiSession

DT = 1.0 / 60.0          # a fixed ImGui frame time: nothing depends on the wall clock


def imgui_or_skip() -> ModuleType:
    """``imgui_bundle.imgui`` (the demo extra; CI installs it), else skip."""
    pytest.importorskip("imgui_bundle", reason="the panel needs the demo extra (imgui-bundle)")
    imgui = load_imgui()
    assert imgui is not None
    return imgui


@contextlib.contextmanager
def imgui_session(ctx: moderngl.Context, **renderer: Any) -> Iterator[ImGuiSession]:
    """An :class:`ImGuiSession` on ``ctx`` for the block, closed after."""
    session = ImGuiSession(ctx, imgui_or_skip(), **renderer)
    try:
        yield session
    finally:
        session.close()


def draw_frames(session: ImGuiSession, fbo: moderngl.Framebuffer, build: Callable[[int], Any],
                frames: int = 3, background: np.ndarray | None = None) -> np.ndarray:
    """Draw ``frames`` ImGui frames (``build(i)`` makes the widgets of frame i) into ``fbo``
    over ``background`` (an image of fbo's size; black without one); the last frame's image."""
    w, h = fbo.size
    for i in range(frames):
        fbo.use()
        if background is None:
            fbo.clear(0.0, 0.0, 0.0, 1.0)
        else:
            rgba = np.dstack([background, np.full(background.shape[:2], 255, np.uint8)])
            fbo.color_attachments[0].write(np.ascontiguousarray(rgba[::-1]).tobytes())
        session.begin_frame((w, h), DT)
        build(i)
        session.end_frame()
    return read_image(fbo)


def read_image(fbo: moderngl.Framebuffer) -> np.ndarray:
    """``fbo``'s colour as (height, width, 3) uint8, top row first."""
    w, h = fbo.size
    data = fbo.read(components=3, alignment=1)
    return np.ascontiguousarray(np.frombuffer(data, dtype=np.uint8).reshape(h, w, 3)[::-1])


def rgb_framebuffer(ctx: moderngl.Context, size: tuple[int, int]) -> moderngl.Framebuffer:
    """An RGBA8 framebuffer without depth, as the window's 8-bit image."""
    return ctx.framebuffer([ctx.texture(size, 4)])


def release_framebuffer(fbo: moderngl.Framebuffer) -> None:
    """Release ``fbo`` and its textures (the default framebuffer bound first: moderngl would
    re-bind a deleted one later, GL_INVALID_OPERATION)."""
    fbo.ctx.detect_framebuffer(0).use()
    for attachment in fbo.color_attachments:
        attachment.release()
    fbo.release()
