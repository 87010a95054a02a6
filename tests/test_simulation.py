"""Deterministic simulations: the host's fixed-step clock (forward, rewind by reset and replay,
snapshots every K frames), the GPU counter test pass against a numpy model of its step, the
demo's frame accumulator, and frame statistics."""

from __future__ import annotations

import hashlib
from contextlib import AbstractContextManager
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from noisefx.passes.api import StepInputs
from noisefx.scene.clock import FrameAccumulator
from noisefx.scene.host import SceneHost
from noisefx.scene.loader import load_scene
from noisefx.scene.overrides import apply_sets
from noisefx.scene.registry import BUILTIN
from noisefx.scene.simulation import Stepper
from tests import fixture_passes
from tests.frames import hosted

SPECS = BUILTIN + fixture_passes.SPECS
COUNTER = Path(__file__).parent / "scenes" / "test_counter.toml"


class ChainSim:
    """A CPU simulation whose state hashes every step it took, in order (and its seed)."""

    def __init__(self) -> None:
        self.state = b""
        self.calls: list[str] = []

    def reset(self, seed: int) -> None:
        self.state = hashlib.sha256(str(seed).encode()).digest()
        self.calls.append(f"reset {seed}")

    def step(self, step: StepInputs) -> None:
        self.state = hashlib.sha256(self.state + repr((step.index, step.time, step.dt)).encode()
                                    ).digest()
        self.calls.append(f"step {step.index}")

    def snapshot(self) -> Any:
        return self.state

    def restore(self, snapshot: Any) -> None:
        self.state = snapshot
        self.calls.append("restore")


def state_at(frame: int, snapshot_every: int = 0, before: tuple[int, ...] = ()) -> bytes:
    sim = ChainSim()
    stepper = Stepper([(sim, 42)], 1 / 30, snapshot_every)
    for f in before:
        stepper.advance_to(f)
    stepper.advance_to(frame)
    return sim.state


def test_frame_state_does_not_depend_on_what_was_rendered_before() -> None:
    alone = state_at(50)
    assert alone == state_at(50, before=(10, 20, 49))       # stepping forward
    assert alone == state_at(50, before=(80,))              # rewind: reset and replay
    assert alone == state_at(50, before=(50, 50))           # the same frame again
    assert alone == state_at(50, 7, before=(93, 12, 61))    # with snapshots
    assert alone != state_at(49) and alone != state_at(51)


def test_steps_carry_index_time_and_dt() -> None:
    seen: list[StepInputs] = []

    class Probe(ChainSim):
        def step(self, step: StepInputs) -> None:
            seen.append(step)

    Stepper([(Probe(), 0)], 0.125).advance_to(3)
    assert seen == [StepInputs(0, 0.0, 0.125), StepInputs(1, 0.125, 0.125),
                    StepInputs(2, 0.25, 0.125)]


def test_snapshots_bound_the_replay_of_a_jump_back() -> None:
    sim = ChainSim()
    stepper = Stepper([(sim, 42)], 1 / 30, snapshot_every=10)
    first = stepper.advance_to(100)
    assert first.reset and first.steps == 100
    assert sorted(stepper.snapshots) == list(range(10, 101, 10))
    back = stepper.advance_to(55)
    assert back.restored == 50 and back.steps == 5 and not back.reset
    assert sim.state == state_at(55)
    early = stepper.advance_to(4)         # before the first snapshot: reset and replay
    assert early.reset and early.steps == 4 and sim.state == state_at(4)
    no_snapshots = Stepper([(ChainSim(), 1)], 1 / 30)
    no_snapshots.advance_to(100)
    assert no_snapshots.advance_to(55).steps == 55


def test_a_snapshot_budget_thins_them_and_seeks_stay_exact() -> None:
    sim = ChainSim()                      # a snapshot is 32 bytes (a sha256 digest)
    stepper = Stepper([(sim, 42)], 1 / 30, snapshot_every=5, snapshot_budget=32 * 6)
    stepper.advance_to(200)
    # 40 snapshots would be 1280 bytes: thinned to at most 6, spread evenly over the run
    assert stepper.snapshot_bytes() <= 32 * 6 and len(stepper.snapshots) >= 3
    assert stepper.snapshot_every == 40
    assert sorted(stepper.snapshots) == list(range(40, 201, 40))
    for frame in (199, 81, 3, 160):
        report = stepper.advance_to(frame)
        assert sim.state == state_at(frame) and report.steps < 40


def test_a_capped_stepper_keeps_seeks_within_the_documented_bound() -> None:
    """Seeking at random over 2,000 frames with room for 7 snapshots of 32 bytes: never more
    than the budget, the interval E within max(snapshot_every, 2 H s / B) for the farthest
    frame H reached so far, every seek inside the stretch walked replays fewer than E steps,
    and every state is the one of a plain replay."""
    import random

    sim, budget = ChainSim(), 32 * 7
    stepper = Stepper([(sim, 42)], 1 / 30, snapshot_every=3, snapshot_budget=budget)
    rng, reached = random.Random(7), 0
    for frame in [rng.randrange(2001) for _ in range(60)]:
        report = stepper.advance_to(frame)
        every = stepper.snapshot_every
        assert stepper.snapshot_bytes() <= budget
        assert every <= max(3, 2 * max(reached, frame) * 32 / budget)
        if frame <= reached:
            assert report.steps < every, (frame, report)
        reached = max(reached, frame)
        assert sim.state == state_at(frame)


