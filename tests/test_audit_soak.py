"""The soak's verdict on GL bytes that grow while the object count stays, and its default
warm-up through a real run: cases an audit found unguarded (issue 26, part 10). The sky at
64x36: a frame is a few milliseconds."""

from __future__ import annotations

from typing import Any

from noisefx.capture.soak import SoakSample, judge, soak_host
from noisefx.scene.loader import load_scene
from noisefx.scene.overrides import apply_sets, with_overrides
from tests.frames import hosted

SIZE = (64, 36)
MIB = 2**20


def _sample(frame: int, objects: int = 9, nbytes: int = 1000) -> SoakSample:
    return SoakSample(frame, 100 * MIB, objects, nbytes, 0, None, 0, 0)


# guards: the verdict comparing object counts only, not their bytes
def test_bytes_that_change_while_the_count_stays_are_not_flat() -> None:
    """Nine objects throughout, their bytes 1000 -> 1000 -> 5096 after the warm-up: not
    flat, the change of bytes reported and the count's change 0; the same bytes are flat."""
    warm = [_sample(4), _sample(9)]
    grown = judge([*warm, _sample(14), _sample(19, nbytes=5096)], 10)
    assert not grown.flat
    assert grown.object_change == 0 and grown.byte_change == 4096
    assert grown.reason.startswith("GL objects changed after the warm-up")
    assert "1000 bytes at frame 9 -> 9, 5096 bytes at frame 19" in grown.reason
    assert judge([*warm, _sample(14), _sample(19)], 10).flat


# guards: the verdict comparing object counts only, not their bytes
def test_a_pass_that_grows_its_buffer_every_frame_is_not_flat(ctx: Any) -> None:
    """A buffer replaced by one 4 KiB larger after every frame (one object the whole run,
    made before it): the soak is not flat, on bytes alone."""
    with hosted(ctx, with_overrides(load_scene("sky"), size=SIZE)) as host:
        host.res.buffer("grow/buffer", reserve=4096)

        def grow(done: int, *_: object) -> None:        # (done, total, seconds)
            host.res.release_prefix("grow/")
            host.res.buffer("grow/buffer", reserve=4096 * (done + 1))

        result = soak_host(host, 20, 5, warmup=4, on_frame=grow)
    counts = {s.objects for s in result.samples}
    assert len(counts) == 1, counts                      # the count never moves
    assert not result.verdict.flat
    assert result.verdict.object_change == 0
    assert result.verdict.byte_change == (20 - 4) * 4096
    assert result.verdict.reason.startswith("GL objects changed after the warm-up")


# guards: the soak's warm-up share (a fifth of the frames, at least 6 s of scene time)
def test_a_run_without_a_named_warm_up_takes_the_share_or_six_seconds(ctx: Any) -> None:
    """soak_host with no warm-up named, the sky at 2 fps: 40 frames warm up for 12 (6 s),
    100 frames for 20 (a fifth); the sample at the warm-up's last frame is the base of the
    verdict it names."""
    config = apply_sets(with_overrides(load_scene("sky"), size=SIZE), ["render.fps=2.0"])
    with hosted(ctx, config) as host:
        short = soak_host(host, 40, 50)
        long = soak_host(host, 100, 50)
    assert short.verdict.warmup == 12 and long.verdict.warmup == 20
    assert [s.frame for s in short.samples] == [11, 39]
    assert [s.frame for s in long.samples] == [19, 49, 99]
    assert "frames 0-11" in short.verdict.reason and "frames 0-19" in long.verdict.reason
