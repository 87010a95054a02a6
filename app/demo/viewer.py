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
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from noisefx.atomic import write_png_atomic
from noisefx.demo.controller import AFTER_DRAW, Demo, FrameGovernor
from noisefx.demo.overlay import PanelOverlay, open_overlay
from noisefx.demo.panel import FrameInfo
from noisefx.demo.panel_time import draw_time_controls, slowed_text
from noisefx.demo.script import Event, ScriptPlayer
from noisefx.demo.timeline import MAX_STEPS, Timeline
from noisefx.gl.window import Window
from noisefx.scene.config import SceneConfig
from noisefx.scene.host import SceneHost
from noisefx.scene.loader import bundled_scenes, load_scene
from noisefx.scene.overrides import apply_overrides
from noisefx.scene.reload import Reloader
from noisefx.scene.stats import FrameStats


@dataclass
class DemoOptions:
    quit_after: int | None = None      # quit after drawing this many frames (scripted runs)
    fixed_frame: int | None = None     # freeze scene time at this frame index
    screenshot: Path | None = None     # write the last frame's screen pixels here on exit
    screenshot_dir: Path = Path(".")   # where F12 writes
    visible: bool = True
    panel: bool = True                 # the artist panel (needs the demo extra)
    panel_screenshot: Path | None = None   # with quit_after: the last frame with the panel
    script: Sequence[Event] | None = None  # --script: timed events, one frame per drawn frame
    reload: Callable[[], SceneConfig] | None = None   # hot reload: the scene file read again
    save_path: Path | None = None      # where Ctrl+S writes (default: the scene's own file)
    # --budget-ms: makes the governor on the window's context (ctx, renderer), which measures
    # its tables there when they are not cached; its knobs are applied before the first frame
    make_governor: Callable[[Any, str], FrameGovernor] | None = None
    # --size: the window's size (None: the scene's render.size); the scene keeps its own, which
    # a save writes and screenshots are rendered at
    window_size: tuple[int, int] | None = None
    max_steps: int = MAX_STEPS         # playing: frames (steps) per drawn frame at most


@dataclass
class _Clock:
    """The loop's wall-clock bookkeeping: frames drawn, the title's fps window."""

    start: float
    last_frame: float
    last_title: float
    drawn: int = 0
    fps_frames: int = 0
    fps: float = 0.0