def test_a_budget_below_one_snapshot_keeps_none() -> None:
    sim = ChainSim()
    stepper = Stepper([(sim, 42)], 1 / 30, snapshot_every=5, snapshot_budget=31)
    stepper.advance_to(50)
    assert stepper.snapshots == {} and stepper.snapshot_every == 5
    assert stepper.advance_to(12).reset and sim.state == state_at(12)


def test_a_lower_budget_thins_at_once_and_no_interval_starts_none() -> None:
    """``configure`` with a smaller budget thins what is held; with interval 0 (snapshots off)
    it thins them without taking new ones."""
    stepper = Stepper([(ChainSim(), 42)], 1 / 30, snapshot_every=5)
    stepper.advance_to(100)
    assert len(stepper.snapshots) == 20
    stepper.configure(5, 32 * 6)
    assert sorted(stepper.snapshots) == [20, 40, 60, 80, 100] and stepper.snapshot_every == 20
    stepper.configure(0, 32 * 2)
    assert sorted(stepper.snapshots) == [40, 80] and stepper.snapshot_every == 0
    stepper.advance_to(300)
    assert sorted(stepper.snapshots) == [40, 80]


def test_a_scene_without_simulations_never_steps() -> None:
    stepper = Stepper([], 1 / 30)
    assert stepper.advance_to(500).steps == 0
    with pytest.raises(ValueError):
        stepper.advance_to(-1)


# ---------------------------------------------------------------------------------------------
# the GPU counter


def numpy_counter(seed: int, cells: int, steps: int) -> np.ndarray:
    """counter_step.vert in numpy: x' = fract(1.618034 x + h / 65536), h = pcg-style hash."""

    def mix(v: np.ndarray) -> np.ndarray:
        v = (v * np.uint32(747796405) + np.uint32(2891336453)).astype(np.uint32)
        w = (((v >> ((v >> np.uint32(28)) + np.uint32(4))) ^ v) * np.uint32(277803737))
        w = w.astype(np.uint32)
        return (w >> np.uint32(22)) ^ w

    x = np.random.default_rng(seed).random(cells, dtype=np.float32).astype(np.float64)
    ids = np.arange(cells, dtype=np.uint32)
    for k in range(steps):
        h = mix(ids ^ mix(np.uint32(k) ^ mix(np.array([seed], dtype=np.uint32))))
        y = x * np.float32(1.618034) + (h & np.uint32(0xFFFF)).astype(np.float64) / 65536.0
        x = y - np.floor(y)
    return x


def counter_of(host: SceneHost) -> Any:
    """The host's test_counter pass (the sky draws after it)."""
    return next(p for spec, p, _ in host.passes if spec.name == "test_counter")


def counter_host(ctx, sets: tuple[str, ...] = ()) -> AbstractContextManager[SceneHost]:
    """A host for the counter scene with ``sets``, released after the block."""
    return hosted(ctx, apply_sets(load_scene(COUNTER, specs=SPECS), list(sets)))


def test_gpu_counter_steps_like_its_numpy_model(ctx) -> None:
    with counter_host(ctx) as host:
        host.frame(6)
        sim = counter_of(host).simulation
        from noisefx.passes.spec import pass_seed

        expected = numpy_counter(pass_seed(11, "test_counter"), 24, 6)
        # float32 on the GPU vs float64 here; x grows 1.618x per step: 6 steps -> ~2e-6
        assert np.abs(sim.values() - expected).max() < 1e-4
        assert np.abs(sim.values() - numpy_counter(pass_seed(11, "test_counter"), 24, 5)
                      ).max() > 0.05


def test_gpu_counter_rewinds_through_snapshots_bit_for_bit(ctx) -> None:
    with counter_host(ctx) as fresh:
        fresh.frame(37)
        alone = counter_of(fresh).simulation.values()
        image = fresh.read_rgb()
    with counter_host(ctx, ("render.snapshot_every=10",)) as host:
        host.frame(90)
        host.frame(37)          # restores the snapshot of step 30 and replays 7 steps
        assert host.stepper.last.restored == 30 and host.stepper.last.steps == 7
        assert np.array_equal(counter_of(host).simulation.values(), alone)
        assert np.array_equal(host.read_rgb(), image)


def test_frame_statistics_name_every_pass_with_time_primitives_and_counters(ctx) -> None:
    with counter_host(ctx) as host:
        host.collect_stats = True
        host.frame(4)
        stats = host.stats
        assert stats is not None and stats.index == 4 and stats.steps == 4
        by_name = {p.name: p for p in stats.passes}
        assert list(by_name) == ["test_counter", "sky"]          # draw order: the sky after
        assert by_name["sky"].primitives == 1                 # one full-screen triangle
        assert by_name["test_counter"].primitives == 2 * 24   # two triangles per bar
        assert by_name["test_counter"].counters == {"steps_taken": 4.0}
        assert all(p.ms > 0 for p in stats.passes) and stats.ms >= sum(p.ms for p in
                                                                        stats.passes)
        host.frame(5)
        assert host.stats.steps == 1
        host.collect_stats = False
        host.frame(6)
        assert host.stats.index == 5      # not measured: the last measured frame stays


# ---------------------------------------------------------------------------------------------
# the demo's accumulator


def test_accumulator_turns_wall_time_into_whole_frames() -> None:
    acc = FrameAccumulator(30.0)
    assert acc.frame == 0
    assert acc.advance(1 / 60) == 0
    assert acc.advance(1 / 60) == 1          # exactly one frame after 1/30 s
    assert acc.advance(0.1) == 4
    assert acc.advance(10.0) == 11           # a stall counts as max_step (0.25 s) only
    assert acc.advance(-1.0) == 11           # a clock going backwards changes nothing
    assert FrameAccumulator(24.0, start=100).advance(0.2) == 104
