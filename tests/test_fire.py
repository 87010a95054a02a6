"""The fire pass through the scene host: step-count independence, the march against its float64
twin (``noisefx.effects.fire.twin.march``), units off screen, occluders cutting the flame,
adaptive against fixed stepping, a zero-size unit, jitter determinism, the noise variants,
what gets built, and bad inputs. The stiff and extreme cases (step counts 1 and 4096, a
camera inside a unit, t = 1e6 s and a week, a unit 9.9e6 m out, ...) are declared in
``noisefx.effects.fire.studies.extremes`` and run by ``tests/test_extremes.py``.

Scenes are built in-process as parsed documents (no files but the bad-input ones) over a black
background without a sky, so the linear HDR target holds exactly what the fire adds: with
premultiplied blending over black, the HDR pixel is the march's radiance ``L``. The scene, the
rays, the jitter and the comparison with the float64 twin are
``noisefx.effects.fire.studies.twin_check`` (the fire's extreme cases measure with them too:
``noisefx.effects.fire.studies.extremes``, run by tests/test_extremes.py). Renders are 160x90;
every tolerance was measured on llvmpipe (Mesa 22.3.6, LLVM 15) first, the measured values are
in the docstrings.
"""

from __future__ import annotations

import copy
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import Image

from noisefx.effects.fire.fire import ENTRY, turbulence_define
from noisefx.effects.fire.settings import MAX_SAMPLES, OLD_VARIANTS, VARIANTS
from noisefx.effects.fire.studies.twin_check import (
    CAMERA,
    FLAT,
    FPS,
    UNIT,
    Shot,
    document,
    fire_pass,
    occluder_distance,
    shoot,
    twin_error,
    twin_march,
    twin_unit,
)
from noisefx.effects.fire.twin import march
from noisefx.gl.depth import STANDARD
from noisefx.gl.shaders import ShaderError, preprocess
from noisefx.noise.registry import get
from noisefx.passes.api import LIBRARY_DEFINES
from noisefx.scene.config import SceneConfig
from noisefx.scene.host import SceneHost
from noisefx.scene.loader import load_scene, parse_document, parse_scene
from noisefx.scene.overrides import apply_sets
from noisefx.schema.kinds import SceneError
from tests.frames import hosted, pixel_rays
from tests.scenes import expect_scene_error

SOURCE = Path(__file__).parent / "scenes" / "fire_test.toml"   # not a file: assets resolve here


# ---------------------------------------------------------------------------------------------
# scenes and renders


def config(**kwargs: Any) -> SceneConfig:
    return parse_document(document(**kwargs), SOURCE)


def render(ctx, cfg: SceneConfig, index: int = 0) -> Shot:
    with hosted(ctx, cfg) as host:
        return shoot(host, index)


def mean_brightness(hdr: np.ndarray) -> float:
    return float(hdr.mean())


# ---------------------------------------------------------------------------------------------
# the twin: rays, jitter, occluder distances, units



# ---------------------------------------------------------------------------------------------
# 1. step-count independence


@pytest.mark.parametrize("jitter", [False, True])
def test_brightness_is_independent_of_the_step_count(ctx, jitter: bool) -> None:
    """The default turbulence (five octaves, roughness 0.7) over black: the fire's mean HDR
    brightness at 16 and 64 steps is within 5 % of that at 256 steps, jitter on and off.
    (Measured: 16/256 and 64/256 steps 1.0015, 1.0002 without jitter, 0.9983, 1.0002 with.)"""
    means = {}
    for steps in (16, 64, 256):
        shot = render(ctx, config(fire={"steps": steps, "jitter": jitter}), index=12)
        assert np.isfinite(shot.hdr).all()
        means[steps] = mean_brightness(shot.hdr)
    ratios = {k: v / means[256] for k, v in means.items()}
    print(f"jitter {jitter}: means {means}, ratios to 256 steps {ratios}")
    assert means[256] > 1e-3                            # the flame is on screen
    for steps in (16, 64):
        assert abs(ratios[steps] - 1.0) <= 0.05, ratios


