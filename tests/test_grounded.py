"""Nothing floats: every bundled scene's grounded solids and fire units against the ground's
float64 twin (noisefx.passes.ground), sampled more finely than the placement samples it.

The rules:

- a solid with ``on_ground`` keeps its centre ``y`` above the ground at its (x, z); wherever
  the vertical through a point of its footprint meets it, the lowest solid point on that
  vertical (the solid or its plinth) is at or under the twin's ground there (no tolerance:
  a plinth reaches ``PLINTH_SINK`` = 0.5 m under the lowest ground the placement sampled);
- a fire unit with ``on_ground`` stands on the lowest ground under its base: with its written
  ``y`` taken off, no point of its base disc (radius ``width x size``, turned by its
  rotation) is more than 1 cm above the ground under it, and one is within 1 cm of it. The
  1 cm: the placement samples the base every 0.1 m, the check every 0.02 m; a dip the coarse
  grid misses is about curvature x (0.05 m)^2 / 2 deep (measured: 0.96 mm at most, showcase_far).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from noisefx.effects.fire.fire import grounded_units
from noisefx.passes.ground import disc_offsets
from noisefx.passes.solids import (
    PLINTH_SINK,
    Solid,
    footprint,
    local_ray,
    ray_hits,
    solid_arrays,
    to_local,
)
from noisefx.passes.transform import rotation_matrix
from noisefx.scene.loader import bundled_scenes, load_scene
from noisefx.scene.services import scene_services
from tests.frames import hosted
from tests.scenes import write_scene

UNIT_TOLERANCE = 0.01      # metres: see the module docstring


def _written_solids(config: Any) -> list[Solid]:
    return [s for name, settings in config.passes.items()
            for s in config.spec(name).solids_of(settings) if s.on_ground]


def _air_under(solid: Solid, scene_solids: Any, ground: Any, samples: int = 4000) -> np.ndarray:
    """(ground minus the lowest point of the scene's solids) over seeded random points of
    ``solid``'s footprint (placed, its plinth left out) and its rectangle's corners: negative
    where something floats."""
    f = footprint(solid)
    rng = np.random.default_rng(25)
    uv = np.concatenate([rng.uniform(-1.0, 1.0, (samples, 2)),
                         [(-1, -1), (-1, 1), (1, -1), (1, 1)]]) * f.half * (1.0 - 1e-9)
    yaw = np.radians(f.yaw)
    ex, ez = np.array([np.cos(yaw), -np.sin(yaw)]), np.array([np.sin(yaw), np.cos(yaw)])
    xz = np.asarray(solid.center)[[0, 2]] + uv[:, :1] * ex + uv[:, 1:] * ez
    g = ground.height(xz)
    a = solid_arrays([solid])
    below = np.column_stack([xz[:, 0], g - 100.0, xz[:, 1]])
    up = np.broadcast_to(np.array([0.0, 1.0, 0.0]), below.shape)
    near, _ = local_ray(int(a.shape[0]), a.params[0], to_local(a, 0, below), up @ a.axes[0])
    inside = np.isfinite(near)                     # the vertical meets the solid itself
    lowest = np.array([float(ray_hits(scene_solids, p, (0.0, 1.0, 0.0))[0]) for p in below])
    return (g - (below[:, 1] + lowest))[inside]


def _scenes_with(kind: str) -> list[str]:
    out = []
    for name in bundled_scenes():
        config = load_scene(name)
        if kind == "solids" and _written_solids(config):
            out.append(name)
        if kind == "units" and "fire" in config.passes and any(
                u.on_ground for u in config.fire.drawn):
            out.append(name)
    return out


def test_bundled_scenes_have_grounded_solids_and_units_to_check() -> None:
    assert "showcase_far" in _scenes_with("solids")
    assert {"showcase", "showcase_far"} <= set(_scenes_with("units"))


@pytest.mark.parametrize("name", _scenes_with("solids"))
def test_no_grounded_solid_of_a_bundled_scene_floats(name: str) -> None:
    """Before the plinths: showcase_far's house had 3.06 m of air under its lowest corner."""
    config = load_scene(name)
    services = scene_services(config)
    for w in _written_solids(config):
        x, y, z = w.center
        placed = Solid(**{**w.__dict__, "center": (x, y + float(services.ground.height((x, z))[0]),
                                                   z), "on_ground": False})
        air = _air_under(placed, services.solids, services.ground)
        assert air.size > 100, (name, w)
        assert air.min() >= 0.0, (name, w, float(air.min()))


@pytest.mark.parametrize("name", _scenes_with("units"))
def test_every_grounded_fire_unit_of_a_bundled_scene_stands_on_the_lowest_ground(
        name: str) -> None:
    """Before: each unit stood on the ground at its centre; under showcase_far's larger units
    the ground runs 1.9 m below that."""
    config = load_scene(name)
    ground = scene_services(config).ground
    written = config.fire.drawn
    for w, u in zip(written, grounded_units(written, ground), strict=True):
        if not w.on_ground:
            assert u == w
            continue
        base = disc_offsets(w.radius, rotation_matrix(w.rotation), step=0.02)
        xz = base[:, [0, 2]] + np.asarray(w.position)[[0, 2]]
        lift = u.position[1] - w.position[1]                  # the written y taken off
        gap = ground.height(xz) - (lift + base[:, 1])          # ground minus base point
        assert gap.min() >= -UNIT_TOLERANCE, (name, w.position, float(gap.min()))
        assert gap.min() <= UNIT_TOLERANCE, (name, w.position, float(gap.min()))


SLOPE = """
[render]
size = [64, 64]
seed = 7
[camera]
position = [{x}, 60.0, {cz}]
target = [{x}, 0.0, {z}]
far = 400.0
[landscape]
extent = 512.0
patch_size = 16.0
height_scale = 40.0
octaves = 9.0
[[occluders]]
shape = "{shape}"
center = [{x}, 1.0, {z}]
radius = 0.6
on_ground = true
{extra}"""
CAPSULE = "length = 1.5\nrotation = [0.0, 30.0, 20.0]\n"


def _steep(tmp_path: Path) -> tuple[float, float]:
    probe = load_scene(str(write_scene(tmp_path, SLOPE.format(x=0.0, z=0.0, cz=30.0,
                                                              shape="sphere", extra=""))))
    ground = scene_services(probe).ground
    xs = np.linspace(-40.0, 40.0, 41)
    pts = np.array([(x, z) for x in xs for z in xs])
    return tuple(pts[int(np.argmin(ground.normal(pts)[:, 1]))])


@pytest.mark.parametrize("shape", ["sphere", "capsule"])
def test_a_solid_on_a_slope_stands_on_a_plinth_of_its_footprint(ctx: Any, tmp_path: Path,
                                                                shape: str) -> None:
    """A ball (a capsule, tilted) 1 m up a slope of more than 14 degrees: it keeps its centre
    1 m above the ground at its (x, z) and stands on a box of its colour under its lowest
    point, reaching PLINTH_SINK under the lowest ground of its footprint; the occluders pass
    draws the solids the services offer."""
    x, z = _steep(tmp_path)
    text = SLOPE.format(x=x, z=z, cz=z + 30.0, shape=shape,
                        extra=CAPSULE if shape == "capsule" else "")
    config = load_scene(str(write_scene(tmp_path, text)))
    services = scene_services(config)
    solid, plinth = services.solids
    h = float(services.ground.height((x, z))[0])
    assert solid.center == (x, 1.0 + h, z) and not solid.on_ground
    assert plinth.shape == "box" and plinth.color == solid.color
    f = footprint(solid)
    top = plinth.center[1] + plinth.size[1] / 2.0
    assert top == pytest.approx(float(np.nanmin(f.bottom)), abs=1e-9)   # under its lowest point
    low = float(services.ground.height(f.xz).min())
    assert plinth.center[1] - plinth.size[1] / 2.0 == pytest.approx(low - PLINTH_SINK, abs=1e-9)
    assert _air_under(solid, services.solids, services.ground).min() >= 0.0
    with hosted(ctx, config) as host:
        drawn = next(p for spec, p, _ in host.passes if spec.name == "occluders").solids
        assert np.array_equal(drawn.center, solid_arrays(services.solids).center)


CONTACT_POSE_TIME = 5.0       # the showcase's frame 150: the camera 8.9 m from the campfire


def _rendered_ground_error(ctx: Any, max_level: int, *sets: str,
                           size: tuple[int, int] = (320, 180)) -> np.ndarray:
    """|rendered terrain - twin| (metres) at the pixels within 1.5 m (in x, z) of the showcase
    campfire's base, at 320 x 180 from the camera's pose at frame 150 (a static pose: frame 0,
    no particle steps; the fire and particles write no depth)."""
    import dataclasses

    from noisefx.scene.overrides import apply_sets, with_overrides
    from noisefx.study.depthview import ViewInfo, surface_points

    config = apply_sets(with_overrides(load_scene("showcase"), size=size),
                        [f"landscape.max_level={max_level}", *sets])
    position, target, _, fov = config.camera.at(CONTACT_POSE_TIME)
    config = dataclasses.replace(config, camera=dataclasses.replace(
        config.camera, path=(), position=tuple(position), target=tuple(target), fov=fov))
    ground = scene_services(config).ground
    with hosted(ctx, config) as host:
        (unit,) = next(p for spec, p, _ in host.passes if spec.name == "fire").units
        host.frame(0)
        state = host.camera_at(0.0)
        inputs = host.inputs(0, 0.0, state)
        view = ViewInfo(host.size, inputs.camera_position, inputs.view_relative,
                        inputs.projection, state.near, state.far, host.depth)
        points = surface_points(host.targets.read_depth(), view).reshape(-1, 3) + view.camera
    points = points[np.isfinite(points).all(axis=1)]
    near = np.hypot(points[:, 0] - unit.position[0], points[:, 2] - unit.position[2]) <= 1.5
    assert near.sum() > 1000                 # the ground around the fire fills the view
    return np.abs(points[near, 1] - ground.height(points[near][:, [0, 2]]))


def test_the_rendered_ground_around_the_showcase_campfire_against_the_twin(ctx: Any) -> None:
    """The figure docs/architecture.md states ("The ground"): the rendered terrain within
    1.5 m of the campfire is 3.1 cm (median) to 14.4 cm (max) off the full-octave twin, on
    the rings as on the grid (3.1 / 14.4 cm with ``layout = "grid"``; 2.3 / 10.4 cm when
    first measured, before later changes to the showcase's camera and smoke). Measured the
    same at 640 x 360 and 1280 x 720 (3.2 / 14.3, 3.2 / 14.4 cm), and with
    ``landscape.octave_lod = false`` (the octaves are all there this close): the error is the
    tessellation's cap, ``max_level = 32`` on 32 m patches, triangles no shorter than 1 m
    whatever the resolution. With ``max_level = 64``: 1.3 / 5.7 cm (asserted: smaller). Farther
    off, where the level is below the cap, the triangles grow with distance and with
    ``target_px`` / resolution, and the octave LOD drops the fine octaves: more error."""
    capped = _rendered_ground_error(ctx, 32)
    print(f"max_level 32: median {np.median(capped):.4f} m, max {capped.max():.4f} m")
    assert 0.01 < np.median(capped) < 0.04 and capped.max() < 0.15
    finer = _rendered_ground_error(ctx, 64)
    print(f"max_level 64: median {np.median(finer):.4f} m, max {finer.max():.4f} m")
    assert np.median(finer) < 0.6 * np.median(capped) and finer.max() < 0.7 * capped.max()


def test_plinths_beyond_the_solids_limit_are_one_line(tmp_path: Path) -> None:
    """16 grounded balls 1 m up the slope (the most a scene may write) need 16 plinths: a
    scene error that says the plinths count, on one line."""
    from noisefx.schema.kinds import SceneError

    x, z = _steep(tmp_path)
    head, ball = SLOPE.format(x=x, z=z, cz=z + 30.0, shape="sphere", extra="").split(
        "[[occluders]]")
    config = load_scene(str(write_scene(tmp_path, head + ("[[occluders]]" + ball) * 16)))
    with pytest.raises(SceneError) as info:
        scene_services(config)
    message = str(info.value)
    assert "32 solids" in message and "plinths" in message and "\n" not in message
