"""The golden rules (``noisefx.testing``) see small features and ignore rounding.

Synthetic images check each rule of :func:`noisefx.testing.compare` on its own, the
cross-driver margins against the same-renderer rules, and the golden files of
:func:`noisefx.testing.assert_matches_golden` (update, missing, failure images, the renderer
file, bad input); mutations of the real sky scene (sun disc removed from a copy of
``sky.frag``, sun moved by 3 px) must fail the comparison with ``tests/golden/sky.png`` while
the unmutated render passes it. The pytest plugin itself: ``tests/test_golden_plugin.py``.
"""

from __future__ import annotations

import math
import re
import shutil
from collections import deque
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from pyrr import matrix44

import noisefx.paths
from noisefx.scene.config import SceneConfig
from noisefx.scene.loader import load_scene, parse_scene
from noisefx.scene.overrides import with_overrides
from noisefx.testing import (
    CROSS_DRIVER,
    DEFAULT,
    DIFF_GAIN,
    Tolerance,
    assert_matches_golden,
    compare,
    largest_cluster,
)
from tests.frames import hosted
from tests.scenes import GOLDEN_FRAME, GOLDEN_SIZE

W, H = GOLDEN_SIZE
GOLDEN = Path(__file__).parent / "golden"


def smooth_image(seed: int = 1234) -> np.ndarray:
    """A 256x144 RGB gradient in 40..215 (no clipping of small changes), seeded texture."""
    y, x = np.mgrid[0:H, 0:W]
    base = np.stack([40 + 175 * x / (W - 1), 40 + 175 * y / (H - 1),
                     127 + 60 * np.sin(x / 17.0 + y / 11.0)], axis=-1)
    rng = np.random.default_rng(seed)
    return np.clip(np.rint(base) + rng.integers(-3, 4, base.shape), 0, 255).astype(np.uint8)


def shifted(image: np.ndarray, delta: np.ndarray) -> np.ndarray:
    return np.clip(image.astype(np.int16) + delta, 0, 255).astype(np.uint8)


def disc(image: np.ndarray, cx: float, cy: float, radius: float, color: int) -> np.ndarray:
    out = image.copy()
    y, x = np.mgrid[0:H, 0:W]
    out[(x + 0.5 - cx) ** 2 + (y + 0.5 - cy) ** 2 <= radius ** 2] = color
    return out


# -- the rules, one at a time ---------------------------------------------------------------

def test_identical_images_pass_with_all_numbers_zero() -> None:
    img = smooth_image()
    c = compare(img, img.copy())
    assert c.ok and c.failures() == []
    assert (c.rms, c.off, c.largest_cluster, c.max_diff) == (0.0, 0, 0, 0)
    assert c.cluster_box is None and c.bias == (0.0, 0.0, 0.0)


def test_noise_of_one_or_two_levels_on_every_pixel_passes() -> None:
    img = smooth_image()
    rng = np.random.default_rng(5)
    delta = rng.choice(np.array([-2, -1, 1, 2], dtype=np.int16), size=img.shape)
    c = compare(shifted(img, delta), img)
    assert c.ok, c.failures()
    assert c.off == 0 and c.max_diff == 2
    assert c.rms == pytest.approx(math.sqrt(2.5), abs=0.02)  # E[d^2] of {1, 4}, every channel
    assert max(abs(b) for b in c.bias) < 0.05                # zero-mean noise averages out


def test_a_handful_of_isolated_off_pixels_passes() -> None:
    img = smooth_image()
    changed = img.copy()
    spots = [(10, 10), (200, 30), (77, 120), (150, 75), (30, 140), (250, 5)]
    for x, y in spots:
        changed[y, x] = shifted(img[y, x], np.array([20, -20, 10], dtype=np.int16))
    c = compare(changed, img)
    assert c.ok, c.failures()
    assert (c.off, c.largest_cluster, c.max_diff) == (6, 1, 20)


def test_a_3x3_blob_changed_by_10_levels_fails() -> None:
    img = smooth_image()
    changed = img.copy()
    changed[60:63, 100:103] = shifted(img[60:63, 100:103], np.int16(10))
    c = compare(changed, img)
    assert not c.ok
    assert c.off == 9 and c.largest_cluster == 9 and c.cluster_box == (100, 60, 102, 62)
    assert c.max_diff == 10  # under max_diff: count and cluster rules catch it


