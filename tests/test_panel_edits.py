"""What a panel edit does to the scene (``noisefx.demo.edits``, ``noisefx.demo.rebuild``): the
same validation and result as ``--set``, arrays of tables edited entry by entry within their
limits, optional keys set and unset, the clamp of every control, and the host rebuilt on the
new config showing exactly what a fresh one shows (simulations replayed)."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from noisefx.demo import edits
from noisefx.demo.rebuild import apply_change
from noisefx.demo.widgets import Widget, clamp, panel_widgets, start_value
from noisefx.scene.loader import load_scene
from noisefx.scene.overrides import apply_sets, with_overrides
from noisefx.scene.registry import BUILTIN
from noisefx.schema.kinds import SceneError
from tests import fixture_passes
from tests.frames import hosted
from tests.scenes import expect_scene_error

COUNTER = Path(__file__).parent / "scenes" / "test_counter.toml"
SPECS = BUILTIN + fixture_passes.SPECS


def test_an_edit_is_the_same_config_as_the_same_set() -> None:
    config = load_scene("sky")
    assert edits.edit(config, ("sky", "sun_size"), 3.0) == apply_sets(config, ["sky.sun_size=3.0"])
    assert edits.edit(config, ("sky", "zenith"), [0.1, 0.2, 0.3]) == apply_sets(
        config, ["sky.zenith=[0.1, 0.2, 0.3]"])


def test_an_edit_is_validated_like_the_file() -> None:
    config = load_scene("sky")
    err = expect_scene_error(lambda: edits.edit(config, ("sky", "sun_size"), 30.0),
                             "sky.sun_size")
    assert str(err) == "panel: sky.sun_size = 30.0: a finite number in 0.05..20"
    landscape = load_scene("landscape")        # a rule between keys: min_octaves <= octaves
    expect_scene_error(lambda: edits.edit(landscape, ("landscape", "min_octaves"), 15.0),
                       "landscape.min_octaves")


def test_entries_of_an_array_of_tables() -> None:
    config = load_scene("particles_fire")
    units = config.fire.units
    bigger = edits.edit(config, ("fire", "units", 0, "size"), 2.5)
    assert bigger.fire.units[0] == dataclasses.replace(units[0], size=2.5)
    assert bigger.fire.units[1:] == units[1:] and bigger.particles == config.particles
    expect_scene_error(lambda: edits.edit(config, ("fire", "units", 0, "size"), -1.0),
                       "fire.units[0].size")
    # [[occluders]] is the section itself
    solids = config.occluders.solids
    moved = edits.edit(config, ("occluders", 1, "radius"), 0.2)
    assert moved.occluders.solids == (solids[0], dataclasses.replace(solids[1], radius=0.2),
                                      *solids[2:])
    added = edits.add_entry(config, ("particles", "emitters"))
    assert added.particles.emitters[:-1] == config.particles.emitters
    assert added.particles.emitters[-1] == type(config.particles.emitters[0])()   # defaults
    removed = edits.remove_entry(added, ("particles", "emitters"), 0)
    assert removed.particles.emitters == added.particles.emitters[1:]


def test_a_shape_change_drops_the_keys_the_new_shape_does_not_use() -> None:
    """The panel writes an entry with the keys its shape uses (a file may not write the
    others: ``UsedBy``), shows controls only for those, and a change of shape drops the keys
    the new shape does not use; setting one of those is the file's one-line error."""
    config = load_scene("particles_fire")
    box = config.occluders.solids[0]
    assert box.shape == "box"
    ball = edits.edit(config, ("occluders", 0, "shape"), "sphere")
    assert ball.occluders.solids[0] == dataclasses.replace(
        type(box)(), shape="sphere", center=box.center, color=box.color)
    assert ball.occluders.solids[1:] == config.occluders.solids[1:]
    err = expect_scene_error(lambda: edits.edit(ball, ("occluders", 0, "length"), 2.0),
                             "occluders[0].length")
    assert err.allowed == 'not used by shape "sphere"'
    texts = {w.text for w in panel_widgets(ball)}
    assert "occluders[0].radius" in texts and "occluders[0].size" not in texts
    assert "occluders[1].length" in texts                  # the capsule keeps its own
    assert "particles.emitters[1].normal" not in texts     # a sphere emitter: no normal
    back = edits.edit(ball, ("occluders", 0, "shape"), "box")
    assert back.occluders.solids[0].size == type(box)().size     # dropped, not remembered


