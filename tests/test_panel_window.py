"""The panel in ``noisefx demo``: without imgui_bundle the demo runs as before and prints one
hint; importing imgui_bundle leaves glfw on its own library; in the window (Xvfb) the panel is
drawn over the scene without changing a pixel of it outside the panel, and the scene screenshot
stays capture's."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from noisefx.demo.imgui_import import PANEL_HINT, load_imgui
from noisefx.demo.overlay import open_overlay
from noisefx.demo.panel import MARGIN, WIDTH
from noisefx.scene.loader import load_scene
from tests.scenes import GOLDEN_FRAME, ROOT, read_png, run_cli, xvfb

NO_IMGUI = "import sys; sys.modules['imgui_bundle'] = None\n"   # an import of it then fails
SIZE = (640, 360)


def run_python(code: str, env: dict[str, str] | None = None) -> subprocess.CompletedProcess[str]:
    full_env = {**os.environ, **(env or {})}
    full_env["PYTHONPATH"] = str(ROOT) + os.pathsep + full_env.get("PYTHONPATH", "")
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env=full_env, cwd=ROOT, timeout=300)


def test_without_imgui_bundle_there_is_no_overlay_and_one_hint(ctx, monkeypatch) -> None:
    monkeypatch.setitem(sys.modules, "imgui_bundle", None)
    assert load_imgui() is None
    said: list[str] = []
    assert open_overlay(ctx, None, ["sky"], load_scene, said.append) is None
    assert said == [PANEL_HINT]
    assert PANEL_HINT == ("noisefx: the panel needs the demo extra: "
                          "pip install 'noisefx[demo]'")


def test_importing_imgui_bundle_keeps_glfw_on_its_own_library() -> None:
    """imgui_bundle points PYGLFW_LIBRARY at its own libglfw on import (measured); through
    load_imgui glfw keeps the library it found itself, and the variable is as it was."""
    pytest.importorskip("imgui_bundle", reason="the demo extra")
    pytest.importorskip("glfw")
    probe = textwrap.dedent("""
        import json, os
        {first}
        import glfw
        print(json.dumps([glfw.library.glfw._name, os.environ.get("PYGLFW_LIBRARY")]))
    """)
    env = {k: v for k, v in os.environ.items() if k != "PYGLFW_LIBRARY"}
    runs = {}
    for name, first in (("alone", ""), ("raw", "from imgui_bundle import imgui"),
                        ("ours", "from noisefx.demo.imgui_import import load_imgui\n"
                                 "assert load_imgui() is not None")):
        result = subprocess.run([sys.executable, "-c", probe.format(first=first)],
                                capture_output=True, text=True, cwd=ROOT, timeout=120,
                                env={**env, "PYTHONPATH": str(ROOT)})
        assert result.returncode == 0, result.stderr
        runs[name] = json.loads(result.stdout.strip().splitlines()[-1])
    assert "imgui_bundle" in runs["raw"][0] and runs["raw"][1]    # the fact worked around
    assert runs["ours"] == runs["alone"] == [runs["alone"][0], None]


DEMO = textwrap.dedent("""
    import sys
    from noisefx.cli.main import main
    sys.exit(main({argv!r}))
