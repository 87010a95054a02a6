"""The demo's clock (noisefx.demo.timeline): whole frames from wall time, times a speed, capped
per drawn frame; paused it stays; scripted it advances exactly ``speed`` frames per drawn frame;
seek and step move it by hand."""

from __future__ import annotations

import pytest

from noisefx.demo.timeline import MAX_STEPS, Timeline


def test_real_time_shows_whole_frames_of_the_fixed_clock() -> None:
    t = Timeline(fps=30.0, max_steps=0)                   # no step cap
    shown = [t.advance(1 / 60) for _ in range(6)]        # 60 Hz drawing of a 30 fps clock
    assert shown == [0, 1, 1, 2, 2, 3]
    assert t.advance(10.0) == 3 + 7        # a stall counts as max_step: 7.5 frames, 0.5 kept
    t.set_speed(2.0)
    assert t.advance(0.1) == 10 + 6        # 6 frames at twice the speed (0.5 still kept)


def test_a_slow_window_moves_at_most_max_steps_frames_and_says_it_slowed() -> None:
    """Drawn at 5 fps, a 30 fps clock would move 6 frames (6 simulation steps) per drawn
    frame; capped at 2 it moves 2 and scene time runs at a third of real time."""
    t = Timeline(fps=30.0)
    assert t.max_steps == MAX_STEPS == 2
    shown = [t.advance(0.2) for _ in range(30)]
    assert shown == list(range(2, 62, 2))                 # 2 a drawn frame, nothing carried
    assert t.pace == pytest.approx(1 / 3, abs=0.01) and t.slowed
    fast = Timeline(fps=30.0)
    assert [fast.advance(1 / 60) for _ in range(120)][-1] == 60      # within the cap
    assert fast.pace == pytest.approx(1.0, abs=0.02) and not fast.slowed
    uncapped = Timeline(fps=30.0, max_steps=0)
    assert uncapped.advance(0.2) == 6 and not uncapped.slowed
    t.toggle()                                            # paused: not "slowed"
    assert not t.slowed


def test_paused_it_stays_and_step_and_seek_move_it() -> None:
    t = Timeline(fps=30.0)
    t.toggle()
    assert [t.advance(0.2) for _ in range(3)] == [0, 0, 0]
    t.step()
    t.step(3)
    assert t.frame == 4
    t.seek(100)
    assert t.advance(1.0) == 100 and t.time == pytest.approx(100 / 30)
    t.seek(-5)
    assert t.frame == 0


def test_scripted_it_advances_speed_frames_per_drawn_frame() -> None:
    t = Timeline(fps=30.0, scripted=True)
    assert [t.advance(5.0) for _ in range(3)] == [1, 2, 3]   # the wall clock is ignored
    t.set_speed(0.5)
    assert [t.advance(0.0) for _ in range(4)] == [3, 4, 4, 5]
    with pytest.raises(ValueError, match="speed"):
        t.set_speed(0.0)


def test_frozen_it_never_moves_on_its_own() -> None:
    t = Timeline(fps=30.0, frame=45, frozen=True)
    assert [t.advance(1.0) for _ in range(3)] == [45, 45, 45]
