"""Scene files: parsing, defaults, validation messages, overrides, camera paths, the reference.

Pure Python (no GL). Every error test checks that the message is one line and names the key.
"""

from __future__ import annotations

import dataclasses
import math
import os
import pickle
import tomllib
from pathlib import Path

import pytest

from noisefx import paths
from noisefx.effects.sky import SkySettings as SkySection
from noisefx.scene.camera_path import Keyframe
from noisefx.scene.config import scene_decls
from noisefx.scene.docs import reference_markdown
from noisefx.scene.loader import bundled_scenes, load_scene, parse_scene
from noisefx.scene.overrides import with_overrides
from noisefx.scene.registry import BUILTIN
from noisefx.scene.sections import CameraSection, LightSection, RenderSection
from noisefx.schema.fields import UsedBy, items_kind, spec_fields, unused_keys
from noisefx.schema.kinds import SceneError, Table, Tables
from tests.scenes import parse_text, scene_error

PALETTE = paths.ASSETS_ROOT / "palettes" / "sky_default.png"
PNG_BYTES = PALETTE.read_bytes()




# ---------------------------------------------------------------------------------------------
# defaults and parsing


def test_empty_file_gives_the_documented_defaults() -> None:
    cfg = parse_text("")
    assert cfg.render == RenderSection()
    assert cfg.render.size == (640, 360) and cfg.render.fps == 30.0 and cfg.render.seed == 0
    assert cfg.render.background == (0.0, 0.0, 0.0)
    assert cfg.camera.position == (0.0, 1.5, 6.0) and cfg.camera.target == (0.0, 1.0, 0.0)
    assert cfg.camera.up == (0.0, 1.0, 0.0) and cfg.camera.fov == 50.0
    assert (cfg.camera.near, cfg.camera.far) == (0.1, 1000.0)
    assert cfg.camera.path == () and cfg.camera.path_interp == "linear"
    assert cfg.light.color == (1.0, 0.96, 0.88) and cfg.light.intensity == 1.0
    assert cfg.light.ambient == 0.15
    assert cfg.sky is None
    assert cfg.pass_sections() == {}
    assert cfg.source == Path("/nonexistent/scene.toml")


def test_light_direction_default_is_stored_normalized() -> None:
    d = LightSection().direction
    # tolerance: one rounding per component of a length-1 vector
    assert math.isclose(math.hypot(*d), 1.0, rel_tol=1e-12)
    n = math.sqrt(0.4**2 + 0.5**2 + 0.75**2)
    assert d == pytest.approx((0.4 / n, 0.5 / n, -0.75 / n), rel=1e-12)


def test_every_section_parsed() -> None:
    cfg = parse_text("""
        [render]
        size = [320, 200]
        fps = 24
        seed = 42
        background = [0.1, 0.2, 0.3]
        [camera]
        position = [1, 2, 3]
        target = [0, 0, 0]
        up = [0, 2, 0]
        fov = 60
        near = 0.5
        far = 50
        path_interp = "smooth"
        [[camera.path]]
        time = 0
        position = [1, 2, 3]
        target = [0, 0, 0]
        [[camera.path]]
        time = 2.5
        position = [2, 2, 3]
        target = [0, 1, 0]
        fov = 40
        [light]
        direction = [0, 3, 0]
        color = [1, 0.5, 0.25]
        intensity = 2
        ambient = 0.3
        [sky]
        zenith = [0.1, 0.2, 0.3]
        horizon = [0.4, 0.5, 0.6]
        ground = [0.7, 0.8, 0.9]
        sun_size = 2
        sun_glow = 0.5
        sun_intensity = 8
        exposure = 0.5
        gradient = "palettes/sky_default.png"
    """)
    assert cfg.render == RenderSection((320, 200), 24.0, 42, (0.1, 0.2, 0.3))
    assert isinstance(cfg.render.fps, float)
    cam = cfg.camera
    assert cam.position == (1.0, 2.0, 3.0) and cam.up == (0.0, 1.0, 0.0)  # up normalized
    assert (cam.fov, cam.near, cam.far, cam.path_interp) == (60.0, 0.5, 50.0, "smooth")
    assert cam.path == (Keyframe(0.0, (1.0, 2.0, 3.0), (0.0, 0.0, 0.0), None),
                        Keyframe(2.5, (2.0, 2.0, 3.0), (0.0, 1.0, 0.0), 40.0))
    assert cam.duration == 2.5
    assert cfg.light == LightSection((0.0, 1.0, 0.0), (1.0, 0.5, 0.25), 2.0, 0.3)
    assert cfg.sky == SkySection((0.1, 0.2, 0.3), (0.4, 0.5, 0.6), (0.7, 0.8, 0.9), 2.0, 0.5,
                                 8.0, 0.5, PALETTE.resolve())
    assert cfg.pass_sections() == {"sky": cfg.sky}


