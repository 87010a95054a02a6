"""The interactive window: the scene, the artist panel, the keys and mouse, scripts.

Scene time advances in whole frames of the fixed clock (:class:`~noisefx.demo.timeline.Timeline`:
real time times a speed, paused, stepped, seeked; with ``--script`` one frame per drawn frame),
and the host renders exactly that frame, simulations stepped to it - so the window shows the
pixels ``capture --frame N`` writes (``--frame`` freezes it at one frame). Seeking restores the
nearest snapshot (on by default in the demo, within a memory budget); a long replay shows its
progress in the title. The camera follows the scene's path until the mouse or WASD takes over
(orbit / fly), or the panel picks a mode; simulations never see it.

Keys: Esc quits, F12 writes a screenshot of the scene (never the panel), Tab shows/hides the
panel (:mod:`noisefx.demo.panel`, with the ``demo`` extra), Space plays/pauses, Left/Right step
a frame, Ctrl+S saves the scene. While ImGui wants the mouse or the keyboard the camera and the
hotkeys ignore them. Changes (the panel, a script's ``set``, an edited scene file, shader or
asset) go through :class:`~noisefx.demo.controller.Demo`, at the least cost. The panel is drawn
onto the window after the scene is presented and before the swap.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from noisefx.atomic import write_png_atomic
from noisefx.demo.controller import AFTER_DRAW, Demo, FrameGovernor
from noisefx.demo.overlay import PanelOverlay, open_overlay
from noisefx.demo.panel import FrameInfo
from noisefx.demo.panel_time import draw_time_controls
from noisefx.demo.script import Event, ScriptPlayer
from noisefx.demo.timeline import Timeline
from noisefx.gl.window import Window
from noisefx.scene.config import SceneConfig
from noisefx.scene.host import SceneHost
from noisefx.scene.loader import bundled_scenes, load_scene
from noisefx.scene.overrides import apply_sets
from noisefx.scene.reload import Reloader
from noisefx.scene.stats import FrameStats


@dataclass
class DemoOptions:
    frames: int | None = None          # quit after this many frames (scripted runs)
    fixed_frame: int | None = None     # freeze scene time at this frame index
    screenshot: Path | None = None     # write the last frame's screen pixels here on exit
    screenshot_dir: Path = Path(".")   # where F12 writes
    visible: bool = True
    panel: bool = True                 # the artist panel (needs the demo extra)
    panel_screenshot: Path | None = None   # with frames: the last frame with the panel (tests)
    script: Sequence[Event] | None = None  # --script: timed events, one frame per drawn frame
    reload: Callable[[], SceneConfig] | None = None   # hot reload: the scene file read again
    save_path: Path | None = None      # where Ctrl+S writes (default: the scene's own file)
    # --budget-ms: makes the governor on the window's context (ctx, renderer), which measures
    # its tables there when they are not cached; its knobs are applied before the first frame
    make_governor: Callable[[Any, str], FrameGovernor] | None = None


@dataclass
class _Input:
    drag: tuple[float, float] | None = None
    keys: dict[int, str] = field(default_factory=dict)


def run_demo(config: SceneConfig, options: DemoOptions,
             say: Callable[[str], None] = lambda _: None) -> int:
    """Open the window and run until closed (or the script ends); returns the frames drawn."""
    window = Window(config.render.size, "noisefx", visible=options.visible)
    glfw = window.glfw
    governor = None
    if options.make_governor is not None:
        governor = options.make_governor(window.ctx, window.ctx.info.get("GL_RENDERER", ""))
        config = apply_sets(config, list(governor.initial_sets()))
    host = SceneHost(window.ctx, config, size=window.framebuffer_size())
    overlay: PanelOverlay | None = None
    if options.panel:
        overlay = open_overlay(window.ctx, glfw, bundled_scenes(), load_scene, say)
    timeline = Timeline(config.render.fps, frame=options.fixed_frame or 0,
                        frozen=options.fixed_frame is not None,
                        scripted=options.script is not None)
    reloader = None
    if options.reload is not None and config.source is not None:
        reloader = Reloader(config.source, options.reload)
        reloader.start(host)
    demo = Demo(host, config, say, timeline, reloader, save_path=options.save_path,
                screenshot_dir=options.screenshot_dir, governor=governor)
    player = ScriptPlayer(options.script) if options.script is not None else None
    if overlay is not None:
        overlay.panel.controls = lambda imgui: draw_time_controls(imgui, demo)
    state = _Input(keys={glfw.KEY_ESCAPE: "Escape", glfw.KEY_F12: "F12", glfw.KEY_TAB: "Tab",
                         glfw.KEY_SPACE: "Space", glfw.KEY_LEFT: "Left",
                         glfw.KEY_RIGHT: "Right"})

    def press(name: str) -> None:
        """A key, from glfw or a script: what it does in the window."""
        if name == "Escape":
            glfw.set_window_should_close(window.handle, True)
        elif name == "F12":
            demo.screenshot()
        elif name == "Tab" and overlay is not None:
            overlay.toggle(glfw.get_cursor_pos(window.handle))
        elif name == "Space":
            timeline.toggle()
        elif name in ("Left", "Right"):
            timeline.playing = False
            timeline.step(1 if name == "Right" else -1)
        elif name == "Ctrl+S":
            demo.save()

    def on_key(_w: object, key: int, _sc: int, action: int, mods: int) -> None:
        if overlay is not None:
            if key == glfw.KEY_TAB and action == glfw.PRESS and not overlay.wants_text:
                press("Tab")
                return
            if overlay.visible:
                overlay.input.key(key, action, mods)
            if overlay.wants_keyboard:
                return                       # typed into / dragging a panel widget
        if action != glfw.PRESS:
            return
        if key == glfw.KEY_S and mods & glfw.MOD_CONTROL:
            press("Ctrl+S")
        elif key in state.keys:
            press(state.keys[key])

    def on_char(_w: object, codepoint: int) -> None:
        if overlay is not None and overlay.visible:
            overlay.input.char(codepoint)

    def on_button(_w: object, button: int, action: int, mods: int) -> None:
        if overlay is not None and overlay.visible:
            overlay.input.button(button, action, mods)
        if button == glfw.MOUSE_BUTTON_LEFT:
            on_panel = overlay is not None and overlay.wants_mouse
            pressed = action == glfw.PRESS and not on_panel
            state.drag = glfw.get_cursor_pos(window.handle) if pressed else None

    def on_cursor(_w: object, x: float, y: float) -> None:
        if overlay is not None and overlay.visible:
            overlay.input.cursor(x, y)
        if state.drag is not None:
            px, py = state.drag
            demo.drag(x - px, y - py)
            state.drag = (x, y)

    def on_scroll(_w: object, dx: float, dy: float) -> None:
        if overlay is not None and overlay.visible:
            overlay.input.scroll(dx, dy)
            if overlay.wants_mouse:
                return
        demo.scroll(dy)

    glfw.set_key_callback(window.handle, on_key)
    glfw.set_char_callback(window.handle, on_char)
    glfw.set_mouse_button_callback(window.handle, on_button)
    glfw.set_cursor_pos_callback(window.handle, on_cursor)
    glfw.set_scroll_callback(window.handle, on_scroll)
    if overlay is not None:
        glfw.set_window_focus_callback(window.handle,
                                       lambda _w, focused: overlay.input.focus(bool(focused)))

    replay = _ReplayTitle(window, say, lambda: demo.config.source.stem)
    start = time.perf_counter()
    drawn, last_title, last_frame_time, fps_frames, fps = 0, start, start, 0, 0.0
    index = timeline.frame
    shown_error = ""
    try:
        while not window.should_close() and not demo.quit:
            glfw.poll_events()
            now = time.perf_counter()
            wall_dt, last_frame_time = now - last_frame_time, now
            size = window.framebuffer_size()
            if min(size) <= 0:  # minimized: nothing to draw, don't spin
                time.sleep(0.05)
                continue
            demo.host.resize(size)
            due = player.due(drawn) if player is not None else []
            for event in (e for e in due if e.action not in AFTER_DRAW):
                demo.run_event(event, press)
            dt = 1.0 / config.render.fps if player is not None else min(wall_dt, 0.1)
            if not (overlay is not None and overlay.wants_keyboard):
                demo.fly(_fly_input(glfw, window.handle), dt)
            demo.fly(demo.scripted_fly(), dt)
            if drawn > 0:
                demo.advance(wall_dt)
            if drawn > 2:                   # the first frames compile and replay
                demo.govern(wall_dt * 1000.0, now)
            index = timeline.frame
            demo.poll_reload()
            demo.host.collect_stats = now - last_title >= 0.5   # one measured frame per title
            demo.render(index, replay)
            window.present(demo.host.targets.output_fbo)
            drawn += 1
            fps_frames += 1
            last = options.frames is not None and drawn >= options.frames
            if last and options.screenshot:
                write_png_atomic(options.screenshot, window.read_screen_rgb())
            change = None
            if overlay is not None:
                if demo.error != shown_error:          # a reload's or a build's problem
                    overlay.panel.error = shown_error = demo.error
                info = FrameInfo(index, fps, wall_dt * 1000.0, demo.host.stats,
                                 demo.config.source.stem)
                change = overlay.draw(demo.config, info, window.window_size(), size, wall_dt)
            if last and options.panel_screenshot:
                write_png_atomic(options.panel_screenshot, window.read_screen_rgb())
            window.swap()
            for event in (e for e in due if e.action in AFTER_DRAW):
                demo.run_event(event, press)
            if now - last_title >= 0.5:
                fps = fps_frames / (now - last_title)
                window.set_title(_title(demo.config.source.stem, fps, index, demo.host.stats))
                last_title, fps_frames = now, 0
            if overlay is not None:
                commands, overlay.panel.commands = overlay.panel.commands, []
                for command in commands:
                    command()
            if change is not None:
                demo.apply(change.config)
            if last or (player is not None and player.finished):
                break
    finally:
        if overlay is not None:
            overlay.close()
        demo.host.release()
        window.close()
    elapsed = time.perf_counter() - start
    rate = f" in {elapsed:.1f} s ({drawn / elapsed:.1f} fps)" if drawn and elapsed > 0 else ""
    say(f"demo: {drawn} frame(s) drawn{rate}; last frame shown: {index}")
    return drawn


class _ReplayTitle:
    """A long replay's progress in the window title (and one line on stderr)."""

    def __init__(self, window: Window, say: Callable[[str], None],
                 name: Callable[[], str]) -> None:
        self.window, self.say, self.name, self.last = window, say, name, 0.0

    def __call__(self, done: int, total: int) -> None:
        now = time.perf_counter()
        if done == 1:
            self.say(f"replaying {total} simulation step(s)")
        if now - self.last < 0.2 and done < total:
            return
        self.last = now
        self.window.set_title(f"noisefx - {self.name()} - replaying {done}/{total} steps")
        self.window.glfw.poll_events()        # keep the window responsive


def _title(stem: str, fps: float, index: int, stats: FrameStats | None) -> str:
    text = f"noisefx - {stem} - {fps:.1f} fps - frame {index}"
    slowest = stats.slowest() if stats is not None else None
    if slowest is not None:
        text += f" - {slowest.name} {slowest.ms:.1f} ms"
    return text


def _fly_input(glfw: object, handle: object) -> tuple[float, float, float]:
    def down(key: int) -> float:
        return 1.0 if glfw.get_key(handle, key) == glfw.PRESS else 0.0

    return (down(glfw.KEY_W) - down(glfw.KEY_S), down(glfw.KEY_D) - down(glfw.KEY_A),
            down(glfw.KEY_E) - down(glfw.KEY_Q))