""")


def capture_frame(tmp_path: Path) -> np.ndarray:
    size = "x".join(map(str, SIZE))
    out = tmp_path / "capture"
    result = run_cli("capture", "sky", "--size", size, "--frame", str(GOLDEN_FRAME),
                     "--out", str(out))
    assert result.returncode == 0, result.stderr
    return read_png(out / f"frame_{GOLDEN_FRAME:05d}.png")


@pytest.mark.parametrize("flag", [[], ["--no-panel"]], ids=["hint", "no-panel"])
def test_the_demo_runs_without_imgui_bundle(tmp_path: Path, flag: list[str]) -> None:
    shot = tmp_path / "window.png"
    argv = ["demo", "sky", "--size", "x".join(map(str, SIZE)), "--frame", str(GOLDEN_FRAME),
            "--frames", "2", "--screenshot", str(shot), *flag]
    with xvfb() as display:
        result = run_python(NO_IMGUI + DEMO.format(argv=argv), env={"DISPLAY": display})
    assert result.returncode == 0, result.stderr
    lines = result.stderr.splitlines()
    assert lines.count(PANEL_HINT) == (0 if flag else 1)
    assert "Traceback" not in result.stderr
    assert np.array_equal(read_png(shot), capture_frame(tmp_path))


def test_the_panel_is_drawn_over_the_window_without_touching_the_scene(tmp_path: Path) -> None:
    pytest.importorskip("imgui_bundle", reason="the demo extra")
    scene_shot, panel_shot = tmp_path / "scene.png", tmp_path / "panel.png"
    code = textwrap.dedent(f"""
        from pathlib import Path
        from noisefx.demo import DemoOptions, run_demo
        from noisefx.scene.loader import load_scene
        from noisefx.scene.overrides import with_overrides
        config = with_overrides(load_scene("sky"), size={SIZE!r})
        run_demo(config, DemoOptions(quit_after=4, fixed_frame={GOLDEN_FRAME},
                                     screenshot=Path({str(scene_shot)!r}),
                                     panel_screenshot=Path({str(panel_shot)!r})))
    """)
    with xvfb() as display:
        result = run_python(code, env={"DISPLAY": display})
    assert result.returncode == 0, result.stderr
    assert PANEL_HINT not in result.stderr
    captured = capture_frame(tmp_path)
    assert np.array_equal(read_png(scene_shot), captured)      # --screenshot: the scene only
    with_panel = read_png(panel_shot)
    right = int(MARGIN + WIDTH) + 2                             # the panel's first width
    assert np.array_equal(with_panel[:, right:], captured[:, right:])
    assert not np.array_equal(with_panel[:, :right], captured[:, :right])


def test_a_hidden_panel_draws_nothing_and_comes_back_with_the_buttons_up(ctx) -> None:
    pytest.importorskip("imgui_bundle", reason="the demo extra")
    glfw = pytest.importorskip("glfw")
    from noisefx.demo.panel import FrameInfo

    imgui = load_imgui()
    overlay = open_overlay(ctx, glfw, ["sky"], load_scene, lambda text: None)
    try:
        session = overlay.session
        overlay.input.button(0, glfw.PRESS, 0)         # held when Tab hid the panel
        session.begin_frame(SIZE, 1 / 60)
        assert imgui.get_io().mouse_down[0]
        session.end_frame(draw=False)
        overlay.toggle()
        assert not overlay.visible and not overlay.wants_mouse
        info = FrameInfo(0, 30.0, 33.3)
        assert overlay.draw(load_scene("sky"), info, SIZE, SIZE, 1 / 60) is None
        overlay.toggle((50.0, 60.0))
        assert overlay.visible
        for _ in range(2):            # ImGui trickles queued events, one kind per frame
            session.begin_frame(SIZE, 1 / 60)
            session.end_frame(draw=False)
        io = imgui.get_io()
        assert not io.mouse_down[0] and (io.mouse_pos.x, io.mouse_pos.y) == (50.0, 60.0)
    finally:
        overlay.close()


def test_a_change_in_the_window_shows_what_capture_writes_with_it(tmp_path: Path) -> None:
    """The viewer's change path: the panel returns a change at its third frame (patched in:
    no mouse can be scripted into the window), the host is rebuilt and the simulation replays;
    the last frame shown equals ``capture --frame N --set`` with the changed value."""
    pytest.importorskip("imgui_bundle", reason="the demo extra")
    counter = str(ROOT / "tests" / "scenes" / "test_counter.toml")
    plugins = {"NOISEFX_PASS_MODULES": "tests.fixture_passes"}
    shot = tmp_path / "window.png"
    code = textwrap.dedent(f"""
        import sys
        from noisefx.demo import edits, panel
        original, calls = panel.Panel.draw, []

        def draw(self, config, info):
            shown = original(self, config, info)
            calls.append(info.index)
            if len(calls) == 3:
                return panel.Change(edits.edit(config, ("test_counter", "cells"), 30))
            return shown

        panel.Panel.draw = draw
        from noisefx.cli.main import main
        sys.exit(main(["demo", {counter!r}, "--size", "128x72", "--frames", "12",
                       "--screenshot", {str(shot)!r}]))
    """)
    with xvfb() as display:
        result = run_python(code, env={**plugins, "DISPLAY": display})
    assert result.returncode == 0, result.stderr
    shown = int(result.stderr.rsplit("last frame shown: ", 1)[1].split()[0])
    assert shown > 0
    outputs = {}
    for name, sets in (("changed", ["--set", "test_counter.cells=30"]), ("before", [])):
        out = tmp_path / name
        captured = run_cli("capture", counter, "--size", "128x72", "--frame", str(shown),
                           "--out", str(out), *sets, env=plugins)
        assert captured.returncode == 0, captured.stderr
        outputs[name] = read_png(out / f"frame_{shown:05d}.png")
    assert np.array_equal(read_png(shot), outputs["changed"])
    assert not np.array_equal(outputs["changed"], outputs["before"])


def test_f12_writes_the_scene_and_tab_hides_the_panel(tmp_path: Path) -> None:
    """Key presses sent to the viewer's own glfw key callback: F12 while the panel is shown
    writes the host's image (capture's pixels), and after Tab the window is capture's image."""
    pytest.importorskip("imgui_bundle", reason="the demo extra")
    panel_shot, shots = tmp_path / "panel.png", tmp_path / "shots"
    shots.mkdir()
    code = textwrap.dedent(f"""
        from pathlib import Path
        import glfw
        from noisefx.demo import DemoOptions, run_demo
        from noisefx.scene.loader import load_scene
        from noisefx.scene.overrides import with_overrides

        callbacks, polls = {{}}, []
        set_key, poll = glfw.set_key_callback, glfw.poll_events

        def set_key_callback(handle, fn):
            callbacks["key"] = fn
            return set_key(handle, fn)

        def poll_events():
            poll()
            polls.append(1)
            key = {{3: glfw.KEY_F12, 5: glfw.KEY_TAB}}.get(len(polls))
            if key is not None:
                callbacks["key"](None, key, 0, glfw.PRESS, 0)
                callbacks["key"](None, key, 0, glfw.RELEASE, 0)

        glfw.set_key_callback, glfw.poll_events = set_key_callback, poll_events
        config = with_overrides(load_scene("sky"), size={SIZE!r})
        run_demo(config, DemoOptions(quit_after=7, fixed_frame={GOLDEN_FRAME},
                                     screenshot_dir=Path({str(shots)!r}),
                                     panel_screenshot=Path({str(panel_shot)!r})),
                 say=print)
    """)
    with xvfb() as display:
        result = run_python(code, env={"DISPLAY": display})
    assert result.returncode == 0, result.stderr
    captured = capture_frame(tmp_path)
    (f12,) = shots.glob("noisefx-*.png")
    assert np.array_equal(read_png(f12), captured)           # drawn with the panel shown
    assert np.array_equal(read_png(panel_shot), captured)    # the panel hidden by Tab