def test_empty_sky_table_builds_the_pass_with_defaults() -> None:
    cfg = parse_text("[sky]\n")
    assert cfg.sky == SkySection()
    assert cfg.sky.gradient is None
    assert list(cfg.pass_sections()) == ["sky"]


def test_config_is_frozen() -> None:
    cfg = parse_text("[sky]\n")
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.render = RenderSection()  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.camera.fov = 10.0  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.sky.sun_size = 3.0  # type: ignore[union-attr,misc]
    assert isinstance(cfg.render.size, tuple)  # arrays are stored as tuples, not lists


def test_defaults_of_every_field_satisfy_their_own_kind() -> None:
    for cls in (RenderSection, CameraSection, Keyframe, LightSection, SkySection):
        for f in spec_fields(cls):
            spec = f.metadata["spec"]
            if spec.required or spec.default is None or f.name == "path":
                continue
            assert spec.kind.coerce(spec.default, None) == f.default, (cls, f.name)


# ---------------------------------------------------------------------------------------------
# bundled scenes, loading


def test_bundled_sky_scene_loads_by_name_and_by_path() -> None:
    assert "sky" in bundled_scenes()
    cfg = load_scene("sky")
    assert cfg.source == (paths.SCENES_ROOT / "sky.toml").resolve()
    assert cfg.render.size == (640, 360)
    assert cfg.sky is not None
    assert 3 <= len(cfg.camera.path) <= 4 and 8.0 <= cfg.camera.duration <= 12.0
    assert load_scene(paths.SCENES_ROOT / "sky.toml") == cfg
    assert load_scene(str(paths.SCENES_ROOT / "sky.toml")) == cfg


def test_bundled_sky_has_the_sun_in_frame_along_the_whole_path() -> None:
    cfg = load_scene("sky")
    sun = cfg.light.direction
    aspect = cfg.render.size[0] / cfg.render.size[1]
    for i in range(0, int(cfg.camera.duration * cfg.render.fps) + 1, 15):
        pos, tgt, up, fov = cfg.camera.at(i / cfg.render.fps)
        f = _unit([b - a for a, b in zip(pos, tgt, strict=True)])
        r = _unit(_cross(f, up))
        u = _cross(r, f)
        x, y, z = _dot(sun, r), _dot(sun, u), _dot(sun, f)
        tv = math.tan(math.radians(fov / 2))
        assert z > 0 and abs(x / z) < 0.9 * tv * aspect and abs(y / z) < 0.9 * tv, i
        assert sun[1] > 0.05  # above the horizon, but low: a late-afternoon sun
        assert sun[1] < 0.5


def test_unknown_bundled_name_lists_the_bundled_scenes() -> None:
    with pytest.raises(SceneError) as info:
        load_scene("skyy")
    message = str(info.value)
    assert "\n" not in message
    assert "did you mean 'sky'?" in message and "sky" in message.split("bundled scenes:")[1]


def test_missing_scene_file() -> None:
    with pytest.raises(SceneError, match="not found"):
        load_scene("/nonexistent/folder/x.toml")


def test_toml_syntax_error_gives_line_and_column(tmp_path: Path) -> None:
    path = tmp_path / "bad.toml"
    path.write_text("[render]\nfps = = 3\n")
    with pytest.raises(SceneError) as info:
        load_scene(path)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(str(path))
    assert "TOML syntax error" in message and "line 2" in message and "column" in message


def test_scene_error_pickles() -> None:
    err = SceneError("f.toml", "render.fps", 0, "a finite number in 1..240")
    again = pickle.loads(pickle.dumps(err))
    assert (again.file, again.key, again.value, str(again)) == ("f.toml", "render.fps", 0,
                                                                 str(err))


# ---------------------------------------------------------------------------------------------
# unknown keys and tables


def test_unknown_key_suggests_the_close_one() -> None:
    err = scene_error("[camera]\nfvo = 60\n", "camera.fvo")
    assert "did you mean 'fov'?" in str(err)
    assert err.value == 60


