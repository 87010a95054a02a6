"""The panel's time and camera controls: play/pause, single step, a speed factor, a timeline to
scrub or a frame to type; the camera mode (path, orbit, fly), "use this view" and "save scene";
the render scale and its upscaler (live: the targets are re-made at the new size); with
``--budget-ms``, the frame budget the knobs are re-tuned to.

They draw inside the panel's window and return what the user asked for as thunks, which the
viewer runs after the ImGui frame (a seek may replay simulations, a save writes a file: never
in the middle of drawing the panel).
"""

from __future__ import annotations

from collections.abc import Callable
from types import ModuleType
from typing import Any

from noisefx.demo import panel_controls
from noisefx.demo.controller import CAMERA_MODES, Demo
from noisefx.demo.timeline import Timeline

Thunk = Callable[[], Any]
MIN_HORIZON = 300          # frames the timeline shows at least


def horizon(demo: Demo) -> int:
    """The timeline's last frame: the camera path's end, at least MIN_HORIZON, past the frame."""
    path = demo.config.camera.path
    end = int(path[-1].time * demo.config.render.fps) if path else 0
    return max(MIN_HORIZON, end, int(demo.timeline.frame * 1.25) + 1)


def slowed_text(t: Timeline) -> str:
    """What the panel (and the title) says while the step cap slows scene time."""
    return f"scene time at {t.pace:.2f}x real time (at most {t.max_steps} steps a frame)"


def _draw_clock(imgui: ModuleType, t: Timeline, out: list[Thunk]) -> None:
    """Play/pause, step, the speed, and what the step cap is doing to scene time."""
    if imgui.button("pause" if t.playing else "play"):
        out.append(t.toggle)
    imgui.set_item_tooltip("play or pause the clock (Space)")
    imgui.same_line()
    if imgui.button("step"):
        out.append(lambda: (setattr(t, "playing", False), t.step()))
    imgui.set_item_tooltip("pause and show the next frame (Right; Left goes back)")
    changed, speed = imgui.slider_float("speed", t.speed, 0.125, 8.0, "%.3gx",
                                        imgui.SliderFlags_.logarithmic)
    if changed:
        out.append(lambda s=speed: t.set_speed(max(0.125, min(8.0, s))))
    imgui.set_item_tooltip("the clock's speed factor (frames stay whole frames of the fixed "
                           "clock)")
    if t.slowed:
        imgui.text(slowed_text(t))
        imgui.set_item_tooltip("playing, the window moves at most --max-steps frames (each a "
                               "simulation step) per drawn frame; a slower scene runs slower "
                               "than real time instead of getting slower still")


def draw_time_controls(imgui: ModuleType, demo: Demo) -> list[Thunk]:
    out: list[Thunk] = []
    t = demo.timeline
    if not imgui.collapsing_header("time and camera##controls",
                                   imgui.TreeNodeFlags_.default_open):
        return out
    _draw_clock(imgui, t, out)
    changed, frame = imgui.slider_int("timeline", t.frame, 0, horizon(demo))
    if changed:
        out.append(lambda f=frame: t.seek(f))
    imgui.set_item_tooltip("scrub to a frame (simulations restore the nearest snapshot and "
                           "replay from it); Ctrl+click to type one")
    changed, frame = imgui.input_int("frame", t.frame, 1, 30,
                                     imgui.InputTextFlags_.enter_returns_true)
    if changed:
        out.append(lambda f=frame: t.seek(max(0, f)))
    imgui.set_item_tooltip("type a frame and press Enter")
    if imgui.begin_combo("camera", demo.camera_mode):
        for mode in CAMERA_MODES:
            clicked, _ = imgui.selectable(mode, mode == demo.camera_mode)
            if clicked:
                out.append(lambda m=mode: demo.set_camera_mode(m))
        imgui.end_combo()
    imgui.set_item_tooltip("path: the scene's camera; orbit: drag to orbit, scroll to zoom; "
                           "fly: WASD (QE up/down), drag to look")
    if imgui.button("use this view"):
        out.append(demo.use_view)
    imgui.set_item_tooltip("write the camera shown into the scene (a static pose, no path)")
    imgui.same_line()
    if imgui.button("save scene"):
        out.append(demo.save)
    imgui.set_item_tooltip(f"write the scene as TOML (Ctrl+S): {demo.default_save_path()}")
    render = demo.config.render
    changed, scale, upscaler = panel_controls.draw_render_scale(imgui, render.scale,
                                                                render.upscaler)
    if changed:
        out.append(lambda s=scale, u=upscaler: demo.set_render_scale(s, u))
    governor = demo.governor
    if governor is not None:
        changed, budget = imgui.slider_float("frame budget", governor.budget_ms, 5.0, 2000.0,
                                             "%.0f ms", imgui.SliderFlags_.logarithmic)
        if changed:
            out.append(lambda b=budget: setattr(governor, "budget_ms", max(1.0, b)))
        imgui.set_item_tooltip("--budget-ms: the knobs are re-tuned when the frame time stays "
                               "over the budget, or under 3/4 of it, for a second")
    if demo.message:
        imgui.text_disabled(demo.message)
    return out
