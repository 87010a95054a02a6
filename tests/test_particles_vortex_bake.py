"""The vortex bake's key steps (``[particles.vortex] bake_every``, a still clock):
:class:`~noisefx.effects.particles.vortex_bake.VortexBake` bakes the vortex alone at key steps
and mixes the two around each step linearly in time, adding the fluid every step.

- a still clock (``speed = 0``): one vortex bake for the whole run, and every step's grid and
  pool bit for bit those of the per-step bake;
- ``bake_every = 4``: the key steps' grids are the per-step bake's bit for bit, the others
  within the interpolation error;
- the interpolation error against the per-step bake, over the particles scene's field
  (measured: relative RMS 2.5e-4 / 1.2e-3 / 5.2e-3 / 2.1e-2 for 2 / 4 / 8 / 16 steps, against
  1.45e-2 for freezing the field over one step, which the per-step bake already does): up to
  8 steps it stays below that, at 16 it does not;
- a replay from reset or a snapshot gives the same frames.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
import pytest

from noisefx.effects.particles.studies.standalone import Standalone
from noisefx.effects.particles.vortex_bake import VortexBake
from noisefx.scene.loader import load_scene
from noisefx.scene.overrides import apply_sets
from noisefx.scene.services import scene_services
from noisefx.scene.standalone import standalone_build
from tests.frames import replayed_frames

DT = 1.0 / 30.0


def scene_pool(**vortex: Any) -> tuple[Any, tuple[Any, ...]]:
    """The particles scene's pool (20,000 particles) with these vortex keys, and its solids."""
    cfg = load_scene("particles")
    s = cfg.passes["particles"]
    s = dataclasses.replace(s, count=20_000, vortex=dataclasses.replace(s.vortex, **vortex))
    return s, scene_services(cfg).solids


def pair(ctx: Any, settings: Any, solids: Any) -> tuple[Standalone, Standalone]:
    """The pool stepped with the settings' bake, and the same with the per-step bake."""
    keyed = Standalone(standalone_build(ctx, "particles"), settings, solids, seed=5, dt=DT)
    plain = Standalone(standalone_build(ctx, "particles"), settings, solids, seed=5, dt=DT)
    sim = plain.sim
    sim.bake = VortexBake(plain.build, settings.vortex, settings.fluid.lo, settings.fluid.hi,
                          sim.occluder_values, sim.fluid, keyed=False)
    assert keyed.sim.bake.keyed and not sim.bake.keyed
    return keyed, plain


def test_a_still_clock_bakes_the_vortex_once_and_changes_no_bit(ctx) -> None:
    """speed = 0: the vortex is baked once; each step's grid (vortex + this step's fluid) and
    the pool after 12 steps are those of baking vortex + fluid every step, bit for bit."""
    keyed, plain = pair(ctx, *scene_pool(speed=0.0))
    try:
        for _ in range(12):
            keyed.step()
            plain.step()
            assert (keyed.sim.bake.values() == plain.sim.bake.values()).all()
        assert keyed.state().tobytes() == plain.state().tobytes()
        assert keyed.sim.bake.key_bakes == 1
        assert np.abs(keyed.sim.bake.values()).max() > 0.1
    finally:
        keyed.release()
        plain.release()


def test_every_fourth_step_is_the_per_step_bake_and_the_others_mix(ctx) -> None:
    """bake_every = 4 over 13 steps: 5 vortex bakes (the keys 0, 4, 8, 12 and 16, each
    once); at steps 0, 4, 8, 12 the grid is the per-step bake's bit for bit (the fluid does
    not depend on the particles), between them it differs from it by the interpolation error
    only (relative RMS, measured 2.0e-3 at most)."""
    keyed, plain = pair(ctx, *scene_pool(bake_every=4))
    try:
        errors = []
        for k in range(13):
            keyed.step()
            plain.step()
            a, b = keyed.sim.bake.values(), plain.sim.bake.values()
            if k % 4 == 0:
                assert (a == b).all(), k
            else:
                rms = np.sqrt(np.mean(np.sum(b.astype(np.float64) ** 2, -1)))
                errors.append(np.sqrt(np.mean(np.sum((a - b).astype(np.float64) ** 2, -1)))
                              / rms)
        print(f"between key steps: relative RMS {max(errors):.2e} at most")
        assert keyed.sim.bake.key_bakes == 5            # steps 0, 4, 8, 12 and 16
        assert 0.0 < max(errors) <= 4e-3
    finally:
        keyed.release()
        plain.release()


def vortex_at(bake: VortexBake, t: float) -> np.ndarray:
    bake.step(t, 12345, (0.0, 0.0, 0.0))
    return bake.values().astype(np.float64)


def test_eight_steps_between_bakes_stay_below_the_error_of_freezing_a_step(ctx) -> None:
    """The particles scene's vortex (no fluid) baked every half step over 32 steps from
    t = 5 s: mixing bakes N steps apart linearly is off the per-step bake by less than
    freezing the field over a step is (the bake's own lag: its value at a step's start against
    its RK2 midpoint) for N <= 8, not for N = 16 - the criterion the scenes' bake_every is
    chosen by."""
    s, solids = scene_pool()
    build = standalone_build(ctx, "particles")
    try:
        from noisefx.passes.solids import occluder_uniforms

        bake = VortexBake(build, s.vortex, s.fluid.lo, s.fluid.hi,
                          occluder_uniforms(solids, np.zeros(3)), None, keyed=False)
        steps = 32
        half = [vortex_at(bake, 5.0 + k * DT / 2) for k in range(2 * steps + 1)]
    finally:
        build.res.release()
    full = half[::2]
    rms = np.sqrt(np.mean(np.sum(full[0] ** 2, -1)))

    def rel(a: np.ndarray, b: np.ndarray) -> float:
        return float(np.sqrt(np.mean(np.sum((a - b) ** 2, -1))) / rms)

    frozen = float(np.mean([rel(half[2 * k], half[2 * k + 1]) for k in range(steps)]))
    mixed = {}
    for n in (2, 4, 8, 16):
        errs = [rel(full[a] + (full[a + n] - full[a]) * (m / n), full[a + m])
                for a in range(0, steps - n + 1, n) for m in range(n)]
        mixed[n] = float(np.mean(errs))
    print(f"freezing a step {frozen:.2e}; every " + ", ".join(
        f"{n}: {e:.2e}" for n, e in mixed.items()))
    assert mixed[2] < mixed[4] < mixed[8] < frozen < mixed[16]


@pytest.mark.parametrize("bake_every", [4])
def test_a_replay_from_reset_or_a_snapshot_gives_the_same_frames(ctx, bake_every: int) -> None:
    """The particles scene (2000 particles) with bake_every = 4: frame 6 rendered fresh, after
    frame 11 (a reset and replay) and after frame 9 with a snapshot every 4 frames (restored at
    4, then stepped with keys 4 and 8 baked again): the same bits."""
    base = apply_sets(load_scene("particles"), [
        "render.size=[64, 36]", "particles.count=2000",
        f"particles.vortex.bake_every={bake_every}"])
    images = replayed_frames(ctx, base, 6, [(None, 0), (11, 0), (9, 4)])
    assert images[0].max() > 0
    assert all((img == images[0]).all() for img in images[1:])