# ---------------------------------------------------------------------------------------------
# 2. the undisplaced profile against the float64 twin


@pytest.mark.parametrize("integration", ["absorb", "additive"])
@pytest.mark.parametrize("jitter", [False, True])
@pytest.mark.parametrize("rotation", [(0.0, 0.0, 0.0), (20.0, 35.0, -15.0)])
def test_zero_weights_match_the_reference_march(ctx, integration, jitter, rotation) -> None:
    """fire.noise.weights = [0.0]: no displacement, the march of the revolved profile. Every
    pixel's HDR radiance equals the float64 twin along the same ray (same unit, steps, jitter
    per pixel, early exit) within REL |L| + ABS (float16 storage). (Measured: err/tol
    0.435-0.473; largest |error| 4.9e-4 absorb (L up to 0.77), 9.7e-4 additive (L up to 1.6):
    one float16 ulp.)"""
    unit = {**UNIT, "rotation": list(rotation)}
    cfg = config(fire={"integration": integration, "jitter": jitter}, units=[unit], noise=FLAT)
    with hosted(ctx, cfg) as host:
        shot = shoot(host)
        twin, usable = twin_march(host, cfg, shot)
    ratio, worst = twin_error(shot.hdr, twin, usable)
    lit = int((twin.max(-1) > 1e-3).sum())
    print(f"{integration} jitter={jitter} rot={rotation}: {lit} lit px, L max {twin.max():.3f},"
          f" max |err| {worst:.2e}, err/tol {ratio:.3f}")
    assert lit > 300
    assert ratio <= 1.0


# ---------------------------------------------------------------------------------------------
# 3. units off screen (a camera inside a unit: noisefx.effects.fire.studies.extremes)


def test_unit_partly_off_screen(ctx) -> None:
    """A unit straddling the image's left edge: finite, the flame reaches column 0, and the
    on-screen pixels equal the twin's rays (with turbulence and jitter). (Measured: err/tol
    0.464; 49 of 90 rows lit in column 0.)"""
    camera = {**CAMERA, "position": [-0.9, 0.6, 2.2], "target": [0.84, 0.6, 1.21]}
    cfg = config(camera=camera, fire={"jitter": True}, noise={"weights": [1.0, 0.5]})
    with hosted(ctx, cfg) as host:
        shot = shoot(host)
        twin, usable = twin_march(host, cfg, shot, turbulence=True)
    assert np.isfinite(shot.hdr).all()
    ratio, worst = twin_error(shot.hdr, twin, usable)
    edge = int((shot.hdr[:, 0].max(-1) > 1e-3).sum())
    print(f"off screen: {edge} rows lit in column 0, max |err| {worst:.2e}, err/tol {ratio:.3f}")
    assert edge > 5
    assert (twin[:, -1] == 0.0).all()                   # cut by the edge, not shifted in
    assert ratio <= 1.0


# ---------------------------------------------------------------------------------------------
# 4. occluders


BALL = {"shape": "sphere", "center": [0.12, 0.25, -0.08], "radius": 0.1,
        "color": [0.6, 0.5, 0.4]}
# a thin black wall through the unit's axis, facing the camera: it cuts every lit ray
WALL = {"shape": "box", "center": [0.1, 0.45, 0.0], "size": [1.0, 1.4, 0.02],
        "rotation": [0.0, math.degrees(math.atan2(0.3, 2.2)), 0.0], "color": [0.0, 0.0, 0.0]}


def ray_box(host: SceneHost, cfg: SceneConfig, shot: Shot) -> tuple[np.ndarray, np.ndarray]:
    """(entry, exit) of every pixel's ray through unit 0's marched box, (h, w) each."""
    dirs, _ = pixel_rays(host, shot.camera)
    origins = np.broadcast_to(np.asarray(shot.camera.position, dtype=np.float64), dirs.shape)
    entry, exit_ = march.box_interval(twin_unit(host, cfg), origins, dirs)
    return entry.reshape(host.size[::-1]), exit_.reshape(host.size[::-1])


