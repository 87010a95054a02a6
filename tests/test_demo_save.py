"""The window's size is not the scene's (``noisefx.demo.controller``): with the window at
another size than ``render.size`` (``demo --size``, a resized window) a save keeps the scene's
size, and a screenshot is rendered offscreen at the scene's size, so it equals a render of the
saved file; the window's frame after it is the window's again. A save edits only the changed
lines (``noisefx.scene.writer``)."""

from __future__ import annotations

import difflib
from pathlib import Path
from typing import Any

import numpy as np

from noisefx.demo.controller import Demo
from noisefx.demo.script import Event
from noisefx.demo.timeline import Timeline
from noisefx.scene.host import SceneHost
from noisefx.scene.loader import load_scene
from noisefx.scene.overrides import apply_sets
from tests.scenes import read_png

SCENE_SIZE = (64, 36)          # the scene's own render.size (small: a fast test)
WINDOW = (48, 30)              # the window's, another aspect too


def _scene(tmp_path: Path, name: str) -> Path:
    """A copy of a bundled scene at a small render.size (the file as a user would have it)."""
    text = load_scene(name).source.read_text().replace(
        "size = [640, 360]", f"size = [{SCENE_SIZE[0]}, {SCENE_SIZE[1]}]", 1)
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    return path


def _render(ctx: Any, config: Any, frame: int) -> np.ndarray:
    host = SceneHost(ctx, config)
    try:
        host.frame(frame)
        return host.read_rgb()
    finally:
        host.release()


def test_a_save_keeps_the_scenes_size_and_the_screenshot_equals_its_render(
        ctx: Any, tmp_path: Path) -> None:
    source = _scene(tmp_path, "occluders")
    config = load_scene(str(source))
    demo = Demo(SceneHost(ctx, config, size=WINDOW), config, lambda _: None,
                Timeline(config.render.fps, frame=3))
    try:
        demo.run_event(Event(0, "set", ("occluders[1].radius=0.6",)), lambda _: None)
        demo.render(3)
        window_frame = demo.host.read_rgb()
        assert window_frame.shape[:2] == (WINDOW[1], WINDOW[0])
        shot = demo.screenshot(tmp_path / "shot.png")
        saved = demo.save(tmp_path / "saved.toml")
        assert demo.host.size == WINDOW                          # the window's again after it
        assert np.array_equal(demo.host.read_rgb(), window_frame)
    finally:
        demo.host.release()
    text = saved.read_text()
    diff = [d for d in difflib.ndiff(source.read_text().splitlines(), text.splitlines())
            if d.startswith(("+ ", "- "))]
    assert diff == ["- radius = 0.8                   # metres",
                    "+ radius = 0.6                   # metres"], diff
    image = read_png(shot)
    assert image.shape[:2] == (SCENE_SIZE[1], SCENE_SIZE[0])
    assert np.array_equal(image, _render(ctx, load_scene(str(saved)), 3))
    assert np.array_equal(image, _render(ctx, apply_sets(config, ["occluders[1].radius=0.6"]),
                                         3))


def test_a_save_keeps_the_words_the_file_has_now(ctx: Any, tmp_path: Path) -> None:
    """A comment added to the scene file while the demo runs (no reload needed: comments
    change nothing) is kept by the save, beside the demo's own change."""
    source = _scene(tmp_path, "occluders")
    config = load_scene(str(source))
    demo = Demo(SceneHost(ctx, config, size=WINDOW), config, lambda _: None,
                Timeline(config.render.fps))
    try:
        source.write_text(source.read_text() + "# a note added in an editor\n")
        demo.run_event(Event(0, "set", ("light.intensity=0.5",)), lambda _: None)
        saved = demo.save(tmp_path / "saved.toml")
    finally:
        demo.host.release()
    text = saved.read_text()
    assert text.endswith("# a note added in an editor\n") and "intensity = 0.5" in text