def test_a_2x3_blob_fails_by_the_cluster_rule_alone() -> None:
    img = smooth_image()
    changed = img.copy()
    changed[20:22, 40:43] = shifted(img[20:22, 40:43], np.int16(-8))
    c = compare(changed, img)
    assert c.off == 6 <= DEFAULT.max_off and c.max_diff == 8
    assert len(c.failures()) == 1 and "cluster of 6" in c.failures()[0]


def test_a_single_pixel_changed_by_100_levels_fails() -> None:
    img = smooth_image()
    changed = img.copy()
    value = int(img[99, 33, 1])
    changed[99, 33, 1] = value - 100 if value >= 100 else value + 100
    c = compare(changed, img)
    assert (c.off, c.largest_cluster, c.max_diff_at) == (1, 1, (33, 99))
    assert len(c.failures()) == 1 and "difference of 100 levels" in c.failures()[0]


def test_nine_scattered_off_pixels_fail_by_the_count_rule_alone() -> None:
    img = smooth_image()
    changed = img.copy()
    for k in range(9):
        changed[10 + 14 * k, 5 + 27 * k] = shifted(img[10 + 14 * k, 5 + 27 * k], np.int16(5))
    c = compare(changed, img)
    assert c.largest_cluster == 1 and c.max_diff == 5
    assert c.failures() == [f"9 pixels off by > 2 (allowed {DEFAULT.max_off})"]


def test_a_uniform_shift_inside_atol_fails_by_the_bias_rule_alone() -> None:
    img = smooth_image()
    for level in (1, 2):
        c = compare(shifted(img, np.int16(level)), img)
        assert c.off == 0 and c.max_diff == level
        assert len(c.failures()) == 1 and "mean shift" in c.failures()[0]


def test_a_feature_moved_by_3_pixels_fails() -> None:
    sky = np.full((H, W, 3), (150, 170, 200), dtype=np.uint8)
    before = disc(sky, 120.5, 70.5, 3.4, 255)  # about the sky golden's sun disc: 37 px
    after = disc(sky, 123.5, 70.5, 3.4, 255)
    assert compare(before, disc(sky, 120.5, 70.5, 3.4, 255)).ok
    c = compare(after, before)
    assert not c.ok and c.largest_cluster > DEFAULT.max_cluster and c.max_diff > DEFAULT.max_diff


def test_tolerance_can_be_loosened_per_call() -> None:
    img = smooth_image()
    changed = img.copy()
    changed[0, 0] = shifted(img[0, 0], np.int16(100))
    assert not compare(changed, img).ok
    assert compare(changed, img, Tolerance(max_diff=100)).ok


def test_grayscale_images_and_shape_mismatch() -> None:
    gray = smooth_image()[..., 0]
    assert compare(gray, gray).bias == (0.0,)
    with pytest.raises(ValueError, match="shapes differ"):
        compare(gray, smooth_image())


# -- connected components --------------------------------------------------------------------

def _flood_fill_largest(mask: np.ndarray) -> int:
    """Plain 8-connected BFS: the reference for :func:`largest_cluster`."""
    seen = np.zeros_like(mask, dtype=bool)
    best = 0
    for start in zip(*np.nonzero(mask), strict=True):
        if seen[start]:
            continue
        seen[start] = True
        queue, size = deque([start]), 0
        while queue:
            y, x = queue.popleft()
            size += 1
            for dy in (-1, 0, 1):
                for dx in (-1, 0, 1):
                    ny, nx = y + dy, x + dx
                    if (0 <= ny < mask.shape[0] and 0 <= nx < mask.shape[1] and mask[ny, nx]
                            and not seen[ny, nx]):
                        seen[ny, nx] = True
                        queue.append((ny, nx))
        best = max(best, size)
    return best


def test_clusters_are_8_connected_and_merge_through_later_rows() -> None:
    diagonal = np.eye(5, dtype=bool)
    assert largest_cluster(diagonal) == (5, (0, 0, 4, 4))
    u_shape = np.zeros((4, 7), dtype=bool)  # two arms joined only by the bottom row
    u_shape[:3, 1] = u_shape[:3, 5] = True
    u_shape[3, 1:6] = True
    assert largest_cluster(u_shape) == (11, (1, 0, 5, 3))
    apart = np.zeros((3, 6), dtype=bool)
    apart[0, 0] = apart[2, 2] = apart[1, 4:6] = True  # gaps of one pixel: three clusters
    assert largest_cluster(apart) == (2, (4, 1, 5, 1))
    assert largest_cluster(np.zeros((3, 3), dtype=bool)) == (0, None)


