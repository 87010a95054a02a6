"""The ground service (noisefx.passes.ground): the landscape offers its height field, and fire
units, emitters and solids with ``on_ground`` stand on it, resolved in float64 at build; the
rendered terrain under a grounded fire unit is where the twin says; without a landscape the key
is a one-line scene error, and a scene without a landscape has no ground."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from noisefx.effects.fire.fire import grounded_units
from noisefx.effects.landscape.studies.error import true_heights
from noisefx.passes.spec import pass_seed
from noisefx.scene.loader import load_scene
from noisefx.scene.services import scene_services
from noisefx.schema.kinds import SceneError
from noisefx.study.depthview import ViewInfo, surface_points
from tests.frames import hosted
from tests.scenes import write_scene

LANDSCAPE = """
[render]
size = [96, 96]
seed = 7
[camera]
position = [{x}, {y}, {z}]
target = [{x}, {ty}, {tz}]
fov = 40.0
up = [0.0, 0.0, -1.0]
near = 0.05
far = 400.0
[landscape]
extent = 512.0
patch_size = 16.0
height_scale = 40.0
octaves = 9.0
target_px = 2.0
"""
FIRE = """
[fire]
[[fire.units]]
position = [{x}, 0.25, {z}]
size = 0.6
on_ground = true
"""
PARTICLES = """
[particles]
count = 2000
[[particles.emitters]]
shape = "point"
center = [{x}, 0.5, {z}]
rate = 100.0
on_ground = true
[[occluders]]
shape = "sphere"
center = [{x}, 1.0, {z}]
radius = 0.3
on_ground = true
"""


def _steep_point(config: Any) -> tuple[float, float]:
    """The steepest of a grid of points near the origin (a slope, not a flat top)."""
    ground = scene_services(config).ground
    xs = np.linspace(-40.0, 40.0, 41)
    pts = np.array([(x, z) for x in xs for z in xs])
    normals = ground.normal(pts)
    return tuple(pts[int(np.argmin(normals[:, 1]))])


def _scene(tmp_path: Path, extra: str, at: tuple[float, float] | None = None) -> Any:
    x, z = at or (0.0, 0.0)
    base = LANDSCAPE.format(x=x, y=60.0, z=z + 0.01, ty=0.0, tz=z)
    config = load_scene(str(write_scene(tmp_path, base + extra.format(x=x, z=z))))
    return config


def test_the_ground_is_the_landscape_twin_and_the_rest_stands_on_it(tmp_path: Path) -> None:
    probe = _scene(tmp_path, "")
    x, z = _steep_point(probe)
    config = _scene(tmp_path, FIRE + PARTICLES, (x, z))
    services = scene_services(config)
    seed = pass_seed(config.render.seed, "landscape")
    h = float(true_heights(np.array([[x, z]]), config.landscape, seed)[0])
    assert services.ground.height((x, z))[0] == h
    assert services.ground.normal((x, z))[0, 1] < 0.97         # a slope: more than 14 degrees
    solid = services.solids[0]          # then its plinth (tests/test_grounded.py)
    assert solid.center == (x, 1.0 + h, z) and not solid.on_ground


def test_a_grounded_fire_stands_on_the_rendered_slope(ctx: Any, tmp_path: Path) -> None:
    """The unit's base is on the twin's lowest ground under it (float64), and the terrain
    rendered around it (looked at from 3 m above, 2 px triangles) is the twin's: every pixel
    of the 9x9 block at the centre sits within 1 cm of the twin's height at its own (x, z)
    (measured: 1.1 mm at most, the tessellation's flat triangles and the depth's precision)."""
    x, z = _steep_point(_scene(tmp_path, ""))
    config = _scene(tmp_path, FIRE, (x, z))
    seed = pass_seed(config.render.seed, "landscape")
    h = float(true_heights(np.array([[x, z]]), config.landscape, seed)[0])
    base = FIRE.format(x=x, z=z)
    assert "on_ground = true" in base
    camera = LANDSCAPE.format(x=x, y=h + 3.0, z=z + 0.01, ty=h, tz=z)
    config = load_scene(str(write_scene(tmp_path, camera + FIRE.format(x=x, z=z)
                                        .replace("size = 0.6", "size = 0.0"), "down.toml")))
    with hosted(ctx, config) as host:
        fire = next(p for spec, p, _ in host.passes if spec.name == "fire")
        assert fire.settings.units[0].position == (x, 0.25, z)          # as written
        host.frame(0)
        depth = host.targets.read_depth()
        state = host.camera_at(0.0)
        inputs = host.inputs(0, 0.0, state)
        view = ViewInfo(host.size, inputs.camera_position, inputs.view_relative,
                        inputs.projection, state.near, state.far, host.depth)
        w, hgt = host.size
        block = surface_points(depth, view)[hgt // 2 - 4:hgt // 2 + 5, w // 2 - 4:w // 2 + 5]
        world = block.reshape(-1, 3) + view.camera
    twin = true_heights(world[:, [0, 2]], config.landscape, seed)
    assert np.abs(world[:, 1] - twin).max() < 0.01
    assert np.abs(world[:, [0, 2]] - (x, z)).max() < 0.2          # around the unit's base
    grounded = _scene(tmp_path, FIRE, (x, z))
    with hosted(ctx, grounded) as host:
        fire = next(p for spec, p, _ in host.passes if spec.name == "fire")
        assert fire.units == list(grounded_units(grounded.fire.drawn,
                                                 scene_services(grounded).ground))
        assert fire.units[0].position[1] - 0.25 <= h              # on the lowest ground


@pytest.mark.parametrize("extra, key", [
    (FIRE, "fire.units[0].on_ground"),
    (PARTICLES.split("[[occluders]]")[0], "particles.emitters[0].on_ground"),
    ("[[occluders]]\non_ground = true\n", "occluders[0].on_ground"),
])
def test_on_ground_without_a_landscape_is_one_line(extra: str, key: str,
                                                   tmp_path: Path) -> None:
    path = write_scene(tmp_path, extra.format(x=0.0, z=0.0))
    with pytest.raises(SceneError) as info:
        load_scene(str(path))
    message = str(info.value)
    assert key in message and "[landscape]" in message and "\n" not in message


def test_a_scene_without_a_landscape_has_no_ground() -> None:
    assert scene_services(load_scene("fire_campfire")).ground is None
    assert scene_services(load_scene("landscape")).ground is not None
