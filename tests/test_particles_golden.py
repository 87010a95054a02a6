"""Golden images of the particles' second render path, the voxels (the sprites' golden is the
particles pass's, rendered for every built-in pass by tests/test_host.py), and of the smoke and
embers above a fire unit."""

from __future__ import annotations

import pytest

from noisefx.testing import Golden
from tests.scenes import render_golden_frame


@pytest.mark.parametrize("name, scene, sets", [
    ("particles_voxels", "particles", ('particles.render="voxels"',)),
    ("particles_fire", "particles_fire", ()),
])
@pytest.mark.gl41
def test_particles_golden(ctx, golden: Golden, name, scene, sets) -> None:
    golden(name, render_golden_frame(ctx, scene, sets))
