"""The showcase (``assets/scenes/showcase.toml``): the landscape, the fire and the particles in
one world. Its golden; the fire and the emitters stand on the terrain (placed through the
ground service); frame N alone equals frame N after frames 0..N-1 (the particles' simulation,
every pass composed)."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from noisefx.effects.fire.fire import grounded_units
from noisefx.scene.loader import DEFAULT_SCENE, load_scene
from noisefx.scene.overrides import apply_sets, with_overrides
from noisefx.scene.services import scene_services
from noisefx.testing import Golden
from tests.frames import hosted
from tests.scenes import render_golden_frame


@pytest.mark.gl41
def test_showcase_golden(ctx: Any, golden: Golden) -> None:
    golden("showcase", render_golden_frame(ctx, "showcase"))


@pytest.mark.gl41
def test_showcase_day_golden(ctx: Any, golden: Golden) -> None:
    """The showcase by day: the same hillside, fire and smoke under a morning sun, soft
    shadows and aerial perspective on."""
    golden("showcase_day", render_golden_frame(ctx, "showcase_day"))


def test_showcase_day_is_the_dusk_showcase_in_daylight() -> None:
    """The same terrain, camera, fire and emitters as the dusk scene: only the light, the sky,
    the landscape's colours, shadows and haze, and the smoke's brightness differ."""
    dusk, day = load_scene("showcase"), load_scene("showcase_day")
    assert day.camera == dusk.camera and day.passes["fire"] == dusk.passes["fire"]
    land_dusk, land_day = dusk.passes["landscape"], day.passes["landscape"]
    assert land_day.noise == land_dusk.noise and land_day.extent == land_dusk.extent
    assert day.particles.emitters == dusk.particles.emitters
    assert land_day.shadows.on and land_day.aerial.on
    assert day.light.direction[1] > 0.2 and day.light.intensity > dusk.light.intensity


def test_the_showcase_is_the_default_scene() -> None:
    assert DEFAULT_SCENE == "showcase"


def test_the_fire_and_the_emitters_stand_on_the_terrain(ctx: Any) -> None:
    """The campfire on the lowest ground under its base (tests/test_grounded.py checks the
    rule), the emitters above the ground at their centres."""
    config = with_overrides(load_scene("showcase"), size=(64, 36))
    ground = scene_services(config).ground
    with hosted(ctx, config) as host:
        passes = {spec.name: p for spec, p, _ in host.passes}
        (unit,) = passes["fire"].units
        assert (unit,) == grounded_units(config.fire.drawn, ground)
        x, y, z = unit.position
        assert y < float(ground.height((x, z))[0])                # the slope falls away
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


@pytest.mark.gl41
def test_showcase_far_golden(ctx: Any, golden: Golden) -> None:
    """The flight's last view: the house burning on the ridge, its smoke, the rings' terrain
    to the fogged horizon (235 simulation steps replayed)."""
    golden("showcase_far", render_golden_frame(ctx, "showcase_far", frame=FAR_FRAME))


def test_showcase_far_sees_32_km_on_the_rings() -> None:
    """Its terrain square reaches past the fog's end in every direction, on rings."""
    land = load_scene("showcase_far").passes["landscape"]
    assert land.layout == "rings"
    assert land.fog_end >= 30000.0
    assert land.ring_patches * land.patch_size * 2 ** (land.rings - 1) / 2 >= land.fog_end


def test_showcase_far_shows_its_fire_within_the_first_second(ctx: Any) -> None:
    """At 0.5 s (frame 15, 320 x 180) the house's fire covers at least 100 pixels: those that
    change when the fire is not drawn (its lights kept). Measured: 193. Before, the flight
    opened 2.6 km out and the fire was a 1-2 px speck for 5 s (0 pixels 8 levels off)."""
    config = with_overrides(load_scene("showcase_far"), size=(320, 180))
    with hosted(ctx, config) as host:
        host.frame(15)
        image = host.read_rgb()
        assert _in_view(host, 15, image, "fire") >= 100


