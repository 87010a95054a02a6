"""The showcase (``assets/scenes/showcase.toml``): the landscape, the fire and the particles in
one world. Its golden; the fire and the emitters stand on the terrain (placed through the
ground service); frame N alone equals frame N after frames 0..N-1 (the particles' simulation,
every pass composed)."""

from __future__ import annotations

from typing import Any

import numpy as np

from noisefx.scene.loader import DEFAULT_SCENE, load_scene
from noisefx.scene.overrides import with_overrides
from noisefx.scene.services import scene_services
from tests.frames import hosted
from tests.golden import check_golden
from tests.scenes import render_golden_frame


def test_showcase_golden(ctx: Any, gl: Any, update_goldens: bool) -> None:
    check_golden("showcase", render_golden_frame(ctx, "showcase"), gl.renderer, update_goldens)


def test_the_showcase_is_the_default_scene() -> None:
    assert DEFAULT_SCENE == "showcase"


def test_the_fire_and_the_emitters_stand_on_the_terrain(ctx: Any) -> None:
    config = with_overrides(load_scene("showcase"), size=(64, 36))
    ground = scene_services(config).ground
    with hosted(ctx, config) as host:
        passes = {spec.name: p for spec, p, _ in host.passes}
        unit = passes["fire"].units[0]
        x, y, z = unit.position
        assert y == float(ground.height((x, z))[0])               # 0 m above the terrain
        for e, written in zip(passes["particles"].settings.emitters,
                              config.particles.emitters, strict=True):
            x, y, z = e.center
            assert y == written.center[1] + float(ground.height((x, z))[0])


def test_frame_n_alone_equals_frame_n_after_the_frames_before(ctx: Any) -> None:
    config = with_overrides(load_scene("showcase"), size=(64, 36))
    with hosted(ctx, config) as host:
        for i in range(9):
            host.frame(i)
        sequential = host.read_rgb()
    with hosted(ctx, config) as host:
        host.frame(8)
        alone = host.read_rgb()
    assert np.array_equal(sequential, alone)


FAR_FRAME = 235     # 7.8 s: by the house, the smoke up, the horizon 32 km behind it


def test_showcase_far_golden(ctx: Any, gl: Any, update_goldens: bool) -> None:
    """The flight's last view: the house burning on the ridge, its smoke, the rings' terrain
    to the fogged horizon (235 simulation steps replayed)."""
    check_golden("showcase_far", render_golden_frame(ctx, "showcase_far", frame=FAR_FRAME),
                 gl.renderer, update_goldens)


def test_showcase_far_sees_32_km_on_the_rings() -> None:
    """Its terrain square reaches past the fog's end in every direction, on rings."""
    land = load_scene("showcase_far").passes["landscape"]
    assert land.layout == "rings"
    assert land.fog_end >= 30000.0
    assert land.ring_patches * land.patch_size * 2 ** (land.rings - 1) / 2 >= land.fog_end
