"""``render.scale`` and the output step's upscalers (noisefx.gl.upscale, glsl/upscale/).

Below scale 1 every pass draws into targets of scale x size and the output is the full size;
at scale 1 nothing is upscaled (the goldens hold that bit for bit). The GPU passes match their
float64 twins (noisefx.gl.upscale_twin); a flat image stays flat, a sharp edge gets no
overshoot, the edge-adaptive upscale of a downsampled rendered frame is nearer the frame than
bilinear's, and a particles scene (depth copy, compute splat) renders at half scale close to
the full-scale frame downsampled. Bad values are one-line scene errors."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from noisefx.gl import upscale_twin
from noisefx.gl.resources import Resources
from noisefx.gl.slots import Slots
from noisefx.gl.upscale import SHARPEN_STRENGTH, UPSCALERS, upscale_array
from noisefx.scene import sections
from noisefx.scene.host import SceneHost
from noisefx.scene.live import apply_config
from noisefx.scene.loader import load_scene
from noisefx.scene.overrides import apply_sets, with_overrides
from noisefx.study.metrics import luma, rmse, ssim
from tests.frames import hosted
from tests.scenes import expect_scene_error, main_exit

SIZE = (64, 36)
FRAME = 4


def _scene(name: str, *sets: str, size: tuple[int, int] = SIZE) -> Any:
    return apply_sets(with_overrides(load_scene(name), size=size), list(sets))


@pytest.fixture
def gpu(ctx):
    res = Resources(ctx)
    yield res, Slots.for_context(ctx)
    res.release()


def _up(gpu, image: np.ndarray, size: tuple[int, int], upscaler: str) -> np.ndarray:
    res, slots = gpu
    return upscale_array(res, slots, image, size, upscaler)


def test_the_scene_schema_and_the_gl_module_offer_the_same_upscalers() -> None:
    assert sections.UPSCALERS == UPSCALERS
    assert sections.RenderSection().scale == 1.0
    assert sections.RenderSection().upscaler == "easu_rcas"
    assert sections.scaled_size((640, 360), 0.5) == (320, 180)
    assert sections.scaled_size((641, 361), 0.25) == (160, 90)
    assert sections.scaled_size((16, 16), 0.25) == (4, 4)


@pytest.mark.gl41
@pytest.mark.parametrize("upscaler", UPSCALERS)
def test_at_half_scale_the_passes_draw_at_half_size_and_the_output_is_full(
        ctx, upscaler: str) -> None:
    cfg = _scene("landscape", "render.scale=0.5", f'render.upscaler="{upscaler}"')
    with hosted(ctx, cfg) as host:
        host.frame(FRAME)
        assert host.targets.size == (32, 18) == host.render_size
        assert host.targets.hdr.size == host.targets.depth.size == (32, 18)
        assert host.inputs(0, 0.0, host.camera_at(0.0)).size == (32, 18)
        assert host.read_rgb().shape == (36, 64, 3)
        assert host.targets.output.size == SIZE
        assert host.read_rgb().mean() > 10          # the terrain was drawn and upscaled


def test_at_scale_1_no_upscale_is_built_or_run_whatever_the_upscaler(ctx) -> None:
    images = []
    for upscaler in UPSCALERS:
        with hosted(ctx, _scene("landscape", f'render.upscaler="{upscaler}"')) as host:
            host.frame(FRAME)
            images.append(host.read_rgb())
            assert host.targets.low is None and not host.targets.scaled
            names = {b.name for b in host.built()}
            assert not {n for n in names if n.startswith("upscale/") or n == "target/low"}
    assert all(np.array_equal(images[0], im) for im in images[1:])


@pytest.mark.gl41
@pytest.mark.parametrize("upscaler", UPSCALERS)
@pytest.mark.parametrize("size", [(74, 46), (50, 31), (37, 23)])
def test_the_gpu_upscale_matches_its_float64_twin(gpu, upscaler: str, size) -> None:
    """Within float32 rounding (1e-5 of the 0..1 range; measured 4e-6). With the sharpen the
    twin rounds the RGBA8 intermediate between the passes to the nearest level as the GPU
    stores it (then measured 1.2e-7; 1e-3 without): but a value within float32 rounding of a
    level's boundary may round the other way (llvmpipe's conversion is not exactly ours), so
    at most 1 % of the values may be off, by at most that level through the sharpen,
    (1 + 2k) / 255 (measured: 2 of 4650 and 6 of 2553, by 0.0048 at most)."""
    rng = np.random.default_rng(3)
    image = rng.random((23, 37, 3))
    image[:, 18:] *= 0.3                                   # and a hard edge
    got = _up(gpu, image.astype(np.float32), size, upscaler)
    twin = upscale_twin.upscale(image.astype(np.float32).astype(np.float64), size, upscaler,
                                SHARPEN_STRENGTH)
    assert got.shape == twin.shape == (size[1], size[0], 3)
    off = np.abs(got - twin)
    if upscaler == "easu_rcas":
        assert (off > 1e-5).mean() <= 0.01
        assert off.max() <= (1.0 + 2.0 * SHARPEN_STRENGTH) / 255.0
    else:
        assert off.max() <= 1e-5


@pytest.mark.gl41
@pytest.mark.parametrize("upscaler", UPSCALERS)
def test_a_flat_image_stays_flat(gpu, upscaler: str) -> None:
    """No ringing on flat: every pixel the same value, the input's (with the sharpen: its
    RGBA8 intermediate's, the nearest 8-bit level)."""
    for value in (0.0, 0.37, 1.0):
        got = _up(gpu, np.full((20, 30, 3), value, np.float32), (60, 40), upscaler)
        expected = round(value * 255) / 255 if upscaler == "easu_rcas" else value
        assert got.min() == got.max() == np.float32(expected)