@pytest.mark.parametrize("density", [0.05, 0.2, 0.45, 0.6])
def test_largest_cluster_equals_a_flood_fill_on_random_masks(density: float) -> None:
    rng = np.random.default_rng(int(density * 100))
    for _ in range(20):
        mask = rng.random((int(rng.integers(1, 30)), int(rng.integers(1, 40)))) < density
        assert largest_cluster(mask)[0] == _flood_fill_largest(mask)


# -- bad input and the cross-driver margins -------------------------------------------------

@pytest.mark.parametrize(("actual", "message"), [
    (np.zeros((4, 4, 3), dtype=np.float32), r"uint8 array, got float32 \(4, 4, 3\)"),
    (np.zeros((2, 4, 4, 3), dtype=np.uint8), r"got uint8 \(2, 4, 4, 3\)"),
    (np.zeros((0, 4), dtype=np.uint8), r"non-empty"),
    ([[0, 1], [2, 3]], "numpy array, got list"),
])
def test_bad_images_are_one_line_value_errors(actual, message: str) -> None:
    with pytest.raises(ValueError, match=message) as caught:
        compare(actual, np.zeros((4, 4, 3), dtype=np.uint8))
    assert "\n" not in str(caught.value) and str(caught.value).startswith("actual: ")


@pytest.mark.parametrize("field", ["atol", "max_off", "max_cluster", "max_diff", "max_bias"])
def test_a_negative_or_non_numeric_tolerance_is_refused(field: str) -> None:
    for bad in (-1, float("nan"), "2", True):
        with pytest.raises(ValueError, match=f"Tolerance.{field} must be a finite number"):
            Tolerance(**{field: bad})


def test_the_cross_driver_margins_pass_rounding_and_edges_and_still_fail_a_3x3() -> None:
    """What the cross-driver margins add over DEFAULT, one rule at a time; what neither lets
    through (a 3x3 feature)."""
    img = smooth_image()
    once = shifted(img, np.int16(1))                     # unorm8 rounded the other way
    assert not compare(once, img).ok and compare(once, img, CROSS_DRIVER).ok
    rng = np.random.default_rng(7)                       # +-1 of rounding on top of +-3 noise
    noisy = shifted(img, rng.choice(np.array([-4, -3, 3, 4], dtype=np.int16), size=img.shape))
    c = compare(noisy, img, CROSS_DRIVER)
    assert c.ok and c.max_diff == 4 and not compare(noisy, img).ok
    edge = img.copy()                                    # 8 px of a shallow edge flipped
    edge[70, 100:108] = 255 - img[70, 100:108]
    assert not compare(edge, img).ok and compare(edge, img, CROSS_DRIVER).ok
    blob = img.copy()
    blob[60:63, 100:103] = shifted(img[60:63, 100:103], np.int16(10))
    c = compare(blob, img, CROSS_DRIVER)
    assert c.failures() == [f"a cluster of 9 off pixels at x, y (100, 60, 102, 62) "
                            f"(allowed {CROSS_DRIVER.max_cluster})", ]


# -- assert_matches_golden: update, missing, renderer, failure images ------------------------

def no_gl(monkeypatch) -> None:
    """Fail the test if the shared GL context is asked for (the renderer must be lazy)."""
    import noisefx.gl.shared

    def refuse(*_args: object) -> None:
        raise AssertionError("the shared GL context was asked for")

    monkeypatch.setattr(noisefx.gl.shared, "shared_context", refuse)


def test_golden_update_missing_and_failure_files(tmp_path: Path, monkeypatch) -> None:
    no_gl(monkeypatch)
    path, results = tmp_path / "golden" / "synthetic.png", tmp_path / "results"
    img = smooth_image()
    with pytest.raises(AssertionError, match="missing: make it with `pytest --update-goldens`"):
        assert_matches_golden(img, path, renderer="test renderer", results_dir=results)
    assert assert_matches_golden(img, path, update=True, renderer="test renderer") is None
    assert (tmp_path / "golden" / "synthetic.renderer.txt").read_text() == "test renderer\n"
    assert np.array_equal(np.asarray(Image.open(path)), img)
    result = assert_matches_golden(img, path, renderer="test renderer", results_dir=results)
    assert result is not None and result.ok and result.tolerance == DEFAULT and result.note == ""
    assert not results.exists()
    blob = img.copy()
    blob[5:8, 5:8] = shifted(img[5:8, 5:8], np.int16(30))
    with pytest.raises(AssertionError, match="cluster of 9") as caught:
        assert_matches_golden(blob, path, renderer="test renderer", results_dir=results)
    message = str(caught.value)
    for part in ("golden synthetic: ", "RMS ", "max diff 30 at", "golden from test renderer",
                 "this run test renderer", f"images in {results}"):
        assert part in message, message
    diff = np.asarray(Image.open(results / "synthetic.diff.png"))
    assert diff[6, 6, 0] == 255 and diff[0, 0, 0] == 0 and DIFF_GAIN * 30 > 255
    assert np.array_equal(np.asarray(Image.open(results / "synthetic.actual.png")), blob)
    assert np.array_equal(np.asarray(Image.open(results / "synthetic.expected.png")), img)
    assert assert_matches_golden(img, path, renderer="test renderer", results_dir=results)
    assert list(results.iterdir()) == []                 # a pass clears the stale images


