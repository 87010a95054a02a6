"""Shard ranges (``--frames A:B``) exactly: the frames each range names, and shards through the
command line that write disjoint files whose union is the whole run's, pixel for pixel (an
off-by-one range overlaps on a frame that is identical, which a pixel comparison alone lets
through). Issue 26, part 10. The tiny particle scene at 32x18."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from noisefx.capture.ranges import parse_frames
from tests.scenes import main_exit, read_png

TINY = Path(__file__).parent / "scenes" / "particles_tiny.toml"


# guards: shard ranges off by one (A:B as A..B, or A+1..B-1)
@pytest.mark.parametrize(("text", "frames"), [
    ("3:7", [3, 4, 5, 6]), ("0:1", [0]), ("9:10", [9]), ("4", [0, 1, 2, 3]), ("1", [0]),
])
def test_a_range_names_exactly_its_frames(text: str, frames: list[int]) -> None:
    assert list(parse_frames(text)) == frames


def _capture(args: list[str], out: Path, capsys: pytest.CaptureFixture[str]) -> list[str]:
    code, err = main_exit(["capture", str(TINY), "--size", "32x18", "--out", str(out), *args],
                          capsys)
    assert code == 0, err
    return sorted(p.name for p in out.glob("frame_*.png"))


# guards: shard ranges off by one (a shard writing a frame of its neighbour's)
def test_three_shards_write_disjoint_frames_that_make_the_whole_run(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """``0:2``, ``2:5`` and ``5:6`` into their own folders: 2, 3 and 1 files, no name in two
    of them, together the names of ``--frames 6`` and its pixels."""
    whole = _capture(["--frames", "6"], tmp_path / "whole", capsys)
    assert whole == [f"frame_{i:05d}.png" for i in range(6)]
    shards = [_capture(["--frames", r], tmp_path / f"s{k}", capsys)
              for k, r in enumerate(("0:2", "2:5", "5:6"))]
    assert [len(s) for s in shards] == [2, 3, 1], shards
    assert sorted(name for names in shards for name in names) == whole
    for k, names in enumerate(shards):
        for name in names:
            assert np.array_equal(read_png(tmp_path / f"s{k}" / name),
                                  read_png(tmp_path / "whole" / name)), name