@pytest.mark.parametrize("adaptive", [True, False])
def test_occluder_inside_the_volume_cuts_the_fire(ctx, adaptive: bool) -> None:
    """A lit ball inside the flame: behind it the fire keeps only the part in front of its
    surface. The HDR pixel is the twin's march clipped at the distance read from the depth
    buffer (adaptive: the last segment ends on the surface; fixed: the march stops at the first
    sample behind it), composited over the ball as rendered without fire: L + (1 - alpha) ball.
    Over the ball the fire keeps only part of its light. (Measured: err/tol 0.46 adaptive and
    fixed; over the ball's 71 pixels the fire keeps 56 % / 58 % of its light.)"""
    fire = {"adaptive": adaptive, "jitter": True}
    cfg = config(fire=fire, noise=FLAT, occluders=[BALL])
    ball = render(ctx, config(fire={**fire, "intensity": 0.0}, noise=FLAT, occluders=[BALL]))
    free = render(ctx, config(fire=fire, noise=FLAT, occluders=[]))
    with hosted(ctx, cfg) as host:
        shot = shoot(host)
        twin, opacity, usable = twin_march(host, cfg, shot, occluded=True, alpha=True)
        entry, exit_ = ray_box(host, cfg, shot)
    assert np.isfinite(shot.hdr).all()
    hit = ball.depth != host.depth.clear                # the ball's pixels
    assert hit.sum() > 50
    assert np.array_equal(shot.depth, ball.depth)       # the fire writes no depth
    expected = twin + (1.0 - opacity)[..., None] * ball.hdr
    ratio, worst = twin_error(shot.hdr, expected, usable)
    fire_light = shot.hdr - (1.0 - opacity)[..., None] * ball.hdr      # the GPU's L
    kept = fire_light[hit].sum() / free.hdr[hit].sum()
    print(f"adaptive {adaptive}: ball {int(hit.sum())} px, the fire keeps {kept:.2f} of its "
          f"light there, max |err| {worst:.2e}, err/tol {ratio:.3f}")
    s_occ = occluder_distance(host, shot, *pixel_rays(host, shot.camera)).reshape(hit.shape)
    assert ((s_occ > entry) & (s_occ < exit_))[hit].all()      # the ball is inside the box
    assert ratio <= 1.0
    assert 0.05 < kept < 0.75


def test_adaptive_stepping_converges_faster_at_an_occluder(ctx) -> None:
    """A black wall through the flame cuts every lit ray. In those pixels the error against the
    1024-step adaptive twin (no jitter) is smaller with adaptive stepping than with fixed at 8,
    16 and 32 steps. Without jitter the adaptive error falls ~1/N^2 (the clipped last segment
    is weighted by its length), the fixed one ~1/N (a whole step lost or kept); with jitter
    both per-pixel errors are jitter noise of ~1/N, but the bias of the mean is still smaller
    adaptive. (Measured, mean |error| without jitter, adaptive / fixed: 5.2e-3 / 3.6e-2,
    8.6e-4 / 1.1e-2, 1.8e-4 / 5.7e-3; with jitter 2.0e-2 / 2.5e-2, 1.06e-2 / 1.15e-2,
    5.4e-3 / 5.6e-3, bias ratio fixed / adaptive 2.3, 7.2, 6.7.)"""
    errors: dict[tuple[bool, bool, int], tuple[float, float]] = {}
    limit = cut = None
    for jitter in (False, True):
        for steps in (8, 16, 32):
            for adaptive in (True, False):
                cfg = config(fire={"adaptive": adaptive, "steps": steps, "jitter": jitter},
                             noise=FLAT, occluders=[WALL])
                with hosted(ctx, cfg) as host:
                    shot = shoot(host)
                    if limit is None:
                        limit, _ = twin_march(host, cfg, shot, occluded=True, jitter=False,
                                              steps=1024.0, adaptive=True)
                        entry, exit_ = ray_box(host, cfg, shot)
                        s_occ = occluder_distance(host, shot, *pixel_rays(host, shot.camera))
                        s_occ = s_occ.reshape(entry.shape)
                        cut = (s_occ > entry) & (s_occ < exit_) & (limit.max(-1) > 1e-3)
                diff = (shot.hdr - limit)[cut]
                errors[jitter, adaptive, steps] = (float(np.abs(diff).mean()),
                                                   abs(float(diff.mean())))
    print(f"{int(cut.sum())} cut pixels; (mean |err|, |bias|) by (jitter, adaptive, steps):")
    for key, value in errors.items():
        print(f"  {key}: {value[0]:.2e} {value[1]:.2e}")
    assert cut.sum() > 200
    for jitter in (False, True):
        for steps in (8, 16, 32):
            adaptive, fixed = errors[jitter, True, steps], errors[jitter, False, steps]
            assert adaptive[0] < fixed[0], (jitter, steps)
            if jitter:
                assert adaptive[1] < fixed[1], steps
    drop = {a: errors[False, a, 8][0] / errors[False, a, 32][0] for a in (True, False)}
    assert drop[True] > 2.0 * drop[False], drop         # faster, not just smaller