def test_unknown_key_far_from_everything_lists_the_allowed_keys() -> None:
    err = scene_error("[sky]\nbanana = 1\n", "sky.banana")
    assert "allowed:" in str(err) and "sun_size" in str(err)


def test_unknown_key_in_a_keyframe() -> None:
    err = scene_error("[[camera.path]]\ntime = 0\nposition = [0, 0, 1]\ntarget = [0, 0, 0]\n"
                "tagret = [1, 1, 1]\n", "camera.path[0].tagret")
    assert "did you mean 'target'?" in str(err)


def test_unknown_table_suggests_the_close_one() -> None:
    err = scene_error("[skyy]\nzenith = [0, 0, 1]\n", "skyy")
    assert "unknown section" in str(err) and "did you mean 'sky'?" in str(err)


def test_unknown_top_level_key_points_at_its_section() -> None:
    err = scene_error("fps = 30\n", "fps")
    assert "did you mean 'render.fps'?" in str(err)


def test_section_that_is_not_a_table() -> None:
    scene_error("render = 5\n", "render")
    scene_error("[[render]]\nfps = 3\n", "render")


def test_path_that_is_not_an_array_of_tables() -> None:
    scene_error("[camera]\npath = 5\n", "camera.path")
    scene_error("[camera]\npath = [1, 2]\n", "camera.path[0]")


# ---------------------------------------------------------------------------------------------
# types


@pytest.mark.parametrize(("text", "key", "words"), [
    ('[render]\nfps = "fast"\n', "render.fps", "got string"),
    ("[render]\nseed = 1.0\n", "render.seed", "got float"),
    ("[render]\nseed = true\n", "render.seed", "got boolean"),
    ("[sky]\nsun_size = true\n", "sky.sun_size", "got boolean"),
    ("[render]\nsize = [640, 360.0]\n", "render.size", "element [1]"),
    ("[render]\nsize = [640]\n", "render.size", "got 1 elements"),
    ("[render]\nsize = [640, 360, 3]\n", "render.size", "got 3 elements"),
    ("[light]\ncolor = 1.0\n", "light.color", "got float"),
    ("[camera]\npath_interp = 3\n", "camera.path_interp", "got integer"),
    ("[render]\nfps = 1979-05-27\n", "render.fps", "got date/time"),
])
def test_wrong_types(text: str, key: str, words: str) -> None:
    assert words in str(scene_error(text, key))


def test_int_accepted_for_float_and_big_int_rejected_for_float() -> None:
    assert parse_text("[render]\nfps = 60\n").render.fps == 60.0
    scene_error("[render]\nfps = 9223372036854775807\n", "render.fps")


@pytest.mark.parametrize("literal", ["nan", "inf", "-inf", "+nan"])
def test_nan_and_inf_are_rejected_with_the_key_named(literal: str) -> None:
    assert "NaN and inf" in str(scene_error(f"[sky]\nexposure = {literal}\n", "sky.exposure"))
    assert "element [1]" in str(scene_error(f"[camera]\nposition = [0, {literal}, 1]\n",
                                      "camera.position"))
    scene_error(f"[camera]\nfar = {literal}\n", "camera.far")
    scene_error(f"[light]\ndirection = [{literal}, 0, 0]\n", "light.direction")


def test_choice_suggests_the_close_value() -> None:
    assert "did you mean 'smooth'?" in str(scene_error('[camera]\npath_interp = "smoth"\n',
                                                 "camera.path_interp"))


# ---------------------------------------------------------------------------------------------
# ranges and relations


