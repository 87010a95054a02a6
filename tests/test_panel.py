"""The artist panel (``noisefx.demo.panel``), headless: its golden over the sky frame, one
widget per key of every pass (counted against the section dataclasses here), controls that
cannot produce an invalid value (dragged past the end, typed out of range, rejected by a rule),
and the scene switcher. The edits behind it are in ``tests/test_panel_edits.py``."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from noisefx.demo.panel import FrameInfo, Panel
from noisefx.demo.widgets import panel_widgets, widget_tree
from noisefx.scene.loader import bundled_scenes, load_scene, parse_document
from noisefx.scene.overrides import apply_sets, with_overrides
from noisefx.scene.registry import BUILTIN
from noisefx.scene.stats import FrameStats, PassStats
from noisefx.schema.fields import unused_keys
from noisefx.schema.kinds import Table, Tables
from noisefx.testing import Golden
from tests import fixture_passes
from tests.frames import hosted
from tests.imgui_frames import (
    DT,
    draw_frames,
    imgui_or_skip,
    imgui_session,
    release_framebuffer,
    rgb_framebuffer,
)
from tests.scenes import GOLDEN_FRAME

SPECS = BUILTIN + fixture_passes.SPECS
PANEL_SIZE = (640, 360)
STATS = FrameStats(GOLDEN_FRAME, 1.5, 12.5, 0, 0.0, (PassStats("sky", 8.0, 1),))
INFO = FrameInfo(GOLDEN_FRAME, 30.0, 33.3, STATS, "sky")


def every_pass_config():
    """A scene with every registered pass (the fixture passes too), each with its defaults."""
    raw = {s.name: ([] if getattr(s.settings, "ITEMS", None) else {}) for s in SPECS}
    return parse_document(raw, Path("every_pass.toml"), SPECS)


# -- widgets from the schema ----------------------------------------------------------------

def expected_keys(obj: Any, prefix: str, items: str | None = None) -> list[str]:
    """The key of every widget a section's value should get, walked from its dataclass fields:
    one per key, a nested table's keys instead of the table, an array of tables as one
    (add/remove) plus its entries' keys, but not the keys an entry's shape does not use;
    ``items``: the field that is the section itself."""
    keys = []
    unused = unused_keys(type(obj), {f.name: getattr(obj, f.name) for f in dataclasses.fields(obj)})
    for f in dataclasses.fields(obj):
        spec = f.metadata.get("spec")
        if spec is None or f.name in unused:         # a key its shape ignores: no control
            continue
        value = getattr(obj, f.name)
        key = prefix if f.name == items else f"{prefix}.{f.name}"
        if isinstance(spec.kind, Table):
            keys += expected_keys(value, key)
        elif isinstance(spec.kind, Tables):
            keys.append(key)
            for i, entry in enumerate(value):
                keys += expected_keys(entry, f"{key}[{i}]")
        else:
            keys.append(key)
    return keys


def configs() -> list[tuple[str, Any]]:
    return [("every_pass", every_pass_config())] + [(n, load_scene(n)) for n in bundled_scenes()]


@pytest.mark.parametrize(("name", "config"), configs(), ids=[n for n, _ in configs()])
def test_one_widget_per_key_of_every_built_pass(name: str, config) -> None:
    expected = []
    for section_name, section in config.pass_sections().items():
        expected += expected_keys(section, section_name, getattr(section, "ITEMS", None))
    widgets = panel_widgets(config)
    assert [w.text for w in widgets] == expected
    assert len(widgets) == len(expected) > 0


def test_every_registered_pass_gets_its_widgets() -> None:
    config = every_pass_config()
    sections = {w.key[0] for w in panel_widgets(config)}
    assert sections == {s.name for s in SPECS}          # fixture plugins included: for free
    assert [g.title for g in widget_tree(config)] == list(config.pass_sections())


def test_controls_follow_kind_range_and_doc() -> None:
    widgets = {w.text: w for w in panel_widgets(load_scene("particles_fire"))}
    widgets |= {w.text: w for w in panel_widgets(load_scene("landscape"))}
    expected = {
        "sky.zenith": "color",                     # RGB 0..1
        "sky.sun_size": "slider_log",              # 0.05..20: decades, min > 0
        "sky.sun_glow": "slider",                  # 0..1
        "sky.gradient": "asset",
        "particles.emitters[0].color": "drag_vec",  # RGB, but HDR (0..1e3): not a colour edit
        "particles.emitters[0].rate": "slider_log",  # (0, 1e9]: open at 0, starts at 1
        "particles.count": "drag_int",             # 1..2e6
        "particles.max_substeps": "slider_int",
        "particles.integrator": "combo",
        "particles.emitters": "entries",
        "particles.voxel_density": "drag",         # 0..1e3 with 1e-5 in use: no linear slider
        "fire.noise.weights": "list",
        "fire.units[0].profile": "asset",
        "fire.jitter": "checkbox",
        "landscape.fog_color": "color",
        "landscape.fog_distance": "slider_log",
    }
    assert {k: widgets[k].control for k in expected} == expected
    assert widgets["particles.emitters[0].rate"].lo == 1.0
    assert widgets["landscape.fog_distance"].optional
    assert widgets["landscape.fog_distance"].value is None       # unset in the scene
    assert all(w.doc for w in widgets.values())                   # the doc is the tooltip
    config = load_scene("particles_fire")
    for section, entry in ((config.sky, None), (config.particles.emitters[0], "emitters[0]")):
        prefix = "sky" if entry is None else f"particles.{entry}"
        for f in dataclasses.fields(section):
            assert widgets[f"{prefix}.{f.name}"].doc == f.metadata["spec"].doc


# -- the panel drawn headless -----------------------------------------------------------------

@pytest.fixture
def panel_fbo(ctx):
    fb = rgb_framebuffer(ctx, PANEL_SIZE)
    yield fb
    release_framebuffer(fb)


@pytest.mark.gl41
def test_panel_over_the_sky_frame_matches_its_golden(ctx, golden: Golden, panel_fbo) -> None:
    config = with_overrides(load_scene("sky"), size=PANEL_SIZE)
    with hosted(ctx, config) as host:
        host.frame(GOLDEN_FRAME)
        scene = host.read_rgb()
    with imgui_session(ctx) as session:
        panel = Panel(session.imgui, bundled_scenes(), load_scene)
        changes = []
        image = draw_frames(session, panel_fbo,
                            lambda i: changes.append(panel.draw(config, INFO)),
                            background=scene)
    assert changes == [None, None, None] and panel.error == ""
    golden("panel_sky", image)
    x, y, w, h = (int(v) for v in panel.window_rect)
    outside = np.ones(scene.shape[:2], dtype=bool)
    outside[y:y + h + 1, x:x + w + 1] = False
    assert np.array_equal(image[outside], scene[outside])        # the scene untouched
    assert not np.array_equal(image[~outside], scene[~outside])


class Driver:
    """A panel on a tall headless display, its frames, and mouse/keys fed through the glfw
    translation the window uses (``noisefx.demo.imgui_input``)."""

    SIZE = (640, 2400)     # tall: every widget of a big scene is on screen

    def __init__(self, session, config) -> None:
        glfw = pytest.importorskip("glfw")
        from noisefx.demo.imgui_input import GlfwInput

        self.session, self.config, self.glfw = session, config, glfw
        self.input = GlfwInput(session, glfw)
        self.panel = Panel(session.imgui, bundled_scenes(), load_scene, expand=True)
        self.changes: list[Any] = []
        for _ in range(3):
            self.frame()

    def frame(self):
        self.session.begin_frame(self.SIZE, DT)
        change = self.panel.draw(self.config, FrameInfo(0, 30.0, 33.3, None,
                                                        self.config.source.stem))
        self.session.end_frame(draw=False)
        if change is not None:
            self.changes.append(change)
        return change

    def centre(self, key) -> tuple[float, float]:
        self.frame()                 # the layout as it is now (a message may have moved it)
        x0, y0, x1, y1 = self.panel.item_rects[key]
        assert y1 < self.SIZE[1]
        return (x0 + x1) / 2, (y0 + y1) / 2

    def drag(self, key, dx: float) -> None:
        x, y = self.centre(key)
        press, release = self.glfw.PRESS, self.glfw.RELEASE
        self.input.cursor(x, y)
        self.frame()
        self.input.button(0, press, 0)
        self.frame()
        for step in (0.25, 0.5, 1.0):
            self.input.cursor(x + dx * step, y)
            assert self.frame() is None             # pending while the slider is held
        self.input.button(0, release, 0)
        self.frame()

    def click(self, key) -> None:
        self.input.cursor(*self.centre(key))
        self.frame()
        self.input.button(0, self.glfw.PRESS, 0)
        self.frame()
        self.input.button(0, self.glfw.RELEASE, 0)
        self.frame()

    def type_into(self, key, text: str) -> None:
        """Ctrl+click (ImGui's typed input of a slider or drag), the text, Enter."""
        g = self.glfw
        self.input.cursor(*self.centre(key))
        self.frame()
        self.input.key(g.KEY_LEFT_CONTROL, g.PRESS, 0)
        self.input.button(0, g.PRESS, g.MOD_CONTROL)
        self.frame()
        self.input.button(0, g.RELEASE, g.MOD_CONTROL)
        self.input.key(g.KEY_LEFT_CONTROL, g.RELEASE, g.MOD_CONTROL)
        self.frame()
        assert self.session.wants_text
        for c in text:
            self.input.char(ord(c))
        self.frame()
        self.input.key(g.KEY_ENTER, g.PRESS, 0)
        self.frame()
        self.input.key(g.KEY_ENTER, g.RELEASE, 0)
        self.frame()


@pytest.fixture
def session(ctx):
    imgui_or_skip()
    with imgui_session(ctx) as s:
        yield s


@pytest.mark.parametrize(("key", "dx", "expected"), [
    (("sky", "sun_glow"), 2000.0, 1.0),        # linear 0..1, dragged far past the right end
    (("sky", "sun_size"), 2000.0, 20.0),       # log 0.05..20
    (("sky", "sun_size"), -2000.0, 0.05),      # float32(0.05) is 0.0500000007: kept at 0.05
])
def test_dragging_past_the_end_clamps_to_the_range(session, key, dx: float,
                                                   expected: float) -> None:
    driver = Driver(session, load_scene("sky"))
    driver.drag(key, dx)
    (change,) = driver.changes
    assert change.config.sky == dataclasses.replace(driver.config.sky, **{key[1]: expected})
    assert driver.panel.error == ""


def test_typing_out_of_range_clamps_in_float64(session) -> None:
    """ImGui's own clamp is float32: 5 typed into 1..1.95 would give 1.9500000477, which the
    schema rejects; the panel's clamp gives 1.95."""
    driver = Driver(session, load_scene("particles"))
    driver.type_into(("particles", "fluid", "relaxation"), "5")
    (change,) = driver.changes
    assert change.config.particles.fluid.relaxation == 1.95
    assert driver.panel.error == ""


def test_a_value_the_schema_rejects_is_shown_and_not_applied(session) -> None:
    driver = Driver(session, load_scene("particles"))
    key = ("particles", "emitters", 0, "normal")
    driver.panel.pending[key] = [0.0, 0.0, 0.0]       # a drag can reach the zero vector
    assert driver.frame() is None
    assert driver.changes == []
    error = driver.panel.error
    assert error.startswith("panel: particles.emitters[0].normal = [0.0, 0.0, 0.0]: ")
    assert "\n" not in error and "not the zero vector" in error
    assert driver.panel.pending == {}                  # the control shows the old value again
    driver.drag(("particles", "max_substeps"), 50.0)
    assert driver.changes and driver.panel.error == ""  # a valid change clears the message


@pytest.mark.parametrize(("scene", "key", "value", "line"), [
    ("particles", ("particles", "emitters", 0, "rate"), 3000.0,
     "particles.emitters[0].rate=3000.0"),
    ("fire_campfire", ("fire", "units", 1, "position"), (1.0, 0.0, 2.0),
     "fire.units[1].position=[1.0, 0.0, 2.0]"),
    ("fire_campfire", ("occluders", 4, "radius"), 0.2, "occluders[4].radius=0.2"),
])
def test_an_entrys_edit_is_logged_as_the_set_that_replays_it(session, scene, key, value,
                                                              line) -> None:
    driver = Driver(session, load_scene(scene))
    driver.panel.pending[key] = value
    change = driver.frame()
    assert change is not None and change.sets == (line,) and driver.panel.edit_log == [line]
    replayed = apply_sets(driver.config, [line])
    assert dict(replayed.passes) == dict(change.config.passes)


def test_the_scene_combo_switches_scene(session) -> None:
    driver = Driver(session, load_scene("sky"))
    names = bundled_scenes()
    target = names[0] if names[0] != "sky" else names[1]
    driver.click(("scene",))
    driver.click(("scene", target))
    (change,) = driver.changes
    assert change.scene == target
    assert change.config == load_scene(target)