def test_showcase_far_flies_above_the_ground() -> None:
    """Every frame's camera (30 fps over the path) at least 20 m above the ground's twin
    (measured: 66.6 m, by the house at 8 s)."""
    config = load_scene("showcase_far")
    ground = scene_services(config).ground
    cam = config.camera
    times = np.arange(0.0, cam.duration + 1e-9, 1.0 / config.render.fps)
    eyes = np.array([cam.at(float(t))[0] for t in times])
    clearance = eyes[:, 1] - ground.height(eyes[:, [0, 2]])
    assert clearance.min() >= 20.0, float(clearance.min())


# A common period of every noise the showcase uses, with hash back-end 2 (mod 289): the
# landscape's 2D simplex (scale 1600 m), the fire's 4D simplex turbulence (0.35 m) and the
# vortex's cube-lattice flow noise (0.5 m). Along (1, 0, -1) a shift of 289 k lattice units is
# a period of a simplex lattice (the skew cancels) and of a cube lattice; 289 x lcm(1600, 0.35,
# 0.5) m = 289 x 11 200 m, times 8: 25 894 400 m on x and z (3.66e7 m away), also a whole number
# of the landscape's coarsest ring step (2^4 patches of 32 m: the rings' centres snap to it,
# so the shifted terrain is tessellated the same; 3 x 289 x 11 200 m was a whole number of
# patches but not of ring steps) and of every octave's lattice (lacunarity 2).
PERIOD_SHIFT = np.array([25_894_400.0, 0.0, -25_894_400.0])
HASH2 = ("landscape.noise.hash=2", "fire.noise.hash=2", "particles.vortex.hash=2",
         # the lights' flicker is the fire turbulence's float64 twin, which clamps octave
         # coordinates at NOISE_MAX_COORD (2^28 lattice units: 0.35 m x 2^28 / 2^k for
         # octave k), so 3.66e7 m out its higher octaves freeze (0.180 against 0.299 here):
         # a limit of the twin, not of the GPU's far-origin path this test is about
         "fire.flicker=0.0")
FIRE_PIXELS = 20        # of 256 x 144 at frame 45, in both frames (measured: 51)
SMOKE_PIXELS = 40       # (measured: 121; 0 and 0 with the camera under the ground)


def _moved(p: Any, shift: Any) -> tuple[float, ...]:
    return tuple(float(v) for v in np.asarray(p, dtype=np.float64) + shift)


def _camera_moved(config: Any, shift: Any) -> Any:
    """``config`` with its camera (static pose and path) and the particles' origin moved."""
    import dataclasses

    cam = config.camera
    path = tuple(dataclasses.replace(k, position=_moved(k.position, shift),
                                     target=_moved(k.target, shift)) for k in cam.path)
    camera = dataclasses.replace(cam, position=_moved(cam.position, shift),
                                 target=_moved(cam.target, shift), path=path)
    parts = dataclasses.replace(config.particles, origin=_moved(config.particles.origin, shift))
    return dataclasses.replace(config, camera=camera).with_pass("particles", parts)


def _shifted(config: Any, shift: np.ndarray) -> Any:
    import dataclasses

    config = _camera_moved(config, shift)
    fire = config.fire
    units = tuple(dataclasses.replace(u, position=_moved(u.position, shift)) for u in fire.units)
    parts = config.particles
    emitters = tuple(dataclasses.replace(e, center=_moved(e.center, shift))
                     for e in parts.emitters)
    return (config.with_pass("fire", dataclasses.replace(fire, units=units))
            .with_pass("particles", dataclasses.replace(parts, emitters=emitters)))


