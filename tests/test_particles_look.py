"""The sprites' look over age and their light (the emitters' ``grow``, ``fade_in`` and
``albedo``: :mod:`noisefx.effects.particles.look`, ``glsl/particles/sprite.glsl``) against the
float64 twin (:mod:`noisefx.effects.particles.twin.sprite`), on both sprite paths.

The pools are hand-made and never stepped (the probe pass of ``tests/test_particles_splat.py``);
a second probe emits one point light, so a lit sprite sees the scene's point lights as it
would see the fire's. Black scenes without a sky: the HDR pixel is what the sprites added.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np
import pytest

from noisefx.effects.particles.limits import SPRITE_LIGHT_MAX
from noisefx.effects.particles.look import look_defines, sky_light
from noisefx.effects.particles.settings import ParticlesSettings
from noisefx.effects.particles.twin.sprite import (
    sprite_colors,
    sprite_image,
    sprite_light,
    sprite_sizes,
)
from noisefx.passes.api import BuildContext, FrameInputs, Pass
from noisefx.passes.lights import PointLight
from noisefx.passes.spec import PassSpec, Phase
from noisefx.scene.config import SceneConfig
from noisefx.scene.loader import parse_document
from tests.frames import hosted, read_hdr
from tests.pools import pool
from tests.scenes import scene_error
from tests.test_particles_splat import (
    CAMERA,
    SIZE,
    SOURCE,
    ProbePass,
    ProbeSettings,
    particles_settings,
    point_tolerance,
    probe,
)

LIGHT = PointLight((-1.05, -1.2, 0.0), (3.0, 1.5, 0.5), 0.2)     # world = simulation: origin 0
LIFE = 4.0


@dataclass(frozen=True)
class LampSettings:
    """No keys: the lamp is :data:`LIGHT`."""


class LampPass(Pass):
    """Draws nothing; emits :data:`LIGHT` as the fire emits its units' lights."""

    name = "lamp"

    def __init__(self, build: BuildContext, settings: LampSettings) -> None:
        pass

    def render(self, frame: FrameInputs) -> None:
        pass

    def lights(self, frame: FrameInputs) -> list[PointLight]:
        return [LIGHT]


def look_settings(count: int, sprites: str, diameter: float = 0.05, **emitter: Any
                  ) -> ParticlesSettings:
    """One emitter (the splat tests' first colour) with ``emitter``'s look keys; sprites of
    ``diameter`` metres (``particles.size``)."""
    s = particles_settings(count, sprites, size=diameter, brightness=1.0)
    return dataclasses.replace(s, emitters=(dataclasses.replace(s.emitters[0], **emitter),))


def config(state: np.ndarray, settings: ParticlesSettings, lamp: bool) -> SceneConfig:
    """The probe scene (:func:`tests.test_particles_splat.config`) with the lamp or without."""
    from noisefx.scene.registry import active_specs

    specs = [PassSpec("sprite_probe", ProbeSettings,
                      lambda build, _: ProbePass(build, settings, state), Phase.TRANSLUCENT)]
    raw: dict[str, Any] = {
        "render": {"size": list(SIZE), "fps": 30.0, "seed": 3, "background": [0.0] * 3},
        "camera": CAMERA, "sprite_probe": {}}
    if lamp:
        specs.append(PassSpec("lamp", LampSettings, LampPass, Phase.TRANSLUCENT,
                              point_lights=lambda _: 1))
        raw["lamp"] = {}
    specs = [s for s in active_specs() if s.name == "occluders"] + specs
    return parse_document(raw, SOURCE, specs)


def draw(ctx: Any, state: np.ndarray, settings: ParticlesSettings, lamp: bool = False
         ) -> tuple[np.ndarray, np.ndarray]:
    """The HDR image and the twin's (row 0 = the bottom row) of ``state``."""
    with hosted(ctx, config(state, settings, lamp)) as host:
        host.frame(0)
        image = read_hdr(host)
        frame = host.inputs(0, 0.0, host.camera_at(0.0))
        layout = probe(host).simulation.layout
        depth, reversed_z = host.targets.read_depth()[::-1], host.depth.reversed
    e = settings.emitters[0]
    rel = state["pos_age"][:, :3].astype(np.float64) - frame.camera_position
    lights = [(np.asarray(LIGHT.position) - frame.camera_position, LIGHT.color,
               LIGHT.radius)] if lamp else []
    colors = sprite_colors(state, layout.first, [e.color], settings.smoke,
                           settings.brightness, fade_in=[e.fade_in], grow=[e.grow],
                           albedo=[e.albedo],
                           light=sprite_light(rel, lights, sky_light(frame)))
    sizes = sprite_sizes(state, layout.first, settings.size * frame.focal_px, [e.grow],
                         [e.size])
    twin = sprite_image(state, colors, frame.view_projection_relative,
                        frame.relative(np.zeros(3)), sizes, frame.size, depth, reversed_z)
    return image, twin