# ---------------------------------------------------------------------------------------------
# 5. two units


def test_two_overlapping_units(ctx) -> None:
    """Two units whose boxes overlap (one a little behind and beside the other): finite,
    brighter than either alone, and the image does not depend on their order in the file
    (units draw back to front by distance: bit-identical). (Measured: mean brightness 4.8e-3
    and 3.4e-3 alone, 7.7e-3 together, 184 pixels where both are lit.)"""
    a = {**UNIT, "position": [0.0, -0.1, 0.0]}
    b = {**UNIT, "position": [0.2, -0.1, -0.25], "size": 0.9, "rotation": [0.0, 0.0, 10.0],
         "time_offset": 7.0}
    fire = {"jitter": True}
    alone = [render(ctx, config(fire=fire, units=[u])).hdr for u in (a, b)]
    ab = render(ctx, config(fire=fire, units=[a, b])).hdr
    ba = render(ctx, config(fire=fire, units=[b, a])).hdr
    means = [mean_brightness(x) for x in (*alone, ab)]
    overlap = ((alone[0].max(-1) > 1e-3) & (alone[1].max(-1) > 1e-3)).sum()
    print(f"two units: mean alone {means[0]:.3e} {means[1]:.3e}, together {means[2]:.3e}, "
          f"{int(overlap)} px overlap on screen")
    assert np.isfinite(ab).all()
    assert overlap > 50
    assert means[2] > max(means[:2])
    assert means[2] < sum(means[:2])                    # the nearer one absorbs some
    assert np.array_equal(ab, ba)


# ---------------------------------------------------------------------------------------------
# 6. stiff and extreme


# The step counts 1 and 4096, roughness 100, density 1e4, units that draw nothing, a camera
# inside a unit, t = 1e6 s and a week, a unit 9.9e6 m out: the fire's extreme cases,
# declared in noisefx.effects.fire.studies.extremes and run by tests/test_extremes.py.


def test_a_zero_size_unit_beside_another_changes_nothing(ctx) -> None:
    """size = 0 is not drawn: a scene with it and a normal unit is bit-identical to the
    normal unit alone."""
    one = render(ctx, config(fire={"jitter": True}, units=[UNIT])).hdr
    two = render(ctx, config(fire={"jitter": True},
                             units=[{**UNIT, "size": 0.0, "position": [0.1, 0.2, 0.3]},
                                    UNIT])).hdr
    assert np.array_equal(one, two)


# ---------------------------------------------------------------------------------------------
# 7. jitter determinism


def test_the_same_frame_twice_is_bit_identical(ctx) -> None:
    """Frame 7 twice on one host, after another frame, and on a fresh host: bit-identical
    (animated jitter and turbulence on)."""
    cfg = config(fire={"jitter": True, "animate_jitter": True})
    with hosted(ctx, cfg) as host:
        first = shoot(host, 7).hdr
        shoot(host, 20)
        again = shoot(host, 7).hdr
    fresh = render(ctx, cfg, 7).hdr
    assert first.max() > 0.0
    assert np.array_equal(first, again)
    assert np.array_equal(first, fresh)


