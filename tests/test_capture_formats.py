"""capture --gif/--webp (Pillow) and --mp4/--webm (PyAV, the video extra): frame count, size
and frame rate read back from the files; odd sizes padded for yuv420p; a missing extra is one
line before anything renders; ``noisefx encode`` assembles shards' frames; --supersample; an
interrupted encode leaves nothing."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from noisefx.atomic import atomic_path
from noisefx.capture import encode as encode_module
from noisefx.capture.supersample import downsample
from tests.scenes import main_exit, read_png


def _capture(tmp_path: Path, capsys: pytest.CaptureFixture[str], *extra: str,
             size: str = "64x36", frames: str = "4", scene: str = "fire_campfire") -> str:
    """Frames of a moving scene (the fire; identical frames could be merged by an encoder)."""
    code, err = main_exit(["capture", scene, "--frames", frames, "--size", size,
                           "--out", str(tmp_path / "frames"), *extra], capsys)
    assert code == 0, err
    return err


def _pil_frames(path: Path) -> list[np.ndarray]:
    return _animation(path)[3]


def _animation(path: Path) -> tuple[int, tuple[int, int], int, list[np.ndarray], list[int]]:
    """(frames, size, loop, the frames' pixels, their durations in ms) of a GIF or WebP."""
    frames, durations = [], []
    with Image.open(path) as im:
        for i in range(im.n_frames):
            im.seek(i)
            im.load()                           # WebP reports a frame's duration once loaded
            frames.append(np.asarray(im.convert("RGB")))
            durations.append(im.info["duration"])
        return im.n_frames, im.size, im.info["loop"], frames, durations


@pytest.mark.parametrize("fmt, fps, ms, worst", [
    # GIF counts whole centiseconds: 1/30 s = 3.33 cs is stored as 3 cs = 30 ms; an adaptive
    # palette per frame stays within 2 levels on average of the PNG
    ("gif", "30", 30, 2.0),
    # WebP counts milliseconds (1/25 s = 40 ms); lossy at quality 80: within 4 levels
    ("webp", "25", 40, 4.0),
])
def test_an_animation_has_every_frame_the_size_the_loop_and_the_rate(
        fmt: str, fps: str, ms: int, worst: float, tmp_path: Path,
        capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / f"a.{fmt}"
    _capture(tmp_path, capsys, f"--{fmt}", str(out), "--fps", fps)
    n, size, loop, frames, durations = _animation(out)
    assert (n, size, loop) == (4, (64, 36), 0)
    assert durations == [ms] * 4
    for i in (0, 3):
        png = read_png(tmp_path / "frames" / f"frame_{i:05d}.png").astype(int)
        assert np.abs(frames[i].astype(int) - png).mean() < worst
    assert list(tmp_path.glob(".*")) == []


@pytest.mark.parametrize("fmt, codec", [("mp4", "h264"), ("webm", "vp9")])
def test_video_decodes_to_every_frame_at_the_size_and_rate(
        fmt: str, codec: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    av = pytest.importorskip("av", reason="the video extra (PyAV) is not installed")
    out = tmp_path / f"a.{fmt}"
    err = _capture(tmp_path, capsys, f"--{fmt}", str(out), "--fps", "24", size="65x37",
                   frames="6")
    assert "padded 65x37 to 66x38" in err
    with av.open(str(out)) as container:
        stream = container.streams.video[0]
        assert stream.codec_context.name == codec
        frames = [f.to_ndarray(format="rgb24") for f in container.decode(stream)]
        assert stream.average_rate == 24
    assert len(frames) == 6 and frames[0].shape == (38, 66, 3)
    png = read_png(tmp_path / "frames" / "frame_00005.png").astype(int)
    assert np.abs(frames[5][:37, :65].astype(int) - png).mean() < 6.0


def test_video_without_the_extra_is_one_line_before_rendering(
        tmp_path: Path, capsys: pytest.CaptureFixture[str],
        monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "av", None)          # import av -> ImportError
    code, err = main_exit(["capture", "sky", "--mp4", str(tmp_path / "a.mp4"),
                           "--out", str(tmp_path / "frames")], capsys)
    assert code == 2 and err.count("\n") == 1 and "pip install 'noisefx[video]'" in err
    assert not (tmp_path / "frames").exists()


def test_encode_assembles_shards_and_names_a_missing_frame(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    frames = tmp_path / "frames"
    for shard in ("0:3", "3:5"):
        assert main_exit(["capture", "sky", "--frames", shard, "--size", "32x18",
                          "--out", str(frames)], capsys)[0] == 0
    code, err = main_exit(["encode", str(frames), str(tmp_path / "all.gif")], capsys)
    assert code == 0, err
    assert len(_pil_frames(tmp_path / "all.gif")) == 5
    (frames / "frame_00003.png").unlink()
    code, err = main_exit(["encode", str(frames), str(tmp_path / "b.gif")], capsys)
    assert code == 2 and err.count("\n") == 1 and "frame 3 is missing" in err
    code, err = main_exit(["encode", str(frames), str(tmp_path / "b.png")], capsys)
    assert code == 2 and ".gif" in err
    assert not (tmp_path / "b.gif").exists()


def test_an_interrupted_encode_leaves_nothing(tmp_path: Path,
                                              monkeypatch: pytest.MonkeyPatch) -> None:
    png = tmp_path / "frame_00000.png"
    Image.new("RGB", (8, 8)).save(png)

    def half_written(paths: list[Path], out: Path, fps: float) -> None:
        out.write_bytes(b"GIF89a partial")
        raise KeyboardInterrupt

    monkeypatch.setattr(encode_module, "write_gif", half_written)
    with pytest.raises(KeyboardInterrupt):
        encode_module.encode_frames([png], tmp_path / "a.gif", 30.0, "gif")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["frame_00000.png"]
    with atomic_path(tmp_path / "b.bin") as tmp:
        tmp.write_bytes(b"whole")
    assert (tmp_path / "b.bin").read_bytes() == b"whole"


def test_downsample_averages_in_linear_light() -> None:
    block = np.array([[[255] * 3, [0] * 3], [[0] * 3, [255] * 3]], dtype=np.uint8)
    # half of the light: linear 0.5 -> sRGB 1.055 * 0.5 ** (1 / 2.4) - 0.055 = 0.7354 -> 188
    # (averaging the codes would give 128, visibly darker)
    assert downsample(block, 2).tolist() == [[[188, 188, 188]]]
    flat = np.full((6, 9, 3), 77, dtype=np.uint8)
    assert np.array_equal(downsample(flat, 3), np.full((2, 3, 3), 77, dtype=np.uint8))
    with pytest.raises(ValueError, match="multiple"):
        downsample(flat, 4)


def test_supersample_writes_the_asked_size_close_to_the_plain_frame(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    _capture(tmp_path, capsys, "--supersample", "3", frames="1", size="96x54", scene="sky")
    ss = read_png(tmp_path / "frames" / "frame_00000.png").astype(int)
    assert main_exit(["capture", "sky", "--size", "96x54", "--out", str(tmp_path / "p")],
                     capsys)[0] == 0
    plain = read_png(tmp_path / "p" / "frame_00000.png").astype(int)
    assert ss.shape == plain.shape == (54, 96, 3)
    diff = np.abs(ss - plain).max(axis=2)
    # the smooth sky is the same within rounding; only the sun's edge pixels change
    assert (diff > 2).sum() < 40 and diff.any()