@pytest.mark.parametrize(("text", "key"), [
    ("[render]\nsize = [15, 360]\n", "render.size"),
    ("[render]\nsize = [640, 8193]\n", "render.size"),
    ("[render]\nfps = 0.5\n", "render.fps"),
    ("[render]\nfps = 241\n", "render.fps"),
    ("[render]\nseed = -1\n", "render.seed"),
    ("[render]\nseed = 2147483648\n", "render.seed"),
    ("[render]\nbackground = [0, 1.5, 0]\n", "render.background"),
    ("[camera]\nfov = 0.5\n", "camera.fov"),
    ("[camera]\nfov = 180\n", "camera.fov"),
    ("[camera]\nnear = 0\n", "camera.near"),
    ("[camera]\nposition = [2e7, 0, 0]\n", "camera.position"),
    ("[camera]\nup = [0, 0, 0]\n", "camera.up"),
    ("[light]\ndirection = [0, 0, 0]\n", "light.direction"),
    ("[light]\nintensity = -0.1\n", "light.intensity"),
    ("[light]\nambient = 1.01\n", "light.ambient"),
    ("[sky]\nsun_size = 0.01\n", "sky.sun_size"),
    ("[sky]\nsun_size = 21\n", "sky.sun_size"),
    ("[sky]\nsun_glow = 2\n", "sky.sun_glow"),
    ("[sky]\nsun_intensity = 101\n", "sky.sun_intensity"),
    ("[sky]\nexposure = 0\n", "sky.exposure"),
    ("[sky]\nzenith = [-0.1, 0, 0]\n", "sky.zenith"),
    ("[[camera.path]]\ntime = -1\nposition = [0, 0, 1]\ntarget = [0, 0, 0]\n",
     "camera.path[0].time"),
    ("[[camera.path]]\ntime = 0\nposition = [0, 0, 1]\ntarget = [0, 0, 0]\nfov = 200\n",
     "camera.path[0].fov"),
])
def test_out_of_range(text: str, key: str) -> None:
    assert "unknown" not in str(scene_error(text, key))


def test_range_message_says_what_is_allowed() -> None:
    assert str(scene_error("[sky]\nsun_size = 30\n", "sky.sun_size")).endswith(
        "sky.sun_size = 30: a finite number in 0.05..20")


def test_far_must_exceed_near() -> None:
    assert "camera.near" in str(scene_error("[camera]\nnear = 5\nfar = 5\n", "camera.far"))
    scene_error("[camera]\nnear = 5\nfar = 1\n", "camera.far")


def test_position_must_differ_from_target() -> None:
    scene_error("[camera]\nposition = [0, 1, 0]\ntarget = [0, 1, 0]\n", "camera.position")
    scene_error("[[camera.path]]\ntime = 0\nposition = [1, 1, 1]\ntarget = [1, 1, 1]\n",
          "camera.path[0].position")


def test_up_parallel_to_view_is_rejected() -> None:
    scene_error("[camera]\nposition = [0, 5, 0]\ntarget = [0, 0, 0]\n", "camera.up")
    scene_error("[[camera.path]]\ntime = 0\nposition = [0, 1, 5]\ntarget = [0, 0, 0]\n"
          "[[camera.path]]\ntime = 1\nposition = [0, 9, 0]\ntarget = [0, 0, 0]\n",
          "camera.path[1].target")


def test_huge_and_tiny_direction_components_normalize_cleanly() -> None:
    cfg = parse_text("[light]\ndirection = [1e300, 1e300, 0]\n[camera]\nup = [0, 1e-310, 0]\n")
    assert cfg.light.direction == pytest.approx((math.sqrt(0.5), math.sqrt(0.5), 0.0))
    assert cfg.camera.up == (0.0, 1.0, 0.0)


def _path(*times: float) -> str:
    return "".join(f"[[camera.path]]\ntime = {t}\nposition = [{i}, 1, 5]\ntarget = [0, 1, 0]\n"
                   for i, t in enumerate(times))


def test_path_times_must_strictly_increase() -> None:
    assert "camera.path[1].time" in str(scene_error(_path(0, 2, 2), "camera.path[2].time"))
    scene_error(_path(0, 3, 1), "camera.path[2].time")


def test_keyframe_required_keys() -> None:
    err = scene_error("[[camera.path]]\ntime = 0\nposition = [0, 0, 1]\n", "camera.path[0].target")
    assert "required" in str(err) and "<missing>" in str(err)


# ---------------------------------------------------------------------------------------------
# asset paths


def _scene_dir(tmp_path: Path) -> Path:
    scenes = tmp_path / "scenes"
    scenes.mkdir()
    return scenes


def test_asset_relative_to_the_scene_folder(tmp_path: Path) -> None:
    scenes = _scene_dir(tmp_path)
    (scenes / "grad.png").write_bytes(PNG_BYTES)
    cfg = parse_text('[sky]\ngradient = "grad.png"\n', scenes / "s.toml")
    assert cfg.sky.gradient == (scenes / "grad.png").resolve()
    assert cfg.sky.gradient.is_absolute()