def test_entries_stay_within_their_limits() -> None:
    config = load_scene("particles")
    while len(config.particles.emitters) > 1:
        config = edits.remove_entry(config, ("particles", "emitters"), 0)
    with pytest.raises(SceneError, match=r"1 to 8 .*emitters"):      # the rule: at least one
        edits.remove_entry(config, ("particles", "emitters"), 0)
    widget = next(w for w in panel_widgets(load_scene("occluders")) if w.text == "occluders")
    assert widget.control == "entries" and widget.count == (0, 16)  # add stops at 16 (most)


def test_optional_keys_set_and_unset() -> None:
    config = load_scene("landscape")
    widget = next(w for w in panel_widgets(config) if w.text == "landscape.fog_distance")
    assert widget.optional and widget.value is None
    first = start_value(widget)
    foggy = edits.edit(config, widget.key, first)
    assert foggy.landscape.fog_distance == first > 0
    assert edits.edit(foggy, widget.key, None) == config        # back to the default


def test_choices_offered_are_those_the_table_accepts() -> None:
    config = load_scene("landscape")
    offered = edits.allowed_choices(config, ("landscape", "noise", "function"),
                                    ("simplex3", "fbm2", "turbulence2", "perlin2"))
    assert offered == ("fbm2", "turbulence2")        # landscape's noise table offers these


def widget_of(config, text: str) -> Widget:
    return next(w for w in panel_widgets(config) if w.text == text)


def test_the_clamp_keeps_every_control_in_range() -> None:
    particles = load_scene("particles_fire")
    relaxation = widget_of(particles, "particles.fluid.relaxation")    # 1..1.95
    assert clamp(relaxation, np.float32(1.95)) == 1.95                  # float32 above 1.95
    assert clamp(relaxation, 7.0) == 1.95 and clamp(relaxation, -3.0) == 1.0
    assert clamp(relaxation, math.nan) == 1.0
    rate = widget_of(particles, "particles.emitters[0].rate")          # (0, 1e9]: open at 0
    assert clamp(rate, 0.0) == rate.lo > 0
    count = widget_of(particles, "particles.count")                    # 1..2e6
    assert clamp(count, 2.6) == 3 and clamp(count, 1e12) == 2_000_000
    colour = widget_of(particles, "sky.zenith")
    assert clamp(colour, [1.5, -0.5, 0.25]) == [1.0, 0.0, 0.25]
    weights = widget_of(particles, "fire.noise.weights")               # -16..16, 1..16 long
    assert clamp(weights, [100.0] * 20) == [16.0] * 16
    combo = widget_of(particles, "particles.integrator")
    assert clamp(combo, "rk9") == combo.value
    # every widget's clamp of a value far out of range passes the schema
    for w in panel_widgets(particles):
        if w.control in ("slider", "slider_log", "drag", "slider_int", "drag_int"):
            for far in (-1e30, 1e30):
                edits.edit(particles, w.key, clamp(w, far))


def test_the_rebuilt_host_shows_what_a_fresh_one_shows(ctx) -> None:
    """A change applied while frame 9 of a simulation is shown: the pass is built again in
    place (a key of a pass with a simulation resimulates), replays to frame 9 and renders
    exactly what a fresh host on the new config renders."""
    config = with_overrides(load_scene(COUNTER, SPECS), size=(128, 72))
    changed = edits.edit(config, ("test_counter", "cells"), 30)
    with hosted(ctx, config) as old:
        old.frame(9)
        before = old.read_rgb()
        host = apply_change(old, changed)
        assert host is old                                # the same host, one pass rebuilt
        assert host.stepper.step is None                  # its simulation starts over
        host.frame(9)
        shown = host.read_rgb()
    with hosted(ctx, changed) as fresh:
        fresh.frame(9)
        expected = fresh.read_rgb()
    assert np.array_equal(shown, expected)
    assert not np.array_equal(shown, before)