def width_px(image: np.ndarray) -> int:
    """Columns of ``image`` that a sprite covers."""
    return int((image.sum(-1).sum(0) > 0).sum())


# ---------------------------------------------------------------------------------------------
# the defaults compile nothing new


def test_the_defaults_compile_no_look_code() -> None:
    """Every emitter key at its default: no define (the plain sprites, bit for bit: the
    goldens of scenes that do not turn the look on are unchanged); each key turns on its
    own."""
    s = ParticlesSettings()
    assert look_defines(s, 2) == {}
    on = {"grow": 1.0, "fade_in": 0.2, "size": 2.0, "albedo": (0.5, 0.5, 0.5)}
    got = [look_defines(dataclasses.replace(
        s, emitters=(dataclasses.replace(s.emitters[0], **{k: v}),)), 2) for k, v in on.items()]
    assert got == [{"SPRITE_LOOK": 1}, {"SPRITE_LOOK": 1}, {"SPRITE_LOOK": 1},
                   {"SPRITE_LIT": 1, "POINT_LIGHTS": 2}]


# ---------------------------------------------------------------------------------------------
# the diameter over age


@pytest.mark.parametrize("sprites", ["points", "splat"])
def test_a_sprite_at_age_a_has_the_diameter_grow_gives(ctx, sprites: str) -> None:
    """``grow = 3``, sprites of 0.15 m: particles at age 0, life / 2 and 0.9 life are 1, 2.5
    and 3.7 times the newborn's diameter (about 12, 31 and 46 px at 3 m: the larger two by the
    splat's tiled kernel): the covered columns are the twin's to a pixel, and its values
    within :func:`~tests.test_particles_splat.point_tolerance`, their light (the image's sum)
    within 1 % of the same particle's without ``grow`` (it dims by the growth squared);
    without ``grow`` all three are the newborn's width."""
    ages = np.array([0.0, 0.5, 0.9]) * LIFE
    widths: dict[float, list[int]] = {}
    light: dict[float, list[float]] = {}
    for grow in (0.0, 3.0):
        for age in ages:
            state = pool([(0.0, 0.0, 0.0)], age, LIFE)
            image, twin = draw(ctx, state, look_settings(1, sprites, 0.15, grow=grow))
            widths.setdefault(grow, []).append(width_px(image))
            light.setdefault(grow, []).append(float(image.sum()))
            assert abs(width_px(image) - width_px(twin)) <= 1
            assert (np.abs(image - twin) <= point_tolerance(twin, twin.max())).all()
    print(widths, light)
    # the grown sprite keeps its light (colour / g^2 over g^2 the area), to the pixel grid
    assert np.allclose(light[3.0], light[0.0], rtol=0.01)
    assert max(widths[0.0]) - min(widths[0.0]) <= 1
    for w, factor in zip(widths[3.0], (1.0, 2.5, 3.7), strict=True):
        assert abs(w - factor * widths[3.0][0]) <= 2


@pytest.mark.parametrize("sprites", ["points", "splat"])
def test_an_emitters_size_scales_its_sprites_at_birth(ctx, sprites: str) -> None:
    """``size = 2.5`` with ``grow = 1``: a newborn is 2.5 times the plain sprite (0.15 m: 12
    px at 3 m, so 30 px), at the end of its life twice that again (the twin's columns)."""
    for age, factor in ((0.0, 2.5), (0.999 * LIFE, 5.0)):
        state = pool([(0.0, 0.0, 0.0)], age, LIFE)
        plain, _ = draw(ctx, state, look_settings(1, sprites, 0.15))
        image, twin = draw(ctx, state, look_settings(1, sprites, 0.15, size=2.5, grow=1.0))
        assert abs(width_px(image) - factor * width_px(plain)) <= 2
        # (the points' edge columns, where the weight is ~0, may round to nothing)
        assert abs(width_px(image) - width_px(twin)) <= 2


# ---------------------------------------------------------------------------------------------
# the opacity over age