def test_asset_falls_back_to_the_bundled_assets_folder(tmp_path: Path) -> None:
    cfg = parse_text('[sky]\ngradient = "palettes/sky_default.png"\n',
                     _scene_dir(tmp_path) / "s.toml")
    assert cfg.sky.gradient == PALETTE.resolve()


def test_missing_asset(tmp_path: Path) -> None:
    err = scene_error('[sky]\ngradient = "nope.png"\n', "sky.gradient",
                      _scene_dir(tmp_path) / "s.toml")
    assert "not found" in str(err)


def test_asset_with_the_wrong_extension(tmp_path: Path) -> None:
    scenes = _scene_dir(tmp_path)
    (scenes / "grad.jpg").write_bytes(PNG_BYTES)
    assert ".png" in str(scene_error('[sky]\ngradient = "grad.jpg"\n', "sky.gradient",
                               scenes / "s.toml"))


def test_asset_that_is_not_a_png(tmp_path: Path) -> None:
    scenes = _scene_dir(tmp_path)
    (scenes / "fake.png").write_text("not an image")
    scene_error('[sky]\ngradient = "fake.png"\n', "sky.gradient", scenes / "s.toml")


def test_asset_dotdot_escape_is_rejected(tmp_path: Path) -> None:
    scenes = _scene_dir(tmp_path)
    (tmp_path / "secret.png").write_bytes(PNG_BYTES)
    err = scene_error('[sky]\ngradient = "../secret.png"\n', "sky.gradient", scenes / "s.toml")
    assert "inside" in str(err)


def test_asset_absolute_path_outside_is_rejected(tmp_path: Path) -> None:
    scenes = _scene_dir(tmp_path)
    outside = tmp_path / "elsewhere" / "x.png"
    outside.parent.mkdir()
    outside.write_bytes(PNG_BYTES)
    scene_error(f'[sky]\ngradient = "{outside}"\n', "sky.gradient", scenes / "s.toml")
    # an absolute path inside the scene folder is fine
    (scenes / "ok.png").write_bytes(PNG_BYTES)
    cfg = parse_text(f'[sky]\ngradient = "{scenes / "ok.png"}"\n', scenes / "s.toml")
    assert cfg.sky.gradient == (scenes / "ok.png").resolve()


@pytest.mark.skipif(not hasattr(os, "symlink"), reason="no symlinks on this platform")
def test_asset_symlink_escape_is_rejected(tmp_path: Path) -> None:
    scenes = _scene_dir(tmp_path)
    (tmp_path / "outside.png").write_bytes(PNG_BYTES)
    (scenes / "link.png").symlink_to(tmp_path / "outside.png")
    err = scene_error('[sky]\ngradient = "link.png"\n', "sky.gradient", scenes / "s.toml")
    assert str((tmp_path / "outside.png").resolve()) in str(err)


# ---------------------------------------------------------------------------------------------
# overrides


def test_with_overrides_replaces_and_validates() -> None:
    cfg = parse_text("[sky]\n")
    new = with_overrides(cfg, size=(256, 144), fps=60, seed=3)
    assert new.render.size == (256, 144) and new.render.fps == 60.0 and new.render.seed == 3
    assert new.sky == cfg.sky and new.camera == cfg.camera and cfg.render.size == (640, 360)
    assert with_overrides(cfg) is cfg
    assert with_overrides(cfg, fps=12).render.size == (640, 360)


@pytest.mark.parametrize(("kwargs", "key"), [
    ({"size": (0, 0)}, "render.size"),
    ({"size": (640,)}, "render.size"),
    ({"fps": math.nan}, "render.fps"),
    ({"fps": 1000.0}, "render.fps"),
    ({"seed": -5}, "render.seed"),
    ({"seed": 1.5}, "render.seed"),
])
def test_with_overrides_rejects_bad_values(kwargs: dict[str, object], key: str) -> None:
    with pytest.raises(SceneError) as info:
        with_overrides(parse_text(""), **kwargs)  # type: ignore[arg-type]
    assert info.value.key == key and key in str(info.value) and "\n" not in str(info.value)
    assert "(override)" in info.value.file


# ---------------------------------------------------------------------------------------------
# camera paths


