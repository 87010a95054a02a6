"""Saving a scene (noisefx.scene.writer): the text loads back to the same validated scene;
unchanged bundled scenes come back byte for byte; a change rewrites only its line (the comment
kept); a changed array of tables is rewritten whole; the full form (no original) loads back the
same for every bundled scene; an asset saved elsewhere is written so it still resolves."""

from __future__ import annotations

import dataclasses
import difflib
from pathlib import Path

import pytest

from noisefx.scene.loader import bundled_scenes, load_scene, parse_scene
from noisefx.scene.overrides import apply_sets
from noisefx.scene.writer import full_text, scene_text


def _same(a: object, b: object) -> bool:
    return (a.render, a.camera, a.light, dict(a.passes)) == (b.render, b.camera, b.light,
                                                            dict(b.passes))


def _changed_lines(a: str, b: str) -> list[str]:
    return [line for line in difflib.ndiff(a.splitlines(), b.splitlines())
            if line.startswith(("+ ", "- "))]


@pytest.mark.parametrize("name", bundled_scenes())
def test_an_unchanged_scene_is_written_back_byte_for_byte(name: str, tmp_path: Path) -> None:
    config = load_scene(name)
    original = config.source.read_text()
    # saved beside the original, so relative asset paths stay as written
    assert scene_text(config, config.source, original) == original


@pytest.mark.parametrize("name", bundled_scenes())
def test_the_full_form_loads_back_the_same(name: str, tmp_path: Path) -> None:
    config = load_scene(name)
    path = tmp_path / f"{name}.toml"
    path.write_text(full_text(config, tmp_path))
    assert _same(load_scene(str(path)), config)       # assets resolve from the new folder too


def test_a_change_rewrites_its_line_and_keeps_the_comment(tmp_path: Path) -> None:
    config = load_scene("sky")
    original = config.source.read_text()
    changed = apply_sets(config, ["sky.sun_size=3", "render.exposure=1.25"])
    path = tmp_path / "sky.toml"
    text = scene_text(changed, path, original)
    path.write_text(text)
    assert _same(load_scene(str(path)), changed)
    diff = _changed_lines(original, text)
    assert len([d for d in diff if d.startswith("+ ")]) == 2, diff
    added = [d for d in diff if d.startswith("+ ")]
    # the comment kept at its column (the value as long as before)
    assert "+ sun_size = 3.0                 # angular radius of the sun disc, degrees" in added
    assert "- sun_size = 1.2                 # angular radius of the sun disc, degrees" in diff
    assert any("exposure = 1.25" in d for d in added), diff


def test_a_changed_emitter_is_merged_and_loads_back(tmp_path: Path) -> None:
    config = load_scene("particles")
    s = config.particles
    first = dataclasses.replace(s.emitters[0], rate=s.emitters[0].rate * 0.5)
    changed = config.with_pass("particles", dataclasses.replace(
        s, emitters=(first, *s.emitters[1:])))
    path = tmp_path / "p.toml"
    text = scene_text(changed, path, config.source.read_text())
    path.write_text(text)
    assert _same(load_scene(str(path)), changed)
    assert "# the ball the plume parts around" in text        # other tables keep comments


def test_a_new_camera_pose_is_written_as_a_static_view(tmp_path: Path) -> None:
    config = load_scene("fire_campfire")
    cam = dataclasses.replace(config.camera, position=(1.0, 2.0, 3.0), target=(0.0, 0.5, 0.0),
                              fov=35.0, path=())
    changed = dataclasses.replace(config, camera=cam)
    path = tmp_path / "view.toml"
    path.write_text(scene_text(changed, path, config.source.read_text()))
    loaded = load_scene(str(path))
    assert _same(loaded, changed) and loaded.camera.path == ()


def _diff(a: str, b: str) -> list[str]:
    return [d for d in difflib.ndiff(a.splitlines(), b.splitlines()) if d.startswith(("+ ", "- "))]


def test_a_stale_comment_is_kept_as_the_users_words(tmp_path: Path) -> None:
    """``integrator = "rk2"  # midpoint`` set to rk4: the writer cannot know what a comment
    means, so it keeps it (docs/demo.md says to review it)."""
    config = load_scene("particles")
    original = config.source.read_text()
    text = scene_text(apply_sets(config, ["particles.integrator=rk4"]), config.source, original)
    assert _diff(original, text) == ['- integrator = "rk2"             # midpoint',
                                     '+ integrator = "rk4"             # midpoint']


def test_a_value_grown_past_the_comment_column_keeps_two_spaces(tmp_path: Path) -> None:
    config = load_scene("sky")
    original = config.source.read_text()
    changed = apply_sets(config, ["sky.zenith=[0.123456, 0.234567, 0.345678]"])
    added = [d for d in _diff(original, scene_text(changed, config.source, original))
             if d.startswith("+ ")]
    assert len(added) == 1 and added[0].startswith(
        "+ zenith = [0.123456, 0.234567, 0.345678]  # "), added


def test_keys_at_their_defaults_are_not_written_in(tmp_path: Path) -> None:
    """A changed fire unit: its other keys stay as written (no ``on_ground = false``,
    ``rotation``, ``intensity``, ``time_offset`` added); a new entry carries only the keys not
    at their defaults."""
    config = load_scene("fire_campfire")
    original = config.source.read_text()
    units = config.fire.units
    changed = config.with_pass("fire", dataclasses.replace(
        config.fire, units=(dataclasses.replace(units[0], size=1.6), *units[1:], units[0])))
    text = scene_text(changed, config.source, original)
    diff = _diff(original, text)
    assert "- size = 1.5" in diff and "+ size = 1.6" in diff
    for word in ("on_ground", "intensity = 1.0", "time_offset = 0.0", "rotation = [0.0, 0.0"):
        assert text.count(word) == original.count(word), word
    assert text.count("[[fire.units]]") == 5
    assert _same(parse_scene(text, config.source, config.specs), changed)


@pytest.mark.parametrize("noise", [
    "noise = {scale = 0.05, weights = [1.0, 0.5]}   # inline",
    "noise.scale = 0.05   # dotted\nnoise.weights = [1.0, 0.5]",
])
def test_an_inline_or_dotted_table_is_edited_in_its_own_form(noise: str, tmp_path: Path
                                                             ) -> None:
    base = load_scene("fire_candle").source.read_text()
    table = base[base.index("[fire.noise]"):base.index("[[fire.units]]")]
    original = base.replace(table, "").replace("[fire]\n", f"[fire]\n{noise}\n")
    path = tmp_path / "candle.toml"
    path.write_text(original)
    config = load_scene(str(path))
    changed = apply_sets(config, ["fire.noise.scale=0.07"])
    text = scene_text(changed, path, original)
    assert _diff(original, text) == [f"- {noise.splitlines()[0]}",
                                     f"+ {noise.splitlines()[0].replace('0.05', '0.07')}"]