@pytest.mark.parametrize("animate", [False, True])
def test_frames_differ_only_by_the_noise_time_unless_the_jitter_animates(ctx, animate) -> None:
    """Frame 1 (t = 1/30 s) against frame 0 of the same scene with the unit's time_offset =
    1/30 s: the same noise time, so with animate_jitter false the frames are bit-identical
    (the jitter does not change with the frame index), with it true they differ. (The
    static camera and light = 0 leave nothing else depending on time.)"""
    fire = {"jitter": True, "animate_jitter": animate}
    later = render(ctx, config(fire=fire), 1).hdr
    shifted = render(ctx, config(fire=fire, units=[{**UNIT, "time_offset": 1.0 / FPS}]), 0).hdr
    plain = render(ctx, config(fire=fire), 0).hdr
    assert not np.array_equal(later, plain)             # the noise moved
    assert np.array_equal(later, shifted) is (not animate)


@pytest.mark.parametrize("animate", [False, True])
def test_a_frozen_fire_changes_only_with_animated_jitter(ctx, animate: bool) -> None:
    """speed = rise = 0: the turbulence stands still, so consecutive frames are bit-identical
    with animate_jitter false and differ with it true (only the jitter moved)."""
    cfg = config(fire={"jitter": True, "animate_jitter": animate, "speed": 0.0, "rise": 0.0})
    with hosted(ctx, cfg) as host:
        frames = [shoot(host, i).hdr for i in (4, 5)]
    assert frames[0].max() > 0.0
    assert np.array_equal(frames[0], frames[1]) is (not animate)


# ---------------------------------------------------------------------------------------------
# 8. noise variants


# the noise files each variant's function needs (fractal.glsl holds both simplex sums)
SIMPLEX_SUMS = {"lib/noise/fractal.glsl", "lib/noise/simplex3d.glsl", "lib/noise/simplex4d.glsl"}
OWN_NOISE = {"turbulence4": SIMPLEX_SUMS, "turbulence3": SIMPLEX_SUMS,
             "flow_turbulence3": {"lib/noise/flow_turbulence.glsl", "lib/noise/flow.glsl"}}


@pytest.mark.parametrize("variant", VARIANTS)
def test_each_variant_builds_one_program_with_only_its_noise(ctx, variant: str) -> None:
    """fire.variant names the turbulence's registered noise function; the one fire program
    (glsl/fire/fire.frag) pastes that function's include and no other variant's noise files,
    and only the flow variant has flow noise's clock u_noise_time."""
    cfg = config(fire={"variant": variant, "jitter": True})
    with hosted(ctx, cfg) as host:
        hdr = shoot(host, 9).hdr
        fire = fire_pass(host)
        members = set(fire.program)
        programs = [b.name for b in host.built() if b.kind == "program" and "fire/" in b.name]
    assert fire.fn is get(variant) and np.isfinite(hdr).all() and mean_brightness(hdr) > 1e-3
    assert programs == ["fire/fire.vert+fire/fire.frag"], programs
    files = set(preprocess(ENTRY, {**LIBRARY_DEFINES, **fire.defines}).files)
    assert get(variant).include in files
    others = set().union(*(OWN_NOISE[v] for v in VARIANTS if v != variant)) - OWN_NOISE[variant]
    assert files & others == set(), files & others
    assert ("u_noise_time" in members) is (variant == "flow_turbulence3")


def test_the_fire_entry_needs_its_turbulence_define() -> None:
    """Without FIRE_<NAME> the entry stops at its #error (the loader names fire/fire.frag and
    the line); with each variant's define it preprocesses."""
    lines = (Path(__file__).parents[1] / "glsl" / ENTRY).read_text().split("\n")
    base = {**LIBRARY_DEFINES, **STANDARD.define, "NOISE_HASH": 3,
            "FIRE_MAX_SAMPLES": MAX_SAMPLES}
    with pytest.raises(ShaderError) as err:
        preprocess(ENTRY, base)
    assert err.value.file == ENTRY and lines[err.value.line - 1].startswith("#error")
    for variant in VARIANTS:
        preprocess(ENTRY, {**base, turbulence_define(variant): 1})


