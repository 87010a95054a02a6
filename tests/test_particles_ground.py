"""The particles on the terrain (issue 17): the ground baked around the simulation's origin is
the twin's height within millimetres; one step with it equals the float64 twin (the push-out
along the bilinear ground's normal); after 600 steps of the showcase no particle is below the
terrain by more than 1 cm, and some have touched it."""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from noisefx.effects.particles.studies.standalone import Standalone
from noisefx.passes.api import Services
from noisefx.passes.ground import GroundMap
from noisefx.scene.loader import load_scene
from noisefx.scene.overrides import apply_sets, with_overrides
from noisefx.scene.services import scene_services
from noisefx.scene.standalone import standalone_build
from tests.frames import hosted
from tests.test_particles_step import DT, compare, settings

SHOWCASE = load_scene("showcase")
GROUND = scene_services(SHOWCASE).ground
ORIGIN = np.asarray(SHOWCASE.particles.origin, dtype=np.float64)


def test_the_baked_ground_is_the_twin_within_millimetres() -> None:
    """Bilinear between nodes 0.125 m apart (the default) on the showcase's hills (finest
    octave 1.6 m): measured 4.6 mm at most over 20 000 random points of the 32 m square;
    asserted 1 cm. (0.25 m nodes: 2.0 cm.)"""
    bake = GroundMap.bake(GROUND, ORIGIN, 32.0, 0.125)
    rng = np.random.default_rng(3)
    xz = rng.uniform(-15.9, 15.9, (20_000, 2))
    inside, h, _ = bake.sample(xz)
    truth = GROUND.height(xz + ORIGIN[[0, 2]]) - ORIGIN[1]
    assert inside.all()
    assert np.abs(h - truth).max() < 0.01, np.abs(h - truth).max()
    outside, _, _ = bake.sample(np.array([[20.0, 0.0], [0.0, -17.0]]))
    assert not outside.any()


def test_one_step_with_the_ground_equals_the_twin(ctx: Any) -> None:
    """4096 particles within 0.4 m of the ground, falling at 2 m/s: one GPU step and the twin's
    (positions within the step tests' tolerance); every particle the step moved ends on or
    above the bilinear ground (float32 rounding: 1e-5 m), and the contacts are counted."""
    s = settings(count=4096, origin=tuple(ORIGIN), drift=(0.0, -2.0, 0.0),
                 ground_extent=16.0, ground_cell=0.25)
    build = standalone_build(ctx, "particles", services=Services(ground=GROUND))
    with Standalone(build, s, seed=5, dt=DT) as sa:
        state = sa.sim.state()
        rng = np.random.default_rng(9)
        xz = rng.uniform(-6.0, 6.0, (s.count, 2))
        _, h, _ = sa.sim.ground.sample(xz)
        pos = np.column_stack([xz[:, 0], h + rng.uniform(-0.02, 0.4, s.count), xz[:, 1]])
        state["pos_age"][:, :3] = pos
        state["pos_age"][:, 3] = 0.5
        state["vel_life"][:, 3] = 10.0
        state["vel_life"][:, :3] = 0.0
        sa.write(state)
        sa.sim.take_counters()
        sa.step(DT, index=3)
        gpu = sa.state()
        counters = sa.sim.take_counters()
        res = sa.twin_step(state, 3, DT)
    compare(gpu, res, state)
    x = gpu["pos_age"][:, :3].astype(np.float64)
    inside, h, _ = GroundMap.bake(GROUND, ORIGIN, 16.0, 0.25).sample(x[:, [0, 2]])
    assert inside.all() and (x[:, 1] >= h - 1e-5).all()
    assert counters["ground_contacts"] > 500


def test_after_600_steps_of_the_showcase_no_particle_is_below_the_terrain(ctx: Any) -> None:
    """The showcase with a pool of 20 000 (the same rates: shorter lives, so many generations
    in 600 steps): every particle within the baked square is at most 1 cm below the float64
    terrain (the bake's 2 mm and the skin), and the ground was touched."""
    config = apply_sets(with_overrides(SHOWCASE, size=(32, 18)), ["particles.count=20000"])
    with hosted(ctx, config) as host:
        sim = next(p for spec, p, _ in host.passes if spec.name == "particles").simulation
        contacts = 0.0
        for frame in range(0, 601, 100):
            host.advance_to(frame)
            contacts += sim.take_counters()["ground_contacts"]
        state = sim.state()
    born = state["pos_age"][:, 3] >= 0.0
    x = state["pos_age"][born, :3].astype(np.float64)
    inside = (np.abs(x[:, [0, 2]]) < 16.0).all(axis=1)
    world = x[inside] + ORIGIN
    below = GROUND.height(world[:, [0, 2]]) - world[:, 1]
    assert inside.mean() > 0.99 and born.sum() > 10_000
    assert below.max() < 0.01, below.max()
    assert contacts > 0


def test_a_scene_without_a_landscape_bakes_no_ground(ctx: Any) -> None:
    config = with_overrides(load_scene("particles_fire"), size=(32, 18))
    with hosted(ctx, config) as host:
        sim = next(p for spec, p, _ in host.passes if spec.name == "particles").simulation
        assert sim.ground is None and "ground_contacts" not in sim.take_counters()
        assert not [b for b in host.built() if b.name == "particles/ground"]
    assert dataclasses.is_dataclass(SHOWCASE.particles)
