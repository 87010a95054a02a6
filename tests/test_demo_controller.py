"""The demo's controller without a window (noisefx.demo.controller): "use this view" makes the
scene's own camera show exactly the free camera's frame; save writes a file that loads back to
the scene shown; a scene switch moves hot reload to the new file; a script's bad ``set`` is a
one-line error; snapshots are on by default within the budget, or the scene's cap, and a
live change keeps that policy."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from noisefx.demo.controller import SNAPSHOT_EVERY, SNAPSHOT_MB, Demo, ScriptEventError
from noisefx.demo.script import Event
from noisefx.demo.timeline import Timeline
from noisefx.scene.host import SceneHost
from noisefx.scene.loader import load_scene
from noisefx.scene.overrides import apply_sets, with_overrides
from noisefx.scene.reload import Reloader

SIZE = (64, 36)


def _demo(ctx: Any, scene: str, reload: bool = False) -> Demo:
    config = with_overrides(load_scene(scene), size=SIZE)
    host = SceneHost(ctx, config)
    reloader = Reloader(config.source, lambda: config) if reload else None
    return Demo(host, config, lambda _: None, Timeline(config.render.fps, frame=7), reloader)


def _shown(demo: Demo) -> np.ndarray:
    demo.render(demo.timeline.frame)
    return demo.host.read_rgb()


def test_use_this_view_makes_the_scene_camera_show_the_free_cameras_frame(ctx: Any) -> None:
    demo = _demo(ctx, "landscape")
    demo.drag(40.0, -15.0)
    demo.scroll(2.0)
    free = _shown(demo)
    demo.use_view()
    assert demo.orbit is None and demo.camera_mode == "path" and demo.config.camera.path == ()
    assert np.array_equal(_shown(demo), free)
    demo.host.release()


def test_save_writes_a_scene_that_loads_back_to_the_one_shown(ctx: Any, tmp_path: Path) -> None:
    demo = _demo(ctx, "sky")
    demo.run_event(Event(0, "set", ("sky.sun_size=2.5",)), lambda _: None)
    path = demo.save(tmp_path / "mine.toml")
    assert path is not None and demo.error == ""
    loaded = with_overrides(load_scene(str(path)), size=SIZE)
    assert (loaded.passes["sky"], loaded.camera) == (demo.config.passes["sky"], demo.config.camera)
    assert demo.default_save_path() == Path.cwd() / "sky.toml"   # bundled scenes stay as shipped
    demo.host.release()


def test_a_bad_scripted_set_is_one_line(ctx: Any) -> None:
    demo = _demo(ctx, "sky")
    with pytest.raises(ScriptEventError, match=r"script event 3: .*sky\.sun_size") as info:
        demo.run_event(Event(0, "set", ("sky.sun_size=999",), index=3), lambda _: None)
    assert "\n" not in str(info.value)
    demo.host.release()


def test_a_scene_switch_moves_hot_reload_to_the_new_file(ctx: Any) -> None:
    demo = _demo(ctx, "sky", reload=True)
    other = with_overrides(load_scene("fire_campfire"), size=SIZE)
    demo.apply(other)
    assert demo.timeline.frame == 0 and demo.reloader is not None
    assert demo.reloader.source == other.source
    assert demo.reloader.load().source == other.source
    demo.host.release()


def test_the_demo_takes_snapshots_within_a_budget(ctx: Any) -> None:
    demo = _demo(ctx, "particles")
    stepper = demo.host.stepper
    assert stepper.snapshot_every == SNAPSHOT_EVERY and stepper.snapshot_budget == SNAPSHOT_MB << 20
    demo.host.release()


def test_the_demo_keeps_its_snapshot_policy_and_takes_the_scenes_cap(ctx: Any) -> None:
    """A light or camera change keeps the demo's interval (the scene sets none); a
    ``render.snapshot_memory_mb`` becomes the budget, and 0 gives the demo's own back."""
    demo = _demo(ctx, "particles")
    demo.set_keys(("light.intensity=0.5",))
    demo.use_view()
    stepper = demo.host.stepper
    assert stepper.snapshot_every == SNAPSHOT_EVERY and stepper.snapshot_budget == SNAPSHOT_MB << 20
    demo.set_keys(("render.snapshot_memory_mb=64",))
    assert demo.host.stepper.snapshot_budget == 64 << 20
    assert demo.host.stepper.snapshot_every == SNAPSHOT_EVERY
    demo.set_keys(("render.snapshot_memory_mb=0",))
    assert demo.host.stepper.snapshot_budget == SNAPSHOT_MB << 20
    demo.host.release()
    config = apply_sets(with_overrides(load_scene("particles"), size=SIZE),
                        ["render.snapshot_memory_mb=1.5"])
    capped = Demo(SceneHost(ctx, config), config, lambda _: None, Timeline(config.render.fps))
    assert capped.host.stepper.snapshot_budget == 3 << 19
    capped.host.release()