@pytest.mark.parametrize("variant", VARIANTS)
def test_each_variant_matches_the_reference_march(ctx, variant: str) -> None:
    """The default turbulence (five octaves, roughness 0.7, jitter) of every variant at frame
    9 (t = 0.3 s): every pixel equals the float64 march with that variant's registered twin
    (FirePass.turbulence_at: turbulence4 with t speed as w, flow_turbulence3 with t speed as
    its clock, turbulence3) within REL |L| + ABS, as the other turbulent march tests: the
    float16 storage dominates, the GPU's float32 noise differs by ~1e-6 (~1e-6 relative in the
    lookup height after roughness 0.7). (Measured err/tol: turbulence4 0.473, flow_turbulence3
    0.469, turbulence3 0.466.)"""
    cfg = config(fire={"variant": variant, "jitter": True})
    with hosted(ctx, cfg) as host:
        shot = shoot(host, 9)
        twin, usable = twin_march(host, cfg, shot, turbulence=True, frame=9)
    ratio, worst = twin_error(shot.hdr, twin, usable)
    lit = int((twin.max(-1) > 1e-3).sum())
    print(f"{variant}: {lit} lit px, max |err| {worst:.2e}, err/tol {ratio:.3f}")
    assert lit > 300
    assert ratio <= 1.0


@pytest.mark.parametrize("old, new", OLD_VARIANTS)
def test_old_variant_names_load_as_the_new_and_render_the_same(ctx, old: str, new: str) -> None:
    """A scene written with an old name (simplex4, flow3, simplex3) loads, in the file and
    through --set, as the registry name, and renders bit-identically (lights included)."""
    unit = {**UNIT, "light": 1.0}
    cfg = config(fire={"variant": old, "jitter": True}, units=[unit])
    assert cfg.fire.variant == new
    assert apply_sets(config(), [f"fire.variant={old}"]).fire.variant == new
    with hosted(ctx, cfg) as host:
        a = shoot(host, 5).hdr
        lights_old = fire_pass(host).lights(host.inputs(5, host.clock.time(5),
                                                        host.camera_at(host.clock.time(5))))
    with hosted(ctx, config(fire={"variant": new, "jitter": True}, units=[unit])) as host:
        b = shoot(host, 5).hdr
        lights_new = fire_pass(host).lights(host.inputs(5, host.clock.time(5),
                                                        host.camera_at(host.clock.time(5))))
    assert a.max() > 0.0 and np.array_equal(a, b)
    assert lights_old == lights_new and len(lights_old) == 1


# ---------------------------------------------------------------------------------------------
# 9. what gets built


def fire_objects(host: SceneHost) -> list[Any]:
    return [b for b in host.built() if b.owner == "fire" or b.name.startswith("fire")
            or (b.kind == "program" and "fire/" in b.name)]


def test_landscape_only_scene_builds_nothing_of_the_fire(ctx) -> None:
    """The bundled landscape scene (sky + landscape): no fire pass, and no program, buffer or
    texture named or owned by the fire."""
    base = load_scene("landscape")
    raw = {**copy.deepcopy(dict(base.raw)), "render": {**base.raw["render"], "size": [64, 36]}}
    cfg = parse_document(raw, base.source)
    assert "fire" not in cfg.passes and "landscape" in cfg.passes
    with hosted(ctx, cfg) as host:
        host.frame(0)
        assert "fire" not in host.pass_names()
        assert fire_objects(host) == []


def test_fire_only_scene_builds_nothing_of_the_landscape(ctx) -> None:
    with hosted(ctx, config()) as host:
        host.frame(0)
        assert host.pass_names() == ["fire"]
        built = host.built()
        assert fire_objects(host)                   # the fire's own objects are listed
    assert [b for b in built if b.owner == "landscape" or "landscape" in b.name] == []


