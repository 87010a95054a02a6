"""``noisefx.render`` and ``noisefx.Renderer``: frames as numpy arrays from a script, equal to
``capture --frame i`` pixel for pixel; frames independent of what was rendered before; bad
input one ``ValueError`` line naming what is allowed."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import noisefx
from noisefx.capture.renderer import scene_config
from noisefx.cli.main import main
from noisefx.scene.loader import load_scene
from tests.frames import hosted, read_hdr
from tests.scenes import read_png

TINY = str(Path(__file__).parent / "scenes" / "particles_tiny.toml")


@pytest.mark.parametrize("scene, frame", [("sky", 0), ("fire_campfire", 7), (TINY, 5)])
def test_render_equals_capture_frame(scene: str, frame: int, tmp_path: Path) -> None:
    """The default path (the shared headless context) against the PNG capture writes, for a
    still scene, an animated one (t = 7/fps) and a simulated one (5 steps replayed)."""
    image = noisefx.render(scene, frame, size=(64, 36))
    assert image.shape == (36, 64, 3) and image.dtype == np.uint8
    assert main(["capture", scene, "--frame", str(frame), "--size", "64x36",
                 "--out", str(tmp_path)]) == 0
    np.testing.assert_array_equal(image, read_png(tmp_path / f"frame_{frame:05d}.png"))


def test_a_renderer_keeps_its_scene_and_any_order_gives_the_same_frames(ctx) -> None:
    with noisefx.Renderer(TINY, size=(48, 27), ctx=ctx) as r:
        ahead = r.frame(6)
        stack = r.frames(2, 5)                   # back in time: the simulation replays
        assert stack.shape == (3, 27, 48, 3)
        assert np.array_equal(r.frame(6), ahead)
        picked = r.stack([4, 2])
    with noisefx.Renderer(TINY, size=(48, 27), ctx=ctx) as fresh:
        for i, image in zip((2, 3, 4), stack, strict=True):
            np.testing.assert_array_equal(image, fresh.frame(i))
    np.testing.assert_array_equal(picked, stack[[2, 0]])
    assert not np.array_equal(stack[0], stack[2])    # the particles moved: not a still image
    assert noisefx.render(TINY, range(2, 4), size=(48, 27)).shape == (2, 27, 48, 3)


def test_hdr_is_the_linear_target_top_row_first(ctx) -> None:
    cfg = scene_config("fire_campfire", (64, 36))
    with noisefx.Renderer(cfg, ctx=ctx) as r:
        hdr = r.hdr(7)
    with hosted(ctx, cfg) as host:
        host.frame(7)
        expected = read_hdr(host, top_first=True)
    assert hdr.dtype == np.float32 and hdr.shape == (36, 64, 3)
    np.testing.assert_array_equal(hdr, expected.astype(np.float32))   # float16 -> 32: exact


def test_sets_as_strings_or_a_mapping_and_scene_objects(ctx) -> None:
    strings = noisefx.render("sky", 0, size=(32, 18), sets=["sky.sun_size=3"])
    mapping = noisefx.render("sky", 0, size=(32, 18), sets={"sky.sun_size": 3})
    plain = noisefx.render(load_scene("sky"), 0, size=(32, 18))
    np.testing.assert_array_equal(strings, mapping)
    assert not np.array_equal(strings, plain)
    with noisefx.Renderer("sky", ctx=ctx) as r:
        assert r.size == (640, 360) and r.fps > 0       # the scene's own render.size


@pytest.mark.parametrize("call, needle", [
    (lambda: noisefx.render("no_such_scene"), "bundled scenes: fire_campfire"),
    (lambda: noisefx.render("sky", sets=["sky.bogus=1"]), "unknown key; allowed: zenith"),
    (lambda: noisefx.render("sky", sets={"sky.sun_size": "big"}), "sky.sun_size"),
    (lambda: noisefx.render("sky", -1, size=(32, 18)), "a frame index is an int >= 0"),
    (lambda: noisefx.render("sky", 1.5, size=(32, 18)), "an int or an iterable of ints"),
    (lambda: noisefx.render("sky", size=(0, 18)), "render.size = [0, 18]"),
    (lambda: noisefx.render("sky", size=64), "size must be (width, height)"),
    (lambda: _empty_range(), "stop must be greater"),
])
def test_bad_input_is_one_value_error_line(call, needle: str) -> None:
    with pytest.raises(ValueError) as info:
        call()
    assert needle in str(info.value) and "\n" not in str(info.value)


def _empty_range() -> None:
    with noisefx.Renderer("sky", size=(32, 18)) as r:
        r.frames(3, 3)


def test_a_closed_renderer_says_so(ctx) -> None:
    r = noisefx.Renderer("sky", size=(32, 18), ctx=ctx)
    r.close()
    r.close()                                            # idempotent
    with pytest.raises(ValueError, match="closed"):
        r.frame(0)