def _cam(times: tuple[float, ...], xs: tuple[float, ...], interp: str = "linear",
         fovs: tuple[float | None, ...] | None = None) -> CameraSection:
    fovs = fovs or (None,) * len(times)
    text = "".join(f"[[camera.path]]\ntime = {t}\nposition = [{x}, 1, 5]\ntarget = [0, 1, 0]\n"
                   + (f"fov = {f}\n" if f is not None else "")
                   for t, x, f in zip(times, xs, fovs, strict=True))
    return parse_text(f'[camera]\npath_interp = "{interp}"\nfov = 40\n' + text).camera


def test_camera_without_path_is_static() -> None:
    cam = CameraSection()
    for t in (-1.0, 0.0, 5.0):
        assert cam.at(t) == (cam.position, cam.target, cam.up, cam.fov)


@pytest.mark.parametrize("interp", ["linear", "smooth"])
def test_camera_path_hits_keyframes_and_clamps_at_the_ends(interp: str) -> None:
    cam = _cam((1.0, 2.0, 4.0), (0.0, 1.0, 5.0), interp, (None, 60.0, None))
    for t, x, fov in ((1.0, 0.0, 40.0), (2.0, 1.0, 60.0), (4.0, 5.0, 40.0)):
        pos, tgt, up, f = cam.at(t)
        # tolerance: one Hermite/lerp evaluation in float64
        assert pos == pytest.approx((x, 1.0, 5.0), abs=1e-12) and f == pytest.approx(fov)
        assert tgt == (0.0, 1.0, 0.0) and up == (0.0, 1.0, 0.0)
    assert cam.at(-3.0) == cam.at(1.0)
    assert cam.at(99.0) == cam.at(4.0)


def test_camera_linear_between_keyframes() -> None:
    cam = _cam((0.0, 2.0, 4.0), (0.0, 2.0, 10.0), "linear")
    assert cam.at(1.0)[0][0] == pytest.approx(1.0, abs=1e-12)
    assert cam.at(3.0)[0][0] == pytest.approx(6.0, abs=1e-12)
    assert cam.at(0.5)[3] == 40.0  # keyframes without fov use camera.fov


def test_camera_smooth_eases_and_differs_from_linear() -> None:
    lin = _cam((0.0, 2.0), (0.0, 2.0), "linear")
    smo = _cam((0.0, 2.0), (0.0, 2.0), "smooth")
    # two keys, zero end tangents -> smoothstep: x(u) = 2 * (3u^2 - 2u^3)
    for t in (0.25, 0.5, 1.0, 1.5):
        u = t / 2.0
        assert smo.at(t)[0][0] == pytest.approx(2.0 * (3 * u * u - 2 * u**3), abs=1e-12)
    assert smo.at(1.0)[0][0] == pytest.approx(lin.at(1.0)[0][0], abs=1e-12)  # symmetric
    assert smo.at(0.25)[0][0] < lin.at(0.25)[0][0]  # eases in
    assert smo.at(1.75)[0][0] > lin.at(1.75)[0][0]  # eases out


def test_camera_smooth_is_continuous_in_velocity_at_interior_keys() -> None:
    cam = _cam((0.0, 1.0, 3.0), (0.0, 1.0, 5.0), "smooth")
    h = 1e-6
    left = (cam.at(1.0)[0][0] - cam.at(1.0 - h)[0][0]) / h
    right = (cam.at(1.0 + h)[0][0] - cam.at(1.0)[0][0]) / h
    # Catmull-Rom tangent at the key: (5 - 0) / (3 - 0); tolerance: finite difference O(h)
    assert left == pytest.approx(5.0 / 3.0, abs=1e-4)
    assert right == pytest.approx(5.0 / 3.0, abs=1e-4)


def test_camera_smooth_fov_overshoot_is_clamped() -> None:
    cam = _cam((0.0, 1.0, 1.1, 2.0), (0.0, 1.0, 2.0, 3.0), "smooth", (1.0, 1.0, 179.0, 179.0))
    fovs = [cam.at(i / 100)[3] for i in range(201)]
    assert all(1.0 <= f <= 179.0 for f in fovs)


def test_camera_time_nan_is_an_error() -> None:
    with pytest.raises(ValueError):
        _cam((0.0, 1.0), (0.0, 1.0)).at(math.nan)


def test_single_keyframe_path() -> None:
    cam = _cam((2.0,), (3.0,), "smooth")
    assert cam.at(0.0)[0] == (3.0, 1.0, 5.0) == cam.at(10.0)[0]


# ---------------------------------------------------------------------------------------------
# reference