def _hash2_showcase() -> Any:
    """The showcase with hash 2 everywhere at the golden size, its camera and particles'
    origin raised by the ground's change (hash 2's terrain is 95.6 m higher at the fire,
    115 m before the octaves' shifts: the camera path's absolute heights would put the camera
    under the ground at frame 45, looking at the terrain's underside, no fire, no smoke)."""
    from tests.scenes import GOLDEN_SIZE

    plain = apply_sets(load_scene("showcase"), [f"render.size=[{GOLDEN_SIZE[0]}, "
                                                f"{GOLDEN_SIZE[1]}]"])
    hashed = apply_sets(plain, list(HASH2))
    x, _, z = plain.fire.units[0].position
    low, high = scene_services(plain).ground, scene_services(hashed).ground
    rise = float(high.height((x, z))[0] - low.height((x, z))[0])
    assert rise > 50.0                       # the change the test is about (95.6 m measured)
    # the camera as high above the new ground as above the old all along its path (at least):
    # the rise under the eye is up to 101.3 m where the path crosses higher new ground
    eyes = [plain.camera.at(t)[0] for t in np.linspace(0.0, plain.camera.path[-1].time, 57)]
    under = max(float(high.height((e[0], e[2]))[0] - low.height((e[0], e[2]))[0])
                for e in eyes)
    return _camera_moved(hashed, np.array([0.0, max(rise, under), 0.0]))


def _in_view(host: Any, index: int, image: np.ndarray, name: str) -> int:
    """Pixels of frame ``index`` just rendered (``image``) more than 8 levels off the same frame
    drawn without pass ``name`` (its simulation and its lights kept): how much of it shows."""
    p = next(p for spec, p, _ in host.passes if spec.name == name)
    p.render = lambda frame: None           # this instance only, for one frame
    try:
        host.frame(index)
        without = host.read_rgb()
    finally:
        del p.render
    return int((np.abs(image.astype(int) - without.astype(int)).max(axis=2) > 8).sum())


def test_the_showcase_shifted_by_a_common_period_renders_the_same(ctx: Any) -> None:
    """Hash 2 everywhere, the camera raised with the ground (:func:`_hash2_showcase`), the
    whole scene moved by PERIOD_SHIFT (3.66e7 m): frame 45 after 45 simulation steps equals
    the unshifted frame within the golden tolerance, the fire and the smoke in view in both
    (pixels that change when the fire or the particles are not drawn), and the fire and the
    emitters stand on the ground at the same heights (the float64 twin sees the same terrain).
    Measured: bit-identical (RMS 0; 3 x 289 x 11 200 m with the grid gave RMS 0.059, the lights'
    flicker then on); ground heights 1.2e-10 m apart.
    Before the camera followed the ground both frames showed the terrain's underside and fog
    (no fire or smoke pixel). The control: with the default pcg hash (no period) the same
    shift gives another terrain, fire and vortex. Before the ground's twin kept its octave
    coordinates in float64 the shifted fire stood 2 cm lower (float32 rounding 1e7 m out)."""
    from noisefx.testing import compare
    from tests.scenes import GOLDEN_FRAME

    base = _hash2_showcase()
    far = _shifted(base, PERIOD_SHIFT)
    assert far.camera.position[0] > 2.5e7
    land = base.passes["landscape"]
    step = land.patch_size * 2 ** land.rings if land.layout == "rings" else land.patch_size
    assert np.all(np.mod(PERIOD_SHIFT, step) == 0.0), step     # the same tessellation
    images, heights, shown = [], [], []
    for config in (base, far):
        with hosted(ctx, config) as host:
            passes = {spec.name: p for spec, p, _ in host.passes}
            heights.append([passes["fire"].units[0].position[1],
                            *(e.center[1] for e in passes["particles"].settings.emitters)])
            host.frame(GOLDEN_FRAME)
            images.append(host.read_rgb())
            shown.append({name: _in_view(host, GOLDEN_FRAME, images[-1], name)
                          for name in ("fire", "particles")})
    print("pixels in view", shown)
    for counts in shown:
        assert counts["fire"] >= FIRE_PIXELS and counts["particles"] >= SMOKE_PIXELS, shown
    assert np.allclose(heights[0], heights[1], rtol=0.0, atol=1e-6), heights
    result = compare(images[1], images[0])
    print(result.summary())
    assert result.ok, result.summary()
