"""Flame profiles: loading (orientation, decoding), the rejected inputs and their messages, the
statistics the fire's light uses, and the shipped PNGs (what their generator writes)."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from noisefx.effects.fire.profile import ProfileError, check_profile, load_profile, profile_stats
from noisefx.paths import ASSETS_ROOT

SHIPPED = ("flame", "candle", "blaze")
ROOT = Path(__file__).resolve().parents[1]


def _save(tmp_path: Path, name: str, img: Image.Image, **kw) -> Path:
    path = tmp_path / name
    img.save(path, **kw)
    return path


def _rgba_image(w: int = 8, h: int = 6) -> Image.Image:
    rng = np.random.default_rng(7)
    return Image.fromarray(rng.integers(0, 256, (h, w, 4), dtype=np.uint8), "RGBA")


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_profile_loads_bottom_row_first_linear(name: str) -> None:
    path = ASSETS_ROOT / "fire" / f"{name}.png"
    arr = load_profile(path)
    pil = np.asarray(Image.open(path).convert("RGBA"), dtype=np.float64) / 255.0
    assert arr.shape == (256, 128, 4) and arr.dtype == np.float32
    assert arr.flags.c_contiguous
    assert 0.0 <= arr.min() and arr.max() <= 1.0
    # row 0 is the image's bottom row; RGB gamma 2.2, alpha linear (float32 rounding only)
    np.testing.assert_allclose(arr[..., 3], pil[::-1, :, 3], atol=1e-7)
    np.testing.assert_allclose(arr[..., :3], pil[::-1, :, :3] ** 2.2, atol=1e-6)
    # the march treats radius > 1 and height > 1 as empty: the edges must be empty too
    assert not arr[:, -1, 3].any(), "right-most column must be alpha 0"
    assert not arr[-1, :, 3].any(), "top row must be alpha 0"
    # a flame: dense at the base near the axis, empty in the bottom row's outer part
    assert arr[0, 0, 3] > 0.5 and arr[0, -16:, 3].max() < 0.02
    assert check_profile(path) is None


def test_orientation_on_a_hand_made_image(tmp_path: Path) -> None:
    img = np.zeros((3, 2, 4), dtype=np.uint8)
    img[0] = (255, 0, 0, 10)        # top row (height 1)
    img[2] = (0, 0, 255, 250)       # bottom row (the base)
    img[2, 1] = (128, 128, 128, 128)
    arr = load_profile(_save(tmp_path, "p.png", Image.fromarray(img, "RGBA")))
    np.testing.assert_allclose(arr[0, 0], (0, 0, 1, 250 / 255), atol=1e-7)
    np.testing.assert_allclose(arr[0, 1], ((128 / 255) ** 2.2,) * 3 + (128 / 255,), atol=1e-7)
    np.testing.assert_allclose(arr[2, 0], (1, 0, 0, 10 / 255), atol=1e-7)


def test_accepts_la(tmp_path: Path) -> None:
    la = np.stack([np.full((4, 5), 200, np.uint8), np.arange(20, dtype=np.uint8).reshape(4, 5)],
                  axis=-1)
    arr = load_profile(_save(tmp_path, "la.png", Image.fromarray(la, "LA")))
    assert arr.shape == (4, 5, 4)
    np.testing.assert_allclose(arr[..., :3], (200 / 255) ** 2.2, atol=1e-6)
    np.testing.assert_allclose(arr[..., 3], la[::-1, :, 1] / 255.0, atol=1e-7)


def test_accepts_palette_with_transparency(tmp_path: Path) -> None:
    img = Image.new("P", (4, 3))
    img.putpalette([255, 128, 0, 0, 0, 255] + [0] * 762)
    img.putdata([0, 1] * 6)
    path = _save(tmp_path, "p.png", img, transparency=bytes([64, 255]))
    assert Image.open(path).mode == "P" and "transparency" in Image.open(path).info
    arr = load_profile(path)
    np.testing.assert_allclose(arr[0, 0], (1.0, (128 / 255) ** 2.2, 0.0, 64 / 255), atol=1e-6)
    np.testing.assert_allclose(arr[0, 1], (0.0, 0.0, 1.0, 1.0), atol=1e-7)


@pytest.mark.parametrize(("mode", "message"), [
    ("RGB", "RGB has no alpha channel: density goes in alpha"),
    ("L", "L has no alpha channel: density goes in alpha"),
    ("P", "palette image without transparency has no alpha channel"),
])
def test_rejects_modes_without_alpha(tmp_path: Path, mode: str, message: str) -> None:
    path = _save(tmp_path, "x.png", _rgba_image().convert("RGB").convert(mode))
    assert Image.open(path).mode == mode
    with pytest.raises(ProfileError, match=message):
        load_profile(path)
    assert message in check_profile(path)


def test_rejects_garbage_and_other_formats(tmp_path: Path) -> None:
    garbage = tmp_path / "garbage.png"
    garbage.write_bytes(b"this is not an image at all, just some bytes " * 4)
    jpeg = _save(tmp_path, "photo.png", _rgba_image().convert("RGB"), format="JPEG")
    for path in (garbage, jpeg):
        with pytest.raises(ProfileError, match=r"is not a PNG file$"):
            load_profile(path)
    empty = tmp_path / "empty.png"
    empty.write_bytes(b"")
    assert check_profile(empty) == "empty.png is not a PNG file"
    assert check_profile(tmp_path / "missing.png").startswith("cannot read missing.png")
    assert check_profile(tmp_path).startswith("cannot read")          # a directory


def test_rejects_truncated_png(tmp_path: Path) -> None:
    full = _save(tmp_path, "full.png", _rgba_image(64, 64))
    data = full.read_bytes()
    cut = tmp_path / "cut.png"
    cut.write_bytes(data[: len(data) // 2])
    with pytest.raises(ProfileError, match="truncated or corrupt"):
        load_profile(cut)


@pytest.mark.parametrize(("size", "shown"), [((1, 1), "1x1"), ((1, 8), "1x8"),
                                             ((8, 1), "8x1"), ((4097, 2), "4097x2")])
def test_rejects_sizes(tmp_path: Path, size: tuple[int, int], shown: str) -> None:
    path = _save(tmp_path, "s.png", Image.new("RGBA", size))
    with pytest.raises(ProfileError, match=f"is {shown}: a profile is 2 to 4096 pixels a side"):
        load_profile(path)


def test_accepts_the_size_limits(tmp_path: Path) -> None:
    assert load_profile(_save(tmp_path, "a.png", Image.new("RGBA", (2, 2)))).shape == (2, 2, 4)
    big = load_profile(_save(tmp_path, "b.png", Image.new("RGBA", (4096, 2))))
    assert big.shape == (2, 4096, 4)


@pytest.mark.parametrize("mode", ["I;16", "RGBA16"])
def test_rejects_16_bit(tmp_path: Path, mode: str) -> None:
    if mode == "I;16":
        img = Image.fromarray(np.full((4, 4), 1000, np.uint16))
        path = _save(tmp_path, "g16.png", img)
    else:
        # Pillow cannot write 16-bit RGBA; a hand-made one (Pillow reads it as 8-bit RGBA,
        # silently dropping the low byte, which is why the header is checked)
        import struct
        import zlib

        def chunk(kind: bytes, body: bytes) -> bytes:
            crc = zlib.crc32(kind + body) & 0xFFFFFFFF
            return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", crc)

        raw = b"".join(b"\0" + bytes(4 * 8) for _ in range(4))
        data = (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 4, 4, 16, 6, 0,
                                                                    0, 0))
                + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))
        path = tmp_path / "rgba16.png"
        path.write_bytes(data)
        assert Image.open(path).mode == "RGBA"
    with pytest.raises(ProfileError, match="16-bit or float PNG"):
        load_profile(path)


def test_profile_stats_by_hand() -> None:
    arr = np.zeros((2, 2, 4))
    arr[0, 0] = (1.0, 0.0, 0.0, 0.75)
    arr[0, 1] = (0.0, 1.0, 0.0, 0.25)
    arr[1, :] = (0.0, 0.0, 1.0, 0.0)            # no density: its colour must not count
    rgb, mean_alpha = profile_stats(arr)
    np.testing.assert_allclose(rgb, (0.75, 0.25, 0.0), rtol=1e-12)
    assert mean_alpha == pytest.approx(0.25, rel=1e-12)
    # revolved: column i weighs (i + 0.5) / W = 1/4, 3/4
    rgb, mean_alpha = profile_stats(arr, revolved=True)
    np.testing.assert_allclose(rgb, (0.5, 0.5, 0.0), rtol=1e-12)
    assert mean_alpha == pytest.approx((0.75 * 0.25 + 0.25 * 0.75) / 2.0, rel=1e-12)
    assert profile_stats(np.zeros((2, 2, 4))) == ((0.0, 0.0, 0.0), 0.0)


def test_shipped_profiles_light_colours_are_warm() -> None:
    for name in SHIPPED:
        (r, g, b), mean_alpha = profile_stats(load_profile(ASSETS_ROOT / "fire" / f"{name}.png"))
        assert r > g > b >= 0.0 and 0.05 < mean_alpha < 0.6, name


def test_generator_writes_the_shipped_pngs(tmp_path: Path,
                                          monkeypatch: pytest.MonkeyPatch) -> None:
    spec = importlib.util.spec_from_file_location("make_fire_profiles",
                                                  ROOT / "tools" / "make_fire_profiles.py")
    module = importlib.util.module_from_spec(spec)
    monkeypatch.setitem(sys.modules, spec.name, module)     # dataclasses look themselves up
    spec.loader.exec_module(module)
    module.main(tmp_path)
    for name in SHIPPED:
        made = np.asarray(Image.open(tmp_path / f"{name}.png"))
        shipped = np.asarray(Image.open(ASSETS_ROOT / "fire" / f"{name}.png"))
        np.testing.assert_array_equal(made, shipped, err_msg=name)