@pytest.mark.parametrize("sprites", ["points", "splat"])
def test_fade_in_scales_a_young_sprite_by_its_smoothstep(ctx, sprites: str) -> None:
    """``fade_in = 0.4``: a particle at a tenth of its life is smoothstep(0, 0.4, 0.1) =
    0.156 of the same particle without it, one past 0.4 is unchanged (the twin's values)."""
    for f, ramp in ((0.1, 0.15625), (0.6, 1.0)):
        state = pool([(0.0, 0.0, 0.0)], f * LIFE, LIFE)
        plain, _ = draw(ctx, state, look_settings(1, sprites))
        faded, twin = draw(ctx, state, look_settings(1, sprites, fade_in=0.4))
        peak = plain.max()
        assert faded.max() == pytest.approx(ramp * peak, rel=4e-3)
        assert (np.abs(faded - twin) <= point_tolerance(twin, peak)).all()


# ---------------------------------------------------------------------------------------------
# the light


def column() -> np.ndarray:
    """A slanted column of 8 particles above :data:`LIGHT`, 0.2 m apart from y = -0.8 to
    0.6 and 0.3 m apart in x (about 25 px at 3 m: each its own columns of pixels), at age 0
    (no fade)."""
    i = np.arange(8)
    return pool(np.stack([0.3 * i - 1.05, -0.8 + 0.2 * i, np.zeros(8)], axis=1), 0.0, LIFE)


def per_sprite(image: np.ndarray, covered: np.ndarray) -> np.ndarray:
    """The red light in each run of ``covered`` columns, left to right (one per particle of
    :func:`column`)."""
    cols = image[..., 0].sum(0)
    edges = np.flatnonzero(np.diff(np.r_[0, covered.astype(int), 0]))
    runs = list(zip(edges[::2], edges[1::2], strict=True))
    assert len(runs) == 8
    return np.array([cols[a:b].sum() for a, b in runs])


@pytest.mark.parametrize("sprites", ["points", "splat"])
def test_a_point_light_below_brightens_the_plumes_underside(ctx, sprites: str) -> None:
    """A lamp 0.4 m under the lowest particle of a slanted column, albedo 0.5: each particle adds
    its emission + 0.5 x the lamp's 1 / (d^2 + r^2) + the light from above (the twin's, to
    float16 rounding), so the lowest is the brightest and the light falls with height; the
    same column with black albedo is the unlit image bit for bit, lamp or not."""
    state = column()
    plain, _ = draw(ctx, state, look_settings(8, sprites))
    dark, _ = draw(ctx, state, look_settings(8, sprites), lamp=True)
    lit, twin = draw(ctx, state, look_settings(8, sprites, albedo=(0.5, 0.5, 0.5)), lamp=True)
    assert np.array_equal(plain, dark)
    assert (np.abs(lit - twin) <= point_tolerance(twin, twin.max())).all()
    covered = plain.sum(-1).sum(0) > 0
    added = per_sprite(lit, covered) - per_sprite(plain, covered)
    print(np.round(added, 3))
    assert (added > 0.0).all()
    assert (np.diff(added) < 0.0).all()          # brighter below, nearer the lamp
    assert added[0] > 4.0 * added[-1]


def test_the_light_from_above_lights_a_sprite_without_point_lights(ctx) -> None:
    """No point light in the scene: a lit sprite still takes the sky's ambient and the sun on
    an up-facing receiver (the scene's [light]: the defaults' ambient and the sun's y)."""
    state = column()
    plain, _ = draw(ctx, state, look_settings(8, "splat"))
    lit, twin = draw(ctx, state, look_settings(8, "splat", albedo=(1.0, 1.0, 1.0)))
    assert lit.sum() > plain.sum()
    assert (np.abs(lit - twin) <= point_tolerance(twin, twin.max())).all()


def test_a_sprite_takes_at_most_the_light_bound(ctx) -> None:
    """A particle 0.2 m above the lamp (its radius): irradiance 37.5 in red, over
    SPRITE_LIGHT_MAX = 32, and 18.75 in green, under it: red takes the bound (as the splat's
    fixed point assumes), green all of its light (+ the light from above in both)."""
    state = pool([LIGHT.position[0], LIGHT.position[1] + 0.2, 0.0], 0.0, LIFE)
    plain, _ = draw(ctx, state, look_settings(1, "splat"))
    lit, twin = draw(ctx, state, look_settings(1, "splat", albedo=(1.0, 1.0, 0.0)), lamp=True)
    with hosted(ctx, config(state, look_settings(1, "splat"), True)) as host:
        sky = sky_light(host.inputs(0, 0.0, host.camera_at(0.0)))
    e = look_settings(1, "splat").emitters[0]
    assert plain.max() > 0.1                                   # in view
    red = min(37.5 + sky[0], SPRITE_LIGHT_MAX)
    assert lit[..., 0].max() == pytest.approx(
        plain[..., 0].max() * (e.color[0] + red) / e.color[0], rel=4e-3)
    assert lit[..., 1].max() == pytest.approx(
        plain[..., 1].max() * (e.color[1] + 18.75 + sky[1]) / e.color[1], rel=4e-3)
    assert (np.abs(lit - twin) <= point_tolerance(twin, twin.max())).all()


