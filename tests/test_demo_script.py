"""The real demo window under Xvfb, driven by a script (``noisefx demo --script``): a live
change then a screenshot equals a fresh ``capture --set ... --frame N`` of the same change, for
the sky and for one key of each live class on an effect scene (a landscape ``target_px`` -
uniform -, a fire weight - the fire built again -, a particle emitter's rate - the simulation
replayed); ``save`` then a capture of the saved file equals the screenshot."""

from __future__ import annotations

import difflib
from pathlib import Path

import numpy as np
import pytest

from noisefx.scene.loader import load_scene
from tests.scenes import read_png, run_cli, xvfb

SIZE = "128x72"
EMITTER = ('[{shape = "disk", center = [0.0, 0.02, 0.0], radius = 0.35, '
           'normal = [0.0, 1.0, 0.0], rate = 20000.0, temperature = 4.0, '
           'color = [1.0, 0.5, 0.15]}]')


def _script(tmp_path: Path, events: list[str]) -> Path:
    path = tmp_path / "script.toml"
    path.write_text("\n".join(f"[[event]]\n{e}\n" for e in events))
    return path


def _demo(scene: str, script: Path, tmp_path: Path, *size: str) -> str:
    """The demo run with ``script``; ``size``: its size options (default: the scene at
    ``SIZE``, so a screenshot equals ``capture --size SIZE``)."""
    with xvfb() as display:
        run = run_cli("demo", scene, *(size or ("--set", f"render.size={_toml(SIZE)}")),
                      "--script", str(script), env={"DISPLAY": display}, cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    return run.stderr


def _toml(size: str) -> str:
    return "[" + ", ".join(size.split("x")) + "]"


def _capture_plain(scene: Path, frame: int, out: Path) -> Path:
    run = run_cli("capture", str(scene), "--frame", str(frame), "--out", str(out))
    assert run.returncode == 0, run.stderr
    return out / f"frame_{frame:05d}.png"


def _capture(scene: str, frame: int, sets: list[str], out: Path) -> np.ndarray:
    args = ["capture", scene, "--size", SIZE, "--frame", str(frame), "--out", str(out)]
    for s in sets:
        args += ["--set", s]
    run = run_cli(*args)
    assert run.returncode == 0, run.stderr
    return read_png(out / f"frame_{frame:05d}.png")


@pytest.mark.parametrize("scene, key, value", [
    ("sky", "sky.sun_size", "3"),
    ("landscape", "landscape.target_px", "12.0"),
    ("fire_campfire", "fire.noise.weights", "[1.0, 0.6, 0.3]"),
    ("particles", "particles.emitters", EMITTER),
])
def test_a_scripted_change_equals_a_capture_with_it(scene: str, key: str, value: str,
                                                    tmp_path: Path) -> None:
    shot = tmp_path / "shot.png"
    script = _script(tmp_path, [f"frame = 5\nset = '{key} = {value}'",
                                f'frame = 20\nscreenshot = "{shot}"'])
    err = _demo(scene, script, tmp_path)
    assert "Traceback" not in err
    expected = _capture(scene, 20, [f"{key}={value}"], tmp_path / "cap")
    assert np.array_equal(read_png(shot), expected)
    plain = _capture(scene, 20, [], tmp_path / "plain")
    assert not np.array_equal(read_png(shot), plain)      # the change shows


def test_save_then_capture_of_the_saved_file_equals_the_screenshot(tmp_path: Path) -> None:
    """``--size`` is the window's: the save keeps the scene's ``render.size`` (640x360) and
    the screenshot is rendered at it, so it equals a plain capture of the saved file."""
    shot, saved = tmp_path / "shot.png", tmp_path / "saved.toml"
    script = _script(tmp_path, ["frame = 3\nset = 'sky.sun_size = 2.5'",
                                "frame = 4\nset = 'light.intensity = 1.3'",
                                f'frame = 12\nscreenshot = "{shot}"',
                                f'frame = 12\nsave = "{saved}"'])
    _demo("sky", script, tmp_path, "--size", "160x90")
    text, original = saved.read_text(), load_scene("sky").source.read_text()
    diff = sorted(d for d in difflib.ndiff(original.splitlines(), text.splitlines())
                  if d.startswith(("+ ", "- ")))
    assert [d.split("#")[0].split("=")[0] for d in diff] == [
        "+ intensity ", "+ sun_size ", "- intensity ", "- sun_size "], diff
    assert "intensity = 1.3" in diff[0] and "sun_size = 2.5" in diff[1], diff
    assert [d.split("#")[1] for d in diff[:2]] == [d.split("#")[1] for d in diff[2:]]
    assert "size = [640, 360]" in text and "160" not in text
    image = read_png(shot)
    assert image.shape[:2] == (360, 640)
    assert np.array_equal(image, read_png(_capture_plain(saved, 12, tmp_path / "cap")))


def test_a_bad_set_in_a_script_is_one_line_and_exit_2(tmp_path: Path) -> None:
    script = _script(tmp_path, ["frame = 2\nset = 'sky.sun_size = 999'"])
    with xvfb() as display:
        run = run_cli("demo", "sky", "--size", SIZE, "--script", str(script),
                      env={"DISPLAY": display}, cwd=tmp_path)
    assert run.returncode == 2 and "sky.sun_size" in run.stderr.splitlines()[-1]
