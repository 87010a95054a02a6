"""The interactive window: mouse orbit/zoom, WASD fly, Esc quits, F12 writes a screenshot,
Tab shows/hides the artist panel (:mod:`noisefx.demo.panel`, with the ``demo`` extra).

Scene time advances in whole frames of the fixed clock: a :class:`FrameAccumulator` turns wall
time into frame indices, and the host renders exactly that frame (simulations stepped to it),
so the window shows the same pixels that ``capture --frame N`` writes (``--frame`` freezes it at
one frame). Until the user touches the mouse or keys, the camera follows the scene's camera
path; after that the orbit camera takes over (simulations never see it). The title shows
frames per second, the frame index and the slowest pass; on exit the last frame shown is
reported.

The panel is drawn onto the window after the scene is presented and before the swap; F12 and
``--screenshot`` write the host's image / the presented scene, never the panel. While ImGui
wants the mouse or the keyboard the camera and the hotkeys ignore them. A panel edit is a new
validated config; :func:`~noisefx.demo.rebuild.apply_change` rebuilds the host on it
(simulations replay to the frame shown).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from noisefx.atomic import write_png_atomic
from noisefx.demo.overlay import PanelOverlay, open_overlay
from noisefx.demo.panel import FrameInfo
from noisefx.demo.rebuild import apply_change
from noisefx.gl.window import Window
from noisefx.passes.camera import OrbitCamera
from noisefx.scene.clock import FrameAccumulator
from noisefx.scene.config import SceneConfig
from noisefx.scene.host import SceneHost
from noisefx.scene.loader import bundled_scenes, load_scene
from noisefx.scene.stats import FrameStats

FLY_SPEED = 2.0  # world units per second at distance 1 (scaled by the orbit distance)


SIM_CATCH_UP = 2          # most simulation steps per shown frame


@dataclass
class DemoOptions:
    frames: int | None = None          # quit after this many frames (scripted runs)
    fixed_frame: int | None = None     # freeze scene time at this frame index
    screenshot: Path | None = None     # write the last frame's screen pixels here on exit
    screenshot_dir: Path = Path(".")   # where F12 writes
    visible: bool = True
    panel: bool = True                 # the artist panel (needs the demo extra)
    panel_screenshot: Path | None = None   # with frames: the last frame with the panel (tests)


def run_demo(config: SceneConfig, options: DemoOptions,
             say: Callable[[str], None] = lambda _: None) -> int:
    """Open the window and run until closed; returns the number of frames drawn."""
    window = Window(config.render.size, "noisefx", visible=options.visible)
    glfw = window.glfw
    host = SceneHost(window.ctx, config, size=window.framebuffer_size())
    overlay: PanelOverlay | None = None
    if options.panel:
        overlay = open_overlay(window.ctx, glfw, bundled_scenes(), load_scene, say)
    orbit: OrbitCamera | None = None
    state = {"drag": None, "shots": 0}
    scene_name = config.source.stem
    clock = _clock(config, host)

    def shown_frame() -> int:
        return options.fixed_frame if options.fixed_frame is not None else clock.frame

    def take_over() -> OrbitCamera:
        nonlocal orbit
        if orbit is None:
            orbit = OrbitCamera.from_state(host.camera_at(host.clock.time(shown_frame())))
        return orbit

    def on_key(_w: object, key: int, _sc: int, action: int, mods: int) -> None:
        if overlay is not None:
            if key == glfw.KEY_TAB and action == glfw.PRESS and not overlay.wants_text:
                overlay.toggle(glfw.get_cursor_pos(window.handle))
                return
            if overlay.visible:
                overlay.input.key(key, action, mods)
            if overlay.wants_keyboard:
                return                       # typed into / dragging a panel widget
        if action != glfw.PRESS:
            return
        if key == glfw.KEY_ESCAPE:
            glfw.set_window_should_close(window.handle, True)
        elif key == glfw.KEY_F12:
            stamp = time.strftime("%Y%m%d-%H%M%S")
            state["shots"] += 1
            path = options.screenshot_dir / f"noisefx-{stamp}-{state['shots']}.png"
            write_png_atomic(path, host.read_rgb())
            say(f"screenshot: {path}")

    def on_char(_w: object, codepoint: int) -> None:
        if overlay is not None and overlay.visible:
            overlay.input.char(codepoint)

    def on_button(_w: object, button: int, action: int, mods: int) -> None:
        if overlay is not None and overlay.visible:
            overlay.input.button(button, action, mods)
        if button == glfw.MOUSE_BUTTON_LEFT:
            on_panel = overlay is not None and overlay.wants_mouse
            pressed = action == glfw.PRESS and not on_panel
            state["drag"] = glfw.get_cursor_pos(window.handle) if pressed else None

    def on_cursor(_w: object, x: float, y: float) -> None:
        if overlay is not None and overlay.visible:
            overlay.input.cursor(x, y)
        if state["drag"] is not None:
            px, py = state["drag"]
            take_over().orbit(x - px, y - py)
            state["drag"] = (x, y)

    def on_scroll(_w: object, dx: float, dy: float) -> None:
        if overlay is not None and overlay.visible:
            overlay.input.scroll(dx, dy)
            if overlay.wants_mouse:
                return
        take_over().zoom(dy)

    glfw.set_key_callback(window.handle, on_key)
    glfw.set_char_callback(window.handle, on_char)
    glfw.set_mouse_button_callback(window.handle, on_button)
    glfw.set_cursor_pos_callback(window.handle, on_cursor)
    glfw.set_scroll_callback(window.handle, on_scroll)
    if overlay is not None:
        glfw.set_window_focus_callback(window.handle,
                                       lambda _w, focused: overlay.input.focus(bool(focused)))

    start = time.perf_counter()
    drawn, last_title, last_frame_time, fps_frames, fps = 0, start, start, 0, 0.0
    index = shown_frame()
    try:
        while not window.should_close():
            glfw.poll_events()
            now = time.perf_counter()
            wall_dt, last_frame_time = now - last_frame_time, now
            dt = min(wall_dt, 0.1)
            size = window.framebuffer_size()
            if min(size) <= 0:  # minimized: nothing to draw, don't spin
                time.sleep(0.05)
                continue
            host.resize(size)
            fly = _fly_input(glfw, window.handle)
            if any(fly) and not (overlay is not None and overlay.wants_keyboard):
                cam = take_over()
                step = FLY_SPEED * dt * max(cam.distance, 0.5)
                cam.fly(fly[0] * step, fly[1] * step, fly[2] * step)
            if drawn > 0:
                clock.advance(wall_dt)
            index = shown_frame()
            host.collect_stats = now - last_title >= 0.5   # one measured frame per title
            host.frame(index, orbit.state() if orbit else None)
            window.present(host.targets.output_fbo)
            drawn += 1
            fps_frames += 1
            last = options.frames is not None and drawn >= options.frames
            if last and options.screenshot:
                write_png_atomic(options.screenshot, window.read_screen_rgb())
            change = None
            if overlay is not None:
                info = FrameInfo(index, fps, wall_dt * 1000.0, host.stats, scene_name)
                change = overlay.draw(config, info, window.window_size(), size, wall_dt)
            if last and options.panel_screenshot:
                write_png_atomic(options.panel_screenshot, window.read_screen_rgb())
            window.swap()
            if now - last_title >= 0.5:
                fps = fps_frames / (now - last_title)
                window.set_title(_title(scene_name, fps, index, host.stats))
                last_title, fps_frames = now, 0
            if change is not None:
                try:
                    host = apply_change(host, change.config)
                except Exception as exc:  # a scene that validates but cannot be built: say so
                    if overlay is not None:
                        overlay.panel.error = f"could not build the scene: {exc}"
                else:
                    config = change.config
                    if change.scene is not None:   # another scene: its own clock and camera
                        scene_name, orbit = change.scene, None
                        clock = _clock(config, host)
                    else:
                        clock.max_step = _max_step(config, host)
            if last:
                break
    finally:
        if overlay is not None:
            overlay.close()
        host.release()
        window.close()
    elapsed = time.perf_counter() - start
    rate = f" in {elapsed:.1f} s ({drawn / elapsed:.1f} fps)" if drawn and elapsed > 0 else ""
    say(f"demo: {drawn} frame(s) drawn{rate}; last frame shown: {index}")
    return drawn


def _max_step(config: SceneConfig, host: SceneHost) -> float:
    # with a simulation every shown frame costs its steps: at most SIM_CATCH_UP steps per shown
    # frame, so a machine that cannot keep up shows slow motion instead of spiralling into ever
    # longer bursts of steps (the frames shown are still exactly capture's)
    fps = config.render.fps
    return min(0.25, SIM_CATCH_UP / fps) if host.stepper.sims else 0.25


def _clock(config: SceneConfig, host: SceneHost) -> FrameAccumulator:
    return FrameAccumulator(config.render.fps, max_step=_max_step(config, host))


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