def _slanted_edge(w: int, h: int, lo: float = 0.2, hi: float = 0.8) -> np.ndarray:
    """A hard edge at 20 degrees from vertical, the left ``lo``, the right ``hi``."""
    y, x = np.mgrid[0:h, 0:w].astype(np.float64)
    inside = (x - w / 2) - np.tan(np.radians(20.0)) * (y - h / 2) > 0
    return np.repeat(np.where(inside, hi, lo)[..., None], 3, axis=2)


@pytest.mark.gl41
@pytest.mark.parametrize("upscaler", UPSCALERS)
def test_a_sharp_edge_gets_no_overshoot_and_stays_monotone(gpu, upscaler: str) -> None:
    """The upscale clamps to its 2x2 texels, the sharpen to its five taps: nothing leaves
    [0.2, 0.8] (both exact 8-bit levels; float32 rounding aside) and every row still rises
    from left to right: within 1e-6 for the upscales, within 2 levels of 255 with the sharpen
    (measured 0.0065: a pixel beside a slanted edge may sink towards the row below it, never
    past the five taps' range)."""
    image = _slanted_edge(24, 16)
    bound = 1e-6
    ripple = 2.0 / 255.0 if upscaler == "easu_rcas" else 1e-6
    for size in ((48, 32), (36, 24)):
        got = _up(gpu, image.astype(np.float32), size, upscaler).astype(np.float64)
        overshoot = max(got.max() - 0.8, 0.2 - got.min())
        assert overshoot <= bound
        assert np.diff(got[..., 1], axis=1).min() >= -ripple


def _box_half(image: np.ndarray) -> np.ndarray:
    h, w = image.shape[0] // 2 * 2, image.shape[1] // 2 * 2
    x = image[:h, :w].astype(np.float64)
    return (x[0::2, 0::2] + x[1::2, 0::2] + x[0::2, 1::2] + x[1::2, 1::2]) / 4.0


@pytest.mark.parametrize("scene", ["landscape", "occluders", "particles_fire"])
def test_the_edge_adaptive_upscale_beats_bilinear_on_a_rendered_frame(ctx, scene: str) -> None:
    """The frame rendered at scale 0.5 of 256x144 and upscaled: the edge-adaptive upscale
    (with and without the sharpen) is nearer the frame rendered at scale 1 than bilinear, in
    SSIM (higher) and in RMSE (lower). (On box-downsampled frames sharper kernels win; the
    upscaler's constants were chosen on real low-resolution renders, whose aliasing they
    must not sharpen: glsl/upscale/easu.frag.) The landscape has few edges to follow (fine
    noise texture, one horizon): there its SSIM is bilinear's within 0.001 (measured on the
    rings: easu 0.9356, easu_rcas 0.9353, bilinear 0.9359; on the grid before them 0.9437,
    0.9436, 0.9428) and its RMSE is still lower (3.56, 3.58 against 3.60)."""
    config = _scene(scene, size=(256, 144))
    scores = {}
    with hosted(ctx, config) as host:
        host.frame(FRAME)
        frame = host.read_rgb()
        for upscaler in UPSCALERS:
            host.set_fixed(apply_sets(config, ["render.scale=0.5",
                                               f'render.upscaler="{upscaler}"']))
            host.frame(FRAME)
            up = host.read_rgb()
            scores[upscaler] = (ssim(luma(up), luma(frame)), rmse(up, frame))
    margin = 1e-3 if scene == "landscape" else 0.0
    for name in ("easu", "easu_rcas"):
        assert scores[name][0] > scores["bilinear"][0] - margin, scores
        assert scores[name][1] < scores["bilinear"][1], scores