def test_a_golden_from_another_renderer_uses_the_cross_driver_margins(tmp_path: Path,
                                                                     monkeypatch) -> None:
    no_gl(monkeypatch)
    path = tmp_path / "synthetic.png"
    img = smooth_image()
    assert_matches_golden(img, path, update=True, renderer="renderer A")
    once = shifted(img, np.int16(1))
    with pytest.raises(AssertionError, match=r"mean shift 1\.000"):
        assert_matches_golden(once, path, renderer="renderer A")
    result = assert_matches_golden(once, path, renderer="renderer B")
    assert result is not None and result.tolerance == CROSS_DRIVER
    assert result.note == ("golden from renderer A, this run renderer B: compared with the "
                           "cross-driver margins")
    assert result.note in result.summary()
    strict = assert_matches_golden(img, path, renderer="renderer B", tolerance=DEFAULT)
    assert strict is not None and strict.tolerance == DEFAULT and "tolerance given" in strict.note
    (tmp_path / "synthetic.renderer.txt").unlink()       # unknown: not asked, cross-driver
    result = assert_matches_golden(once, path)
    assert result is not None and result.tolerance == CROSS_DRIVER
    assert "an unknown renderer (no synthetic.renderer.txt), this run not asked" in result.note


def test_golden_size_channels_and_names(tmp_path: Path, monkeypatch) -> None:
    no_gl(monkeypatch)
    path, results = tmp_path / "g.png", tmp_path / "results"
    gray = smooth_image()[..., 0]
    assert_matches_golden(gray[..., None], path, update=True, renderer="r")
    assert Image.open(path).mode == "L"                  # (H, W, 1) is stored as (H, W)
    assert assert_matches_golden(gray, path, renderer="r") is not None
    with pytest.raises(AssertionError, match="the image is 256x144 with 3 channel"):
        assert_matches_golden(smooth_image(), path, renderer="r", results_dir=results)
    assert (results / "g.actual.png").exists() and not (results / "g.diff.png").exists()
    with pytest.raises(ValueError, match=r"golden name '\.\./up'"):
        assert_matches_golden(gray, path, renderer="r", name="../up")
    with pytest.raises(ValueError, match=r"^image: expected"):
        assert_matches_golden(gray.astype(np.float64), path, renderer="r")


# -- mutations of the real sky golden --------------------------------------------------------

def sky_config() -> SceneConfig:
    return with_overrides(load_scene("sky"), size=GOLDEN_SIZE)


def render_sky(ctx, config: SceneConfig) -> np.ndarray:
    """Frame GOLDEN_FRAME through the scene host, exactly as tests/test_sky.py renders it."""
    with hosted(ctx, config) as host:
        host.frame(GOLDEN_FRAME)
        return host.read_rgb()


def sky_golden() -> np.ndarray:
    return np.asarray(Image.open(GOLDEN / "sky.png").convert("RGB"))