@dataclasses.dataclass(frozen=True)
class DocTable:
    """A table the scene reference must document: its heading, the class whose keys it lists,
    and the TOML that opens it in a scene (``None`` for the shared noise table, documented
    once for every pass)."""

    title: str
    cls: type
    opener: str | None


def documented_tables(specs=BUILTIN) -> list[DocTable]:
    """Every table of the scene schema, walked from the section declarations: each section
    (``[name]``, or ``[[name]]`` for one written as a top-level array of tables), each nested
    array of tables ``[[a.b]]`` and nested table ``[a.b]``, and each shared table once."""
    found: list[DocTable] = []
    shared: dict[str, type] = {}

    def walk(cls: type, path: str, opener: str | None, array: bool) -> None:
        found.append(DocTable(f"[[{path}]]" if array else f"[{path}]", cls, opener))
        for f in spec_fields(cls):
            kind = f.metadata["spec"].kind
            sub = f"{path}.{f.name}"
            if isinstance(kind, Tables):
                walk(kind.cls, sub, f"{opener}[[{sub}]]\n", True)
            elif isinstance(kind, Table) and kind.doc_title:
                shared.setdefault(kind.doc_title, kind.cls)
            elif isinstance(kind, Table):
                walk(kind.cls, sub, f"{opener}[{sub}]\n", False)

    for decl in scene_decls(specs):
        items = items_kind(decl.cls)
        if items is not None:
            walk(items.cls, decl.name, f"[[{decl.name}]]\n", True)
        else:
            walk(decl.cls, decl.name, f"[{decl.name}]\n", False)
    found += [DocTable(title, cls, None) for title, cls in shared.items()]
    return found


def reference_rows(text: str) -> dict[str, dict[str, list[str]]]:
    """The reference's tables as heading -> key -> [type, default, allowed, description]."""
    tables: dict[str, dict[str, list[str]]] = {}
    for part in text.split("\n### ")[1:]:
        heading, _, body = part.partition("\n")
        rows = {}
        for line in body.splitlines():
            if line.startswith("| `"):
                key, *cells = line[2:-2].split(" | ", 4)
                rows[key.strip("`")] = cells
        heading = heading.strip()
        tables[heading[1:-1] if heading.startswith("`[") else heading] = rows
    return tables


def _plain(value: object) -> object:
    """A settings value as TOML reads it (tuples as lists, tables as dicts without the keys
    their shape does not use: a scene may not write those)."""
    if dataclasses.is_dataclass(value):
        fields = dataclasses.fields(value)
        skip = unused_keys(type(value), {f.name: getattr(value, f.name) for f in fields})
        return {f.name: _plain(getattr(value, f.name)) for f in fields if f.name not in skip}
    if isinstance(value, tuple | list):
        return [_plain(v) for v in value]
    return value


REFERENCE = reference_markdown()
ROWS = reference_rows(REFERENCE)
KEYS = [(t, f) for t in documented_tables() for f in spec_fields(t.cls)]
def test_reference_documents_every_table_of_the_schema_and_no_other() -> None:
    """The headings are exactly the schema's tables (the shared noise table once), each with
    exactly its class's keys, in declaration order."""
    tables = documented_tables()
    assert [t.title for t in tables] == list(ROWS)
    for t in tables:
        assert list(ROWS[t.title]) == [f.name for f in spec_fields(t.cls)], t.title
    assert REFERENCE.count("### `noise` sub-table of a pass") == 1


@pytest.mark.parametrize("table, field", [
    pytest.param(t, f, id=f"{t.title}.{f.name}") for t, f in KEYS])
