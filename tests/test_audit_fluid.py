"""``[particles.fluid] step_every`` through the scene host (no bundled scene uses it; issue 26,
part 10): at 30 fps with step_every = 3 the fluid holds the state of a 10 fps scene's fluid
stepped every frame - one step of 0.1 s per three frames, at the first of them - seeking back
and forth included. The particles scene at 64x36 with 2,000 particles."""

from __future__ import annotations

from typing import Any

import numpy as np

from noisefx.scene.loader import load_scene
from noisefx.scene.overrides import apply_sets
from tests.frames import hosted

SETS = ["render.size=[64, 36]", "particles.count=2000"]


def _fluid(host: Any, frame: int) -> np.ndarray:
    host.frame(frame)
    sim = next(p for spec, p, _ in host.passes if spec.name == "particles").simulation
    return sim.fluid.state_array().copy()


# guards: fluid.step_every (the fluid steps at every N-th step index, by N steps' time)
def test_step_every_3_at_30_fps_is_the_10_fps_fluid_held_for_three_frames(ctx: Any) -> None:
    """Frames 1-3 of the 30 fps, step_every = 3 scene hold the fluid of frame 1 of the same
    scene at 10 fps (step_every = 1), frames 4-6 that of its frame 2, bit for bit, in the
    order 6, 2, 4, 1, 3, 5 (replays from reset); and the fluid moves between the two."""
    slow = apply_sets(load_scene("particles"), [*SETS, "render.fps=10.0"])
    fast = apply_sets(load_scene("particles"),
                      [*SETS, "render.fps=30.0", "particles.fluid.step_every=3",
                       "render.snapshot_every=0"])
    with hosted(ctx, slow) as host:
        want = {1: _fluid(host, 1), 2: _fluid(host, 2)}
    assert not np.array_equal(want[1], want[2])
    with hosted(ctx, fast) as host:
        for frame in (6, 2, 4, 1, 3, 5):
            got = _fluid(host, frame)
            assert got.tobytes() == want[(frame + 2) // 3].tobytes(), frame