# ---------------------------------------------------------------------------------------------
# bad values


@pytest.mark.parametrize(("key", "value"), [
    ("grow", "-1.0"), ("fade_in", "1.5"), ("fade_in", "-0.1"), ("albedo", "[1.2, 0.5, 0.5]"),
    ("albedo", "[0.5, 0.5]"),
])
def test_bad_look_values_are_one_line_scene_errors(key: str, value: str) -> None:
    """A look key out of its range names the key in one line."""
    text = f"[[particles.emitters]]\n{key} = {value}\n"
    scene_error(text, f"particles.emitters[0].{key}")


def test_the_splats_fixed_point_holds_a_lit_sprite() -> None:
    """A lit emitter's bound is its colour (or the smoke's) + albedo x SPRITE_LIGHT_MAX: with
    the showcase's pool and brightness the scale drops from 2^16 to the power of two that
    holds it, so no pixel's sum can overflow; unlit, the bound and the scale are today's."""
    from noisefx.effects.particles.look import light_bound
    from noisefx.effects.particles.splat import fixed_scale

    s = look_settings(200_000, "splat")
    s = dataclasses.replace(s, brightness=0.02)
    plain = [*(e.color for e in s.emitters), s.smoke]
    assert light_bound(s) == []
    lit = dataclasses.replace(s, emitters=(dataclasses.replace(
        s.emitters[0], albedo=(0.5, 0.5, 0.5)),))
    bound = light_bound(lit)
    assert bound == [tuple(max(c, m) + 0.5 * SPRITE_LIGHT_MAX
                           for c, m in zip(s.emitters[0].color, s.smoke, strict=True))]
    scale = fixed_scale(s.count, s.brightness, [*plain, *bound])
    assert scale < fixed_scale(s.count, s.brightness, plain)
    assert s.count * (s.brightness * max(bound[0]) * scale + 1) < 2 ** 32


@pytest.mark.parametrize("sprites", ["points", "splat"])
def test_the_look_arrays_have_the_python_lengths(ctx, sprites: str) -> None:
    """Look and light on, with 3 point lights in the scene: every sprite program has the
    emitters' look and albedo arrays of MAX_EMITTERS and the point lights' of 3."""
    from noisefx.effects.particles.limits import MAX_EMITTERS
    from noisefx.effects.particles.particles import ParticlesPass
    from noisefx.passes.api import Services
    from noisefx.scene.standalone import standalone_build
    from tests.test_particles_limits import array_length

    s = look_settings(4, sprites, grow=1.0, albedo=(0.5, 0.5, 0.5))
    build = standalone_build(ctx, "particles", services=Services(point_lights=3))
    try:
        p = ParticlesPass(build, s)
        programs = ([p.program] if p.splat is None
                    else [p.splat.splat_shader, p.splat.tiled_shader])
        for prog in programs:
            for name in ("u_emitter_look", "u_emitter_albedo"):
                assert array_length(prog, name) == MAX_EMITTERS, name
            for name in ("u_point_position", "u_point_color"):
                assert array_length(prog, name) == 3, name
    finally:
        build.res.release()


def test_a_look_turned_on_in_place_asks_for_a_rebuild(ctx) -> None:
    """The pass takes a new brightness in place, but a look turned on (other programs)
    makes ``update`` answer False: the host builds it again."""
    from noisefx.effects.particles.particles import ParticlesPass
    from noisefx.scene.standalone import standalone_build

    s = look_settings(4, "splat")
    build = standalone_build(ctx, "particles")
    try:
        p = ParticlesPass(build, s)
        assert p.update(dataclasses.replace(s, brightness=0.5))
        grown = dataclasses.replace(s, emitters=(dataclasses.replace(s.emitters[0], grow=2.0),))
        assert not p.update(grown)
    finally:
        build.res.release()