def test_reference_row_states_the_key_as_the_schema_does(table: DocTable,
                                                         field: dataclasses.Field) -> None:
    """Each key's row: its kind's type name, what its kind allows, its doc, and its default -
    "required", the field's own default text, "none", or a TOML literal that reads back as
    the declared default and, written into a scene, changes nothing of what the scene parses
    to (the documented default is the one a scene gets)."""
    spec = field.metadata["spec"]
    kind = spec.kind
    type_name, default, allowed, doc = ROWS[table.title][field.name]
    assert (type_name, doc) == (kind.type_name, spec.doc)
    if isinstance(kind, Tables):
        assert allowed == f"see `[[{table.title.strip('[]')}.{field.name}]]`"
    elif isinstance(kind, Table) and not kind.doc_title:
        assert allowed.startswith(f"see `[{table.title.strip('[]')}.{field.name}]`")
    else:
        assert allowed == kind.range_text()
    if spec.required or spec.default_doc or spec.default is None:
        expected = ("required" if spec.required else spec.default_doc or "none")
        assert default == expected
        return
    if isinstance(kind, Table) and default == "the table's defaults":
        default = "`{}`"
    assert default.startswith("`") and default.endswith("`"), default
    literal = default[1:-1]
    if isinstance(kind, Table):
        written = tomllib.loads(f"x = {literal}")["x"]
        assert {**_plain(kind.cls()), **written} == _plain(kind.default)
    else:
        assert tomllib.loads(f"x = {literal}")["x"] == _plain(spec.default)
    if table.opener is None:
        return                  # the shared table: each pass's own defaults are in its row
    source = paths.ASSETS_ROOT / "scenes" / "reference_test.toml"
    opener = table.opener + _shape_using(table.cls, field.name)
    base = parse_scene(opener, source)
    assert parse_scene(f"{opener}{field.name} = {literal}\n", source) == base


def _shape_using(cls: type, name: str) -> str:
    """A line choosing a shape that uses key ``name`` when the table's default shape does not
    (``UsedBy``: a scene may not write it then), else nothing."""
    for rule in getattr(cls, "RULES", ()):
        if isinstance(rule, UsedBy) and name in rule.unused(getattr(cls(), rule.selector)):
            return f'{rule.selector} = "{dict(rule.uses)[name][0]}"\n'
    return ""


def test_reference_rows_are_read_back_whole() -> None:
    """The row reader splits real rows into exactly four cells after the key (a reader that
    dropped or merged cells would make the row checks vacuous)."""
    rows = reference_rows(REFERENCE)
    assert sum(len(r) for r in rows.values()) == len(KEYS)
    assert rows["[render]"]["size"] == ["array of 2 ints", "`[640, 360]`", "each 16..8192",
                                        "image width and height in pixels"]
    assert rows["[[camera.path]]"]["time"][1] == "required"
    assert rows["[[camera.path]]"]["fov"][1] == "`camera.fov`"


def test_reference_lists_every_section_of_scene_config() -> None:
    text = reference_markdown()
    decls = scene_decls(BUILTIN)
    assert [d.name for d in decls] == ["render", "camera", "light", *(s.name for s in BUILTIN)]
    for d in decls:
        title = f"[[{d.name}]]" if items_kind(d.cls) is not None else f"[{d.name}]"
        assert f"### `{title}`" in text


def _dot(a: tuple[float, ...] | list[float], b: tuple[float, ...] | list[float]) -> float:
    return sum(x * y for x, y in zip(a, b, strict=True))


def _cross(a: tuple[float, ...] | list[float], b: tuple[float, ...] | list[float]) -> list[float]:
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _unit(v: list[float]) -> list[float]:
    n = math.sqrt(_dot(v, v))
    return [c / n for c in v]


@pytest.mark.parametrize(("shape", "key", "value"), [
    ("point", "normal", "[0.0, 0.0, 1.0]"),
    ("sphere", "normal", "[0.0, 1.0, 0.0]"),        # its default, but written
])
def test_an_emitter_key_its_shape_does_not_use_is_an_error(shape: str, key: str,
                                                           value: str) -> None:
    """A point or a sphere emitter has no normal: written, it is a one-line error naming the
    shape. A point's radius is used (it sizes the heat it feeds the grid fluid), and the keys
    a shape uses are fine, written or not."""
    head = "[particles]\n[[particles.emitters]]\nshape = \"disk\"\nnormal = [1.0, 0.0, 0.0]\n"
    text = head + f"[[particles.emitters]]\nshape = \"{shape}\"\n{key} = {value}\n"
    err = scene_error(text, f"particles.emitters[1].{key}")
    assert err.allowed == f'not used by shape "{shape}"', str(err)
    ok = parse_text("[particles]\n[[particles.emitters]]\nshape = \"point\"\nradius = 0.4\n")
    assert ok.particles.emitters[0].radius == 0.4
    assert parse_text(head).particles.emitters[0].normal == (1.0, 0.0, 0.0)


@pytest.mark.parametrize("name", bundled_scenes())
def test_every_bundled_scene_loads_and_writes_only_keys_its_entries_use(name: str) -> None:
    """The bundled scenes load (none sets a key its solid's or emitter's shape ignores)."""
    assert load_scene(name).source is not None
