"""The fluid at a lower rate than the particles (``[particles.fluid] step_every``):

- with N = 2 the pool's fluid advances at even step indices by 2 dt and holds in between:
  its states are those of a separate grid stepped by 2 dt with the same sources, bit for bit;
- a replay from reset or from a snapshot at a held step gives the same frames;
- the key's range is checked;
- the fluid-rate study's verdict (a rate is safe where its errors, the energy's too, stay
  within 2x the scene step's own; the energy within 5 % at least) on rows made up here.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from noisefx.effects.particles.fluid import FluidGrid
from noisefx.effects.particles.fluid_settings import FluidSettings
from noisefx.effects.particles.particles import fluid_sources
from noisefx.effects.particles.studies import fluid_rate
from noisefx.effects.particles.studies.standalone import Standalone
from noisefx.passes.study import Row
from noisefx.scene.loader import load_scene
from noisefx.scene.overrides import apply_sets
from noisefx.scene.standalone import standalone_build
from noisefx.schema.fields import validate_section
from noisefx.schema.kinds import Context, SceneError
from tests.frames import replayed_frames

DT = 1.0 / 30.0


def test_the_fluid_advances_every_n_steps_by_n_steps_time_and_holds_between(ctx) -> None:
    s = load_scene("particles").passes["particles"]
    s = dataclasses.replace(s, count=2000, fluid=dataclasses.replace(s.fluid, step_every=2))
    sources = fluid_sources(s)
    with Standalone(standalone_build(ctx, "particles"), s, seed=5, dt=DT) as pool:
        build = standalone_build(ctx, "particles")
        try:
            alone = FluidGrid(build, s.fluid, (), np.asarray(s.origin))
            alone.reset()
            held = []
            for k in range(6):
                pool.step()
                if k % 2 == 0:
                    alone.step(2 * DT, sources)
                got = pool.sim.fluid.state_array()
                assert got.tobytes() == alone.state_array().tobytes(), k
                held.append(got)
            assert all((held[k] == held[k + 1]).all() for k in (0, 2, 4))
            assert not (held[1] == held[2]).all() and np.abs(held[-1][..., 1]).max() > 0.01
        finally:
            build.res.release()


def test_a_replay_from_reset_or_a_held_snapshot_gives_the_same_frames(ctx) -> None:
    """frame 7 rendered fresh, after frame 11 (reset and replay) and after frame 9 with a
    snapshot every 5 frames (restored at 5, a held step of step_every = 2): the same bits."""
    base = apply_sets(load_scene("particles"), [
        "render.size=[64, 36]", "particles.count=2000", "particles.fluid.step_every=2"])
    images = replayed_frames(ctx, base, 7, [(None, 0), (11, 0), (9, 5)])
    assert images[0].max() > 0
    assert all((img == images[0]).all() for img in images[1:])


@pytest.mark.parametrize("bad", [0, 17, 2.5])
def test_step_every_range(bad) -> None:
    ctx = Context("scene.toml", Path("."), (Path("."),))
    assert validate_section(FluidSettings, {"step_every": 16}, ctx,
                            "particles.fluid").step_every == 16
    with pytest.raises(SceneError, match="step_every"):
        validate_section(FluidSettings, {"step_every": bad}, ctx, "particles.fluid")


def rate_row(rate: int, rel: float, mean: float, energy: float) -> Row:
    return Row(f"every {rate}", {"kind": "fluid_rate", "rate": rate}, math.nan, math.nan,
               {"rel_rms": rel, "mean_rel": mean, "ke_ratio": energy, "ms": 10.0 / rate})


def test_the_verdict_reads_each_rate_against_the_scene_steps_own_error() -> None:
    own = rate_row(1, 0.06, 0.03, 1.0)
    assert fluid_rate.safe(own, own)
    assert fluid_rate.safe(rate_row(2, 0.12, 0.06, 1.04), own)        # at the limits
    assert not fluid_rate.safe(rate_row(2, 0.121, 0.03, 1.0), own)    # seen field
    assert not fluid_rate.safe(rate_row(2, 0.06, 0.061, 1.0), own)    # mean field
    assert not fluid_rate.safe(rate_row(2, 0.06, 0.03, 0.94), own)    # energy lost
    warm = rate_row(1, 0.06, 0.03, 1.05)          # rate 1 itself 5 % off in energy
    assert fluid_rate.safe(warm, warm)
    assert fluid_rate.safe(rate_row(2, 0.06, 0.03, 1.099), warm)      # within 2x its 5 %
    assert not fluid_rate.safe(rate_row(2, 0.06, 0.03, 1.11), warm)


class _Session:
    """What fluid_rate.goal reads: the rows measured so far."""

    def __init__(self, rows: list[Row]) -> None:
        self.state = {"rows": rows}


def test_the_goal_row_names_the_safe_rates() -> None:
    rows = [rate_row(1, 0.06, 0.03, 1.0), rate_row(2, 0.1, 0.05, 1.0),
            rate_row(3, 0.25, 0.14, 0.9)]
    case = fluid_rate.goal_cases()[0]
    got = fluid_rate.goal(_Session(rows), case)
    assert "safe: every 1, 2." in got.extra["goal"] and got.extra["met"] is True
    got = fluid_rate.goal(_Session(rows[1:]), case)                   # no rate-1 row
    assert got.extra["met"] is None