class SkyProjection:
    """Screen position of a direction and back, with the sky scene's camera at GOLDEN_FRAME.

    Pixel x spans [x, x + 1) from the left, y [y, y + 1) from the top. Directions project as
    points at infinity (w = 0), so the camera's position does not enter.
    """

    def __init__(self, ctx, config: SceneConfig) -> None:
        with hosted(ctx, config) as host:
            self.camera = host.camera_at(host.clock.time(GOLDEN_FRAME))
        self.view_proj = self.camera.view_projection(W / H).astype(np.float64)

    def to_screen(self, direction: np.ndarray) -> np.ndarray:
        clip = np.append(np.asarray(direction, dtype=np.float64), 0.0) @ self.view_proj
        ndc = clip[:2] / clip[3]
        return np.array([(ndc[0] + 1) / 2 * W, (1 - ndc[1]) / 2 * H])

    def from_screen(self, xy: np.ndarray) -> np.ndarray:
        ndc_x, ndc_y = xy[0] / W * 2 - 1, 1 - xy[1] / H * 2
        near, far = (np.array([ndc_x, ndc_y, z, 1.0]) @ matrix44.inverse(self.view_proj)
                     for z in (-1.0, 1.0))
        ray = far[:3] / far[3] - near[:3] / near[3]
        return ray / np.linalg.norm(ray)


def sky_toml_with_light_direction(folder: Path, direction: np.ndarray) -> SceneConfig:
    """The sky scene with ``light.direction`` replaced in a copy of its TOML."""
    text = (noisefx.paths.SCENES_ROOT / "sky.toml").read_text()
    values = ", ".join(repr(float(v)) for v in direction)
    changed, count = re.subn(r"(?m)^direction = \[[^\]]*\]", f"direction = [{values}]", text)
    assert count == 1, "sky.toml has no single `direction = [...]` line to replace"
    return with_overrides(parse_scene(changed, folder / "sky.toml"), size=GOLDEN_SIZE)


def test_unmutated_sky_render_passes_the_golden(ctx) -> None:
    c = compare(render_sky(ctx, sky_config()), sky_golden())
    assert c.ok, c.failures()


def test_sky_without_the_sun_disc_fails(ctx, tmp_path: Path, monkeypatch) -> None:
    shutil.copytree(noisefx.paths.GLSL_ROOT, tmp_path / "glsl")
    frag = tmp_path / "glsl" / "sky" / "sky.frag"
    source = frag.read_text()
    mutated = source.replace("(disc * u_sun_intensity + glow)", "(glow)")
    assert mutated != source and "disc * u_sun_intensity" not in mutated
    frag.write_text(mutated)
    monkeypatch.setattr(noisefx.paths, "GLSL_ROOT", tmp_path / "glsl")
    config = sky_config()
    c = compare(render_sky(ctx, config), sky_golden())
    assert not c.ok
    assert c.largest_cluster > DEFAULT.max_cluster and c.max_diff > DEFAULT.max_diff
    # the failing cluster is the disc: its box holds the sun's screen position
    sun_x, sun_y = SkyProjection(ctx, config).to_screen(np.array(config.light.direction))
    x0, y0, x1, y1 = c.cluster_box
    assert x0 <= sun_x <= x1 + 1 and y0 <= sun_y <= y1 + 1, (c.cluster_box, sun_x, sun_y)


def test_sky_with_the_sun_moved_3_pixels_fails(ctx, tmp_path: Path) -> None:
    config = sky_config()
    proj = SkyProjection(ctx, config)
    sun = np.array(config.light.direction)
    at = proj.to_screen(sun)
    assert 0 < at[0] < W - 4 and 0 < at[1] < H  # the sun is in view
    target = at + np.array([3.0, 0.0])
    moved = proj.from_screen(target)   # the view ray 3 px to the right of the sun's centre
    assert np.allclose(proj.to_screen(moved), target, atol=1e-6)
    # the angle moved agrees with the pinhole estimate from fov and image height: 3 px of
    # 2 tan(fov / 2) / H at the centre, times cos^2 of the sun's angle off the view axis (exact
    # for a radial move; the sun's small vertical offset adds ~0.4 % here)
    angle = math.acos(min(1.0, float(sun @ moved)))
    per_px = 2 * math.tan(math.radians(proj.camera.fov) / 2) / H
    forward = np.subtract(proj.camera.target, proj.camera.position)
    off_axis = math.acos(float(sun @ forward) / np.linalg.norm(forward))
    assert angle == pytest.approx(3 * per_px * math.cos(off_axis) ** 2, rel=0.02)
    same = sky_toml_with_light_direction(tmp_path, sun)  # the TOML route alone changes nothing
    assert compare(render_sky(ctx, same), sky_golden()).ok
    mutated = sky_toml_with_light_direction(tmp_path, moved)
    assert np.allclose(mutated.light.direction, moved, atol=1e-12)
    c = compare(render_sky(ctx, mutated), sky_golden())
    assert not c.ok
    assert c.largest_cluster > DEFAULT.max_cluster and c.max_diff > DEFAULT.max_diff