def test_a_particles_scene_at_half_scale_follows_the_scaled_targets(ctx) -> None:
    """Depth copy, fire and the compute splat at the render size: no GL error (the fixture
    checks), the depth copy at half size, and the tone-mapped half-size image within RMSE 12
    levels (measured 8.5) of the full-scale frame box-downsampled - where the passes drawing
    for the full size into the half-size targets measured 20.4."""
    full = _scene("particles_fire", size=(128, 72))
    with hosted(ctx, full) as host:
        host.frame(FRAME)
        reference = _box_half(host.read_rgb())
    with hosted(ctx, apply_sets(full, ["render.scale=0.5"])) as host:
        host.frame(FRAME)
        assert host.targets.depth_copy.size == host.targets.size == (64, 36)
        low = np.frombuffer(host.targets.low.read(), dtype=np.uint8).reshape(36, 64, 4)
        low = low[::-1, :, :3].astype(np.float64)
        assert host.read_rgb().shape == (72, 128, 3)
    error = rmse(low, reference)
    assert error < 12.0, error
    assert rmse(np.zeros_like(low), reference) > 3 * error     # the scene is not blank


def test_a_new_scale_applies_live_and_equals_a_fresh_host(ctx) -> None:
    """render.scale is read every frame: the running host re-makes its targets (no pass is
    rebuilt) and the next frame equals a fresh host's; back to 1 it is the unscaled frame."""
    config = _scene("particles_fire")
    host = SceneHost(ctx, config)
    try:
        host.frame(FRAME)
        before = host.read_rgb()
        for sets in (["render.scale=0.5"], ["render.scale=0.75", 'render.upscaler="bilinear"'],
                     ["render.scale=1"]):
            changed = apply_sets(config, sets)
            host, applied = apply_config(host, changed)
            assert not applied.rebuilt and not applied.new_host and not applied.resimulated
            host.frame(FRAME)
            with hosted(ctx, changed) as fresh:
                fresh.frame(FRAME)
                assert np.array_equal(host.read_rgb(), fresh.read_rgb()), sets
        assert np.array_equal(host.read_rgb(), before)
    finally:
        host.release()


def test_the_upscale_is_timed_with_the_passes_below_scale_1(ctx) -> None:
    with hosted(ctx, _scene("sky", "render.scale=0.5"), stats=True) as host:
        host.frame(0)
        assert [p.name for p in host.stats.passes] == ["sky", "upscale"]
    with hosted(ctx, _scene("sky"), stats=True) as host:
        host.frame(0)
        assert [p.name for p in host.stats.passes] == ["sky"]


@pytest.mark.parametrize(("key", "value", "needle"), [
    ("scale", "0.1", "0.25"), ("scale", "2", "0.25"), ("scale", '"x"', "number"),
    ("upscaler", '"lanczos"', "easu_rcas"),
])
def test_bad_scales_and_upscalers_are_one_line_scene_errors(key: str, value: str,
                                                            needle: str) -> None:
    err = expect_scene_error(
        lambda: apply_sets(load_scene("sky"), [f"render.{key}={value}"]), f"render.{key}")
    assert needle in str(err)


def test_a_bad_scale_on_the_command_line_exits_2_and_writes_nothing(tmp_path, capsys) -> None:
    out = tmp_path / "frames"
    code, err = main_exit(["capture", "sky", "--frame", "0", "--out", str(out), "--set",
                           "render.scale=0.1"], capsys)
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and "render.scale" in err
    assert not out.exists()


def test_the_public_renderer_gives_full_size_frames_and_the_hdr_at_the_render_size(
        ctx) -> None:
    from noisefx.capture.renderer import Renderer

    with Renderer("sky", size=SIZE, sets=["render.scale=0.5"], ctx=ctx) as r:
        assert r.frame(0).shape == (36, 64, 3)
        assert r.hdr(0).shape == (18, 32, 3)


def _every_scene() -> list[tuple[str, tuple[str, ...]]]:
    from noisefx.scene.loader import bundled_scenes

    return [(n, ()) for n in bundled_scenes()] + [("particles", ('particles.render="voxels"',))]


@pytest.mark.parametrize(("name", "sets"), _every_scene(), ids=lambda v: v if isinstance(
    v, str) else "+".join(v) or "as-is")
def test_every_bundled_scene_renders_at_a_quarter_and_half_scale(ctx, name: str,
                                                                 sets: tuple[str, ...]) -> None:
    """Every pass at the render size (the voxels' ray march and the fire's half-resolution
    march read the depth copy too): full-size output, no GL error (the fixture checks)."""
    for scale in (0.25, 0.5):
        with hosted(ctx, _scene(name, f"render.scale={scale}", *sets)) as host:
            host.frame(2)
            assert host.read_rgb().shape == (36, 64, 3)
            assert ctx.error == "GL_NO_ERROR"
