"""The sky pass through the scene host: golden image, determinism, what gets built."""

from __future__ import annotations

import re
from contextlib import AbstractContextManager
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from noisefx.scene.host import SceneHost
from noisefx.scene.loader import load_scene, parse_scene
from noisefx.scene.overrides import with_overrides
from noisefx.testing import Golden
from tests.frames import hosted
from tests.scenes import GOLDEN_FRAME, GOLDEN_SIZE, read_png, run_cli, xvfb


def sky_host(ctx) -> AbstractContextManager[SceneHost]:
    """A host for the bundled sky scene at the golden size, released after the block."""
    return hosted(ctx, with_overrides(load_scene("sky"), size=GOLDEN_SIZE))


@pytest.mark.gl41
def test_sky_golden(ctx, golden: Golden) -> None:
    with sky_host(ctx) as host:
        host.frame(GOLDEN_FRAME)
        golden("sky", host.read_rgb())


def test_same_frame_is_pixel_identical_and_time_moves_the_camera(ctx) -> None:
    with sky_host(ctx) as host:
        host.frame(GOLDEN_FRAME)
        first = host.read_rgb()
        host.frame(0)
        other = host.read_rgb()
        host.frame(GOLDEN_FRAME)
        again = host.read_rgb()
    assert np.array_equal(first, again)
    assert not np.array_equal(first, other)  # the camera path pans


def test_sky_scene_builds_only_the_sky_program(ctx) -> None:
    with sky_host(ctx) as host:
        built = host.built()
        total = host.res.total_bytes()
    programs = [b.name for b in built if b.kind == "program"]
    assert programs == ["sky/sky.vert+sky/sky.frag",           # the sky at the far plane
                        "common/fullscreen.vert+output/output.frag"]   # the host's output step
    textures = sorted(b.name for b in built if b.kind == "texture")
    # no gradient texture (none asked for), no depth copy (no translucent pass), no noise tables
    assert textures == ["target/depth", "target/hdr", "target/output"]
    assert [b.name for b in built if b.kind == "buffer"] == []
    w, h = GOLDEN_SIZE
    # RGBA16F HDR + 32-bit depth + RGBA8 output
    assert total == w * h * (8 + 4 + 4)


def test_scene_without_sections_builds_no_program(ctx, tmp_path: Path) -> None:
    config = parse_scene("[render]\nsize = [64, 32]\nbackground = [0.5, 0.25, 1.0]\n",
                         tmp_path / "empty.toml")
    with hosted(ctx, config) as host:
        names = host.pass_names()
        programs = [b.name for b in host.built() if b.kind == "program"]
        host.frame(0)
        pixel = host.read_rgb()[0, 0]
    assert names == []
    assert programs == ["common/fullscreen.vert+output/output.frag"]  # only the output step
    # the background is linear light like everything else: decode (gamma 2.2), tone map
    # (identity below 0.8, shoulder above), encode; written out here, not by the shader
    linear = np.array([0.5, 0.25, 1.0]) ** 2.2
    mapped = np.where(linear < 0.8, linear, 0.8 + 0.2 * (1.0 - np.exp(-(linear - 0.8) / 0.2)))
    expected = np.round(mapped ** (1 / 2.2) * 255)
    assert np.abs(pixel.astype(float) - expected).max() <= 1, (pixel, expected)
    # in-range colours come out as given (within the rounding of one 8-bit level)
    assert np.abs(pixel[:2].astype(float) - [0.5 * 255, 0.25 * 255]).max() <= 1


def test_gradient_asset_is_sampled(ctx, tmp_path: Path) -> None:
    # a two-colour gradient: pure red at the top (zenith), pure green at the bottom (horizon)
    column = np.zeros((64, 4, 3), dtype=np.uint8)
    column[:32, :, 0] = 255
    column[32:, :, 1] = 255
    Image.fromarray(column).save(tmp_path / "grad.png")
    text = ("[camera]\nposition = [0, 0, 0]\ntarget = [0, 1, 0.001]\nup = [0, 0, 1]\n"
            "fov = 20\n[light]\ndirection = [0, -1, 0.2]\n"
            "[sky]\ngradient = \"grad.png\"\nsun_glow = 0\nsun_intensity = 0\n")
    with hosted(ctx, with_overrides(parse_scene(text, tmp_path / "g.toml"), size=(32, 32))) as host:
        built = [b.name for b in host.built()]
        host.frame(0)
        centre = host.read_rgb()[16, 16].astype(int)
    assert "sky/gradient" in built
    # looking straight up samples the top of the column: red, no green
    assert centre[0] > 200 and centre[1] < 30, centre


@pytest.mark.gl41
def test_osmesa_renders_the_sky_scene(tmp_path: Path, golden: Golden) -> None:
    """The OSMesa fallback draws the same frame (compared with the same golden, under the
    renderer string OSMesa reports: the same-renderer rules when it is the golden's; never
    written, test_sky_golden writes the golden)."""
    result = run_cli("capture", "sky", "--backend", "osmesa", "--frame", str(GOLDEN_FRAME),
                     "--size", "x".join(map(str, GOLDEN_SIZE)), "--out", str(tmp_path))
    assert result.returncode == 0, result.stderr
    renderer = re.search(r"; osmesa: (.+)\)$", result.stderr.strip())
    assert renderer, result.stderr
    golden("sky", read_png(tmp_path / f"frame_{GOLDEN_FRAME:05d}.png"),
           renderer=renderer.group(1), update=False)


def test_window_shows_the_same_pixels_as_headless(tmp_path: Path) -> None:
    size = "x".join(map(str, GOLDEN_SIZE))
    shot = tmp_path / "window.png"
    with xvfb() as display:
        windowed = run_cli("demo", "sky", "--size", size, "--frame", str(GOLDEN_FRAME),
                           "--frames", "2", "--screenshot", str(shot), env={"DISPLAY": display})
    assert windowed.returncode == 0, windowed.stderr
    headless = run_cli("capture", "sky", "--size", size, "--frame", str(GOLDEN_FRAME),
                       "--out", str(tmp_path))
    assert headless.returncode == 0, headless.stderr
    window_rgb = read_png(shot)
    headless_rgb = read_png(tmp_path / f"frame_{GOLDEN_FRAME:05d}.png")
    assert window_rgb.shape == headless_rgb.shape
    assert np.array_equal(window_rgb, headless_rgb)


def test_resize_recreates_the_target_and_ignores_minimized(ctx) -> None:
    with sky_host(ctx) as host:
        host.resize((0, 0))  # a minimized window reports 0x0: keep the old target, draw nothing
        assert host.size == GOLDEN_SIZE
        host.resize((100, 50))
        host.frame(0)
        assert host.read_rgb().shape == (50, 100, 3)
        targets = [b.name for b in host.built() if b.name.startswith("target/")]
    # the old ones freed, the new ones made once
    assert sorted(targets) == ["target/depth", "target/fbo", "target/hdr", "target/output",
                               "target/output_fbo"]