def test_intensity_zero_builds_no_fire_objects(ctx) -> None:
    """fire.intensity = 0 keeps the pass (the section is there) but it compiles no program and
    makes no buffer or texture."""
    with hosted(ctx, config(fire={"intensity": 0.0})) as host:
        host.frame(0)
        assert "fire" in host.pass_names()
        assert fire_objects(host) == []


# ---------------------------------------------------------------------------------------------
# 10. bad inputs


def scene_error(text: str, key: str, source: Path) -> SceneError:
    """Parse ``text`` as ``source``, expecting a one-line SceneError naming ``key``."""
    return expect_scene_error(lambda: parse_scene(text, source), key)


def unit_with_profile(name: str) -> str:
    return f'[fire]\n[[fire.units]]\nprofile = "{name}"\n'


@pytest.mark.parametrize("name, write, reason", [
    ("rgb.png", lambda p: Image.new("RGB", (8, 8), (200, 90, 20)).save(p), "alpha"),
    ("one.png", lambda p: Image.new("RGBA", (1, 1), (200, 90, 20, 255)).save(p), "1x1"),
    ("fake.png", lambda p: p.write_text("not an image at all"), "PNG"),
])
def test_bad_profiles_are_scene_errors(tmp_path: Path, name: str, write, reason: str) -> None:
    write(tmp_path / name)
    err = scene_error(unit_with_profile(name), "fire.units[0].profile", tmp_path / "s.toml")
    assert reason in str(err), str(err)


@pytest.mark.parametrize("text, key", [
    ('[fire]\nvariant = "perlin4"\n', "fire.variant"),
    ('[fire]\nvariant = "flow3d"\n', "fire.variant"),
    ("[fire]\nsteps = 0\n", "fire.steps"),
    ("[fire]\nsteps = 5000\n", "fire.steps"),
    ("[fire]\n" + "[[fire.units]]\n" * 33, "fire.units"),
    ('[fire]\nintegration = "emit"\n', "fire.integration"),
    ("[fire]\n[[fire.units]]\nsize = -1.0\n", "fire.units[0].size"),
])
def test_bad_fire_settings_are_scene_errors(tmp_path: Path, text: str, key: str) -> None:
    scene_error(text, key, tmp_path / "s.toml")


def test_thirty_two_units_are_accepted(tmp_path: Path) -> None:
    cfg = parse_scene("[fire]\n" + "[[fire.units]]\n" * 32, tmp_path / "s.toml")
    assert len(cfg.fire.units) == 32


# ---------------------------------------------------------------------------------------------
# 11. half resolution


@pytest.mark.parametrize("size", [(160, 90), (161, 91)])
def test_half_resolution_is_built_only_when_asked_and_keeps_the_brightness(ctx, size) -> None:
    """fire.resolution = "half" (also at an odd size: the half target rounds up): finite, and
    the fire's mean brightness stays within 5 % of the full-resolution march (the flame is
    soft; the depth-aware upsample loses detail, not light); with "full" nothing of the
    half-resolution path is built. (Measured ratio half / full with a black ball inside the
    flame: 0.970 at 160x90, 1.006 at 161x91; 0.997 at 320x180; the flame is ~20 px wide.)"""
    shots, built = {}, {}
    black_ball = {**BALL, "color": [0.0, 0.0, 0.0]}     # the HDR holds the fire's light only
    for resolution in ("full", "half"):
        cfg = config(fire={"resolution": resolution, "jitter": True}, occluders=[black_ball],
                     size=size)
        with hosted(ctx, cfg) as host:
            shots[resolution] = shoot(host, 3).hdr
            built[resolution] = [b.name for b in fire_objects(host)]
    full, half = (mean_brightness(shots[r]) for r in ("full", "half"))
    print(f"half / full mean fire brightness {half / full:.4f}; half-resolution objects "
          f"{sorted(set(built['half']) - set(built['full']))}")
    assert np.isfinite(shots["half"]).all()
    assert abs(half / full - 1.0) < 0.05
    assert not any("half" in name or "composite" in name for name in built["full"])
    assert any("half" in name for name in built["half"])
