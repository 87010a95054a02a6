"""Golden images of the fire presets (fire_campfire's is rendered for every built-in pass by
tests/test_host.py) and of a unit cut by occluders, adaptive and fixed stepping."""

from __future__ import annotations

import pytest

from noisefx.testing import Golden
from tests.scenes import render_golden_frame


@pytest.mark.parametrize("name, scene, sets", [
    ("fire_match", "fire_match", ()),
    ("fire_candle", "fire_candle", ()),
    ("fire_house", "fire_house", ()),
    ("fire_occluder", "fire_occluder", ()),
    ("fire_occluder_fixed", "fire_occluder", ("fire.adaptive=false",)),
    ("fire_campfire_full", "fire_campfire", ('fire.resolution="full"',)),
])
@pytest.mark.gl41
def test_fire_golden(ctx, golden: Golden, name, scene, sets) -> None:
    golden(name, render_golden_frame(ctx, scene, sets))