class Viewer:
    """The demo window as one object (after moderngl-window's ``WindowConfig``): the scene
    host, the panel, the timeline and the script; one method per input event (``on_key``,
    ``on_char``, ``on_button``, ``on_cursor``, ``on_scroll``, ``on_focus``; ``press`` for a
    named key from glfw or a script) and one per frame (:meth:`frame`). :meth:`run` loops until
    the window closes or the script ends and returns the frames drawn."""

    def __init__(self, config: SceneConfig, options: DemoOptions,
                 say: Callable[[str], None] = lambda _: None) -> None:
        self.options, self.say = options, say
        self.window = window = Window(options.window_size or config.render.size, "noisefx",
                                      visible=options.visible)
        self.glfw = glfw = window.glfw
        governor = None
        if options.make_governor is not None:
            governor = options.make_governor(window.ctx, window.ctx.info.get("GL_RENDERER", ""))
            config = apply_overrides(config, governor.initial_overrides(), "--budget-ms")
        self.fps_clock = config.render.fps
        host = SceneHost(window.ctx, config, size=window.framebuffer_size())
        self.overlay: PanelOverlay | None = None
        if options.panel:
            self.overlay = open_overlay(window.ctx, glfw, bundled_scenes(), load_scene, say)
        self.timeline = Timeline(config.render.fps, frame=options.fixed_frame or 0,
                                 frozen=options.fixed_frame is not None,
                                 scripted=options.script is not None, hold=True,
                                 max_steps=options.max_steps)
        reloader = None
        if options.reload is not None and config.source is not None:
            reloader = Reloader(config.source, options.reload)
            reloader.start(host)
        self.demo = Demo(host, config, say, self.timeline, reloader,
                         save_path=options.save_path, screenshot_dir=options.screenshot_dir,
                         governor=governor)
        self.player = ScriptPlayer(options.script) if options.script is not None else None
        if self.overlay is not None:
            self.overlay.panel.controls = lambda imgui: draw_time_controls(imgui, self.demo)
        self.keys = {glfw.KEY_ESCAPE: "Escape", glfw.KEY_F12: "F12", glfw.KEY_TAB: "Tab",
                     glfw.KEY_SPACE: "Space", glfw.KEY_LEFT: "Left", glfw.KEY_RIGHT: "Right"}
        self.drag: tuple[float, float] | None = None
        self.replay = _ReplayTitle(window, say, lambda: self.demo.config.source.stem)
        self.index = self.timeline.frame
        self.shown_error = ""
        self._connect()

    def _connect(self) -> None:
        glfw, handle = self.glfw, self.window.handle
        glfw.set_key_callback(handle, self.on_key)
        glfw.set_char_callback(handle, self.on_char)
        glfw.set_mouse_button_callback(handle, self.on_button)
        glfw.set_cursor_pos_callback(handle, self.on_cursor)
        glfw.set_scroll_callback(handle, self.on_scroll)
        if self.overlay is not None:
            glfw.set_window_focus_callback(handle, self.on_focus)

    # -- input ------------------------------------------------------------------------------

    def press(self, name: str) -> None:
        """A key, from glfw or a script: what it does in the window."""
        glfw, timeline = self.glfw, self.timeline
        if name == "Escape":
            glfw.set_window_should_close(self.window.handle, True)
        elif name == "F12":
            self.demo.screenshot()
        elif name == "Tab" and self.overlay is not None:
            self.overlay.toggle(glfw.get_cursor_pos(self.window.handle))
        elif name == "Space":
            timeline.toggle()
        elif name in ("Left", "Right"):
            timeline.playing = False
            timeline.step(1 if name == "Right" else -1)
        elif name == "Ctrl+S":
            self.demo.save()

    def on_key(self, _w: object, key: int, _sc: int, action: int, mods: int) -> None:
        """glfw's key callback: the panel first (Tab, typing), then the hotkeys."""
        glfw, overlay = self.glfw, self.overlay
        if overlay is not None:
            if key == glfw.KEY_TAB and action == glfw.PRESS and not overlay.wants_text:
                self.press("Tab")
                return
            if overlay.visible:
                overlay.input.key(key, action, mods)
            if overlay.wants_keyboard:
                return                       # typed into / dragging a panel widget
        if action != glfw.PRESS:
            return
        if key == glfw.KEY_S and mods & glfw.MOD_CONTROL:
            self.press("Ctrl+S")
        elif key in self.keys:
            self.press(self.keys[key])

    def on_char(self, _w: object, codepoint: int) -> None:
        """glfw's character callback: text typed into the panel."""
        if self.overlay is not None and self.overlay.visible:
            self.overlay.input.char(codepoint)

    def on_button(self, _w: object, button: int, action: int, mods: int) -> None:
        """glfw's mouse button callback: the panel, then a drag that orbits the camera."""
        glfw, overlay = self.glfw, self.overlay
        if overlay is not None and overlay.visible:
            overlay.input.button(button, action, mods)
        if button == glfw.MOUSE_BUTTON_LEFT:
            on_panel = overlay is not None and overlay.wants_mouse
            pressed = action == glfw.PRESS and not on_panel
            self.drag = glfw.get_cursor_pos(self.window.handle) if pressed else None

    def on_cursor(self, _w: object, x: float, y: float) -> None:
        """glfw's cursor callback: the panel, and the drag in progress."""
        if self.overlay is not None and self.overlay.visible:
            self.overlay.input.cursor(x, y)
        if self.drag is not None:
            px, py = self.drag
            self.demo.drag(x - px, y - py)
            self.drag = (x, y)

    def on_scroll(self, _w: object, dx: float, dy: float) -> None:
        """glfw's scroll callback: the panel, else the camera's zoom."""
        overlay = self.overlay
        if overlay is not None and overlay.visible:
            overlay.input.scroll(dx, dy)
            if overlay.wants_mouse:
                return
        self.demo.scroll(dy)

    def on_focus(self, _w: object, focused: int) -> None:
        """glfw's focus callback: the panel forgets held keys when the window loses focus."""
        if self.overlay is not None:
            self.overlay.input.focus(bool(focused))

    # -- frames -----------------------------------------------------------------------------

    def run(self) -> int:
        """Draw frames until the window closes or the script ends; the frames drawn."""
        now = time.perf_counter()
        clock = _Clock(start=now, last_frame=now, last_title=now)
        try:
            while not self.window.should_close() and not self.demo.quit:
                self.glfw.poll_events()
                if not self.frame(clock):
                    break
        finally:
            self.close()
        elapsed = time.perf_counter() - clock.start
        drawn = clock.drawn
        rate = f" in {elapsed:.1f} s ({drawn / elapsed:.1f} fps)" if drawn and elapsed > 0 else ""
        self.say(f"demo: {drawn} frame(s) drawn{rate}; last frame shown: {self.index}")
        return drawn

    def frame(self, clock: _Clock) -> bool:
        """One turn of the loop: events due, camera, time, render, panel, swap. False when
        this was the last frame (``--quit-after`` reached or the script finished)."""
        demo, window = self.demo, self.window
        now = time.perf_counter()
        wall_dt, clock.last_frame = now - clock.last_frame, now
        size = window.framebuffer_size()
        if min(size) <= 0:  # minimized: nothing to draw, don't spin
            time.sleep(0.05)
            return True
        demo.host.resize(size)
        due = self.player.due(clock.drawn) if self.player is not None else []
        for event in (e for e in due if e.action not in AFTER_DRAW):
            demo.run_event(event, self.press)
        self._advance(clock, wall_dt, now)
        demo.host.collect_stats = now - clock.last_title >= 0.5   # one measured frame a title
        demo.render(self.index, self.replay)
        window.present(demo.host.targets.output_fbo)
        clock.drawn += 1
        clock.fps_frames += 1
        last = (self.options.quit_after is not None
                and clock.drawn >= self.options.quit_after)
        change = self._draw_panel(clock, wall_dt, size, last)
        for event in (e for e in due if e.action in AFTER_DRAW):
            demo.run_event(event, self.press)
        self._update_title(clock, now)
        if self.overlay is not None:
            commands, self.overlay.panel.commands = self.overlay.panel.commands, []
            for command in commands:
                command()
        if change is not None:
            demo.apply(change.config)
        return not (last or (self.player is not None and self.player.finished))

    def _advance(self, clock: _Clock, wall_dt: float, now: float) -> None:
        """Fly the camera, advance the timeline, govern the budget, poll reloads."""
        demo = self.demo
        dt = 1.0 / self.fps_clock if self.player is not None else min(wall_dt, 0.1)
        if not (self.overlay is not None and self.overlay.wants_keyboard):
            demo.fly(_fly_input(self.glfw, self.window.handle), dt)
        demo.fly(demo.scripted_fly(), dt)
        demo.advance(wall_dt)                 # the first frame (held) is the start frame
        if clock.drawn > 2:                   # the first frames compile and replay
            demo.govern(wall_dt * 1000.0, now)
        self.index = self.timeline.frame
        demo.poll_reload()

    def _draw_panel(self, clock: _Clock, wall_dt: float, size: tuple[int, int],
                    last: bool) -> Any:
        """Screenshots of the last frame around the panel, the panel itself, the swap; the
        panel's change, if any."""
        window, options, overlay, demo = self.window, self.options, self.overlay, self.demo
        if last and options.screenshot:                 # checked writable before the window
            options.screenshot.parent.mkdir(parents=True, exist_ok=True)
            write_png_atomic(options.screenshot, window.read_screen_rgb())
        change = None
        if overlay is not None:
            if demo.error != self.shown_error:          # a reload's or a build's problem
                overlay.panel.error = self.shown_error = demo.error
            info = FrameInfo(self.index, clock.fps, wall_dt * 1000.0, demo.host.stats,
                             demo.config.source.stem)
            change = overlay.draw(demo.config, info, window.window_size(), size, wall_dt)
        if last and options.panel_screenshot:
            write_png_atomic(options.panel_screenshot, window.read_screen_rgb())
        window.swap()
        return change

    def _update_title(self, clock: _Clock, now: float) -> None:
        """Every half second: the fps over that time, the frame and the slowest pass."""
        if now - clock.last_title >= 0.5:
            clock.fps = clock.fps_frames / (now - clock.last_title)
            title = _title(self.demo.config.source.stem, clock.fps, self.index,
                           self.demo.host.stats)
            if self.timeline.slowed:
                title += f" - {slowed_text(self.timeline)}"
            self.window.set_title(title)
            clock.last_title, clock.fps_frames = now, 0

    def close(self) -> None:
        """The panel, the scene's GL objects and the window, in that order."""
        if self.overlay is not None:
            self.overlay.close()
        self.demo.host.release()
        self.window.close()


def run_demo(config: SceneConfig, options: DemoOptions,
             say: Callable[[str], None] = lambda _: None) -> int:
    """Open the window and run until closed (or the script ends); returns the frames drawn."""
    return Viewer(config, options, say).run()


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