def test_the_render_scale_slider_changes_the_window_live(tmp_path: Path) -> None:
    """The slider in the panel's time controls (its value patched in at the third frame: no
    mouse can be scripted into the window) takes ``render.scale`` live: the window then shows
    exactly what ``capture --set render.scale=0.5`` writes, and not the unscaled frame (the
    landscape at 128x72, the window's size too)."""
    pytest.importorskip("imgui_bundle", reason="the demo extra")
    shot = tmp_path / "window.png"
    text = (ROOT / "assets" / "scenes" / "landscape.toml").read_text()
    scene = tmp_path / "landscape.toml"
    scene.write_text(text.replace("size = [640, 360]", "size = [128, 72]", 1))
    code = textwrap.dedent(f"""
        import sys
        from noisefx.demo import panel_controls
        original, calls = panel_controls.draw_render_scale, []

        def draw(imgui, scale, upscaler):
            shown = original(imgui, scale, upscaler)
            calls.append(scale)
            return (True, 0.5, "easu") if len(calls) == 3 else shown

        panel_controls.draw_render_scale = draw
        from noisefx.cli.main import main
        sys.exit(main(["demo", {str(scene)!r}, "--size", "128x72", "--frame",
                       "{GOLDEN_FRAME}", "--quit-after", "8", "--screenshot", {str(shot)!r}]))
    """)
    with xvfb() as display:
        result = run_python(code, env={"DISPLAY": display})
    assert result.returncode == 0, result.stderr
    outputs = {}
    for name, sets in (("scaled", ["--set", "render.scale=0.5", "--set",
                                   'render.upscaler="easu"']), ("unscaled", [])):
        out = tmp_path / name
        captured = run_cli("capture", str(scene), "--frame", str(GOLDEN_FRAME), "--out",
                           str(out), *sets)
        assert captured.returncode == 0, captured.stderr
        outputs[name] = read_png(out / f"frame_{GOLDEN_FRAME:05d}.png")
    assert np.array_equal(read_png(shot), outputs["scaled"])
    assert not np.array_equal(outputs["scaled"], outputs["unscaled"])
