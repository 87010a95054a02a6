"""Hot reload (noisefx.scene.reload), headless: a changed shader rebuilds only its pass, a
broken one keeps the last good image and reports ``file:line``, fixing it recovers; a bad
scene edit keeps the last good scene; a painted fire profile changes the fire, a bad PNG keeps
the last good one. After every reload the frame equals a fresh capture of the same files."""

from __future__ import annotations

import os
import shutil
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import Image

import noisefx.paths
from noisefx.scene.host import SceneHost
from noisefx.scene.loader import load_scene
from noisefx.scene.overrides import with_overrides
from noisefx.scene.reload import Reloader

SIZE = (64, 36)


def _touch(path: Path, text: str | bytes, tick: list[int]) -> None:
    """Write ``path`` with a modification time distinct from every earlier write."""
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text)
    tick[0] += 1
    os.utime(path, ns=(tick[0] * 10**9, tick[0] * 10**9))


def _image(host: SceneHost, frame: int = 3) -> np.ndarray:
    host.frame(frame)
    return host.read_rgb()


def _fresh(ctx: Any, config: Any) -> np.ndarray:
    host = SceneHost(ctx, config)
    try:
        return _image(host)
    finally:
        host.release()


class Session:
    def __init__(self, ctx: Any, scene: Path) -> None:
        self.ctx, self.scene = ctx, scene
        self.host = SceneHost(ctx, self.load())
        self.reloader = Reloader(scene, self.load)
        self.reloader.start(self.host)
        self.clock = 0.0

    def load(self) -> Any:
        return with_overrides(load_scene(str(self.scene)), size=SIZE)

    def poll(self) -> list[str]:
        self.clock += 1.0
        self.host, messages = self.reloader.poll(self.host, now=self.clock)
        return messages


@pytest.fixture
def glsl(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    root = tmp_path / "glsl"
    shutil.copytree(noisefx.paths.GLSL_ROOT, root)
    monkeypatch.setattr(noisefx.paths, "GLSL_ROOT", root)
    return root


def _scene(tmp_path: Path, name: str) -> Path:
    path = tmp_path / f"{name}.toml"
    shutil.copy(noisefx.paths.SCENES_ROOT / f"{name}.toml", path)
    return path


def test_a_shader_edit_rebuilds_its_pass_a_broken_one_keeps_the_last_image(
        ctx: Any, glsl: Path, tmp_path: Path) -> None:
    s = Session(ctx, _scene(tmp_path, "sky"))
    before = _image(s.host)
    frag = glsl / "sky" / "sky.frag"
    good = frag.read_text()
    tick = [100]
    _touch(frag, good.replace("f_color = vec4(color * u_exposure, 1.0);",
                              "f_color = vec4(color * u_exposure * 0.5, 1.0);"), tick)
    assert s.poll() == ["sky rebuilt (sky.frag)"]
    darker = _image(s.host)
    assert np.array_equal(darker, _fresh(ctx, s.load())) and not np.array_equal(darker, before)
    lines = good.split("\n")
    at = next(i for i, line in enumerate(lines) if "vec3 color = sky_color(ray);" in line)
    lines[at] = "    vec3 color = sky_color(ray) +;"
    _touch(frag, "\n".join(lines), tick)
    (message,) = s.poll()
    assert message.startswith("sky: kept the last good build: ShaderError: ")
    assert f"sky/sky.frag:{at + 1}:" in message and "\n" not in message
    assert np.array_equal(_image(s.host), darker)              # the last good program draws
    assert s.reloader.error == message
    _touch(frag, good, tick)
    assert s.poll() == ["sky rebuilt (sky.frag)"]
    assert np.array_equal(_image(s.host), before) and s.reloader.error is None
    assert not [b for b in s.host.built() if "rebuilding" in b.owner]
    s.host.release()


def test_an_included_shader_edit_rebuilds_only_the_passes_using_it(
        ctx: Any, glsl: Path, tmp_path: Path) -> None:
    s = Session(ctx, _scene(tmp_path, "fire_occluder"))
    used = s.host.shader_files()
    (lib,) = [p for p in used["occluders"] if p.name == "occluders.glsl"]
    users = sorted(name for name, files in used.items() if lib in files)
    _touch(lib, lib.read_text() + "\n// edited\n", [100])
    messages = s.poll()
    assert messages == [f"{name} rebuilt (occluders.glsl)" for name in s.host.pass_names()
                        if name in users]
    assert "sky" not in users
    assert np.array_equal(_image(s.host), _fresh(ctx, s.load()))
    s.host.release()


def test_a_bad_scene_edit_keeps_the_last_good_scene(ctx: Any, tmp_path: Path) -> None:
    scene = _scene(tmp_path, "sky")
    s = Session(ctx, scene)
    text = scene.read_text()
    assert "sun_size = 1.2 " in text
    tick = [100]
    _touch(scene, text.replace("sun_size = 1.2 ", "sun_size = 3.0 "), tick)
    assert s.poll() == ["sky.toml: sky updated"]
    good = _image(s.host)
    assert np.array_equal(good, _fresh(ctx, s.load()))
    _touch(scene, text.replace("sun_size = 1.2 ", "sun_size = 999.0 "), tick)
    (message,) = s.poll()
    assert "keeping the last good one" in message and "sky.sun_size" in message
    assert np.array_equal(_image(s.host), good)
    s.host.release()


def test_a_painted_profile_changes_the_fire_a_bad_png_keeps_the_last(
        ctx: Any, tmp_path: Path) -> None:
    profile = tmp_path / "flame.png"
    shutil.copy(noisefx.paths.ASSETS_ROOT / "fire" / "candle.png", profile)
    scene = tmp_path / "candle.toml"
    scene.write_text((noisefx.paths.SCENES_ROOT / "fire_candle.toml").read_text()
                     .replace('"fire/candle.png"', '"flame.png"'))
    s = Session(ctx, scene)
    before = _image(s.host)
    with Image.open(profile) as im:
        rgba = np.asarray(im.convert("RGBA")).copy()
    rgba[..., 2] = 255 - rgba[..., 2]                       # repainted: another colour
    tick = [100]
    Image.fromarray(rgba).save(profile)
    _touch(profile, profile.read_bytes(), tick)
    assert s.poll() == ["fire rebuilt (flame.png)"]
    painted = _image(s.host)
    assert not np.array_equal(painted, before)
    assert np.array_equal(painted, _fresh(ctx, s.load()))
    _touch(profile, b"\x89PNG\r\n\x1a\n but not really", tick)
    (message,) = s.poll()
    assert message.startswith("fire: kept the last good build:") and "\n" not in message
    assert np.array_equal(_image(s.host), painted)
    s.host.release()
