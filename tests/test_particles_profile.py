"""``noisefx bench particles-profile`` (:mod:`noisefx.effects.particles.studies.profile`): a
scene's particle step part by part and cheaper settings of its fixed part, on a small pool (a
benchmark: no timing is asserted, only what it measured and how it reads)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from noisefx.effects.particles.limits import STATE_DTYPE
from noisefx.effects.particles.studies.profile import VARIANTS, density, density_error
from noisefx.scene.loader import load_scene
from tests.scenes import run_cli


def test_the_profile_names_every_part_and_variant() -> None:
    """The showcase's pool at 2,000 particles, 4 steps after 4: one row per variant (the
    scene's first, with no error against itself), the other stepper's (the same pool, bit for
    bit), the seed and the no-spawn rows, and the parts: fluid, bake, spawn and advect, the
    last two adding up to the scene's stepper's pass; with ``--frames`` the sprites' ms with
    the look and without."""
    result = run_cli("bench", "particles-profile", "--set", "particles.count=2000",
                     "--warm", "4", "--steps", "4", "--frames", "2", "--json", timeout=600)
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    names = [r["variant"] for r in data["rows"]]
    other = {"compute": "feedback", "feedback": "compute"}[data["stepper"]]
    assert names == [n for n, _ in VARIANTS] + [f"stepper {other}", "seed + 1",
                                                 "scene, no spawn"]
    scene = data["rows"][0]
    assert scene["density_error"] == 0.0 and scene["count"] == 2000
    assert scene["stepper"] == data["stepper"]
    if "llvmpipe" in data["renderer"]:
        assert data["stepper"] == "compute"           # the scene's auto, on llvmpipe
    twin = data["rows"][len(VARIANTS)]
    assert twin["stepper"] == other and twin["same_pool"] and twin["density_error"] == 0.0
    assert f"`stepper {other}`" in data["table"] and "bit for bit" in data["table"]
    assert all(r["step"] > 0 and r["fluid"] > 0 for r in data["rows"])
    parts = data["parts"]
    assert set(parts) == {"fluid", "bake", "spawn", "advect", "step"}
    assert parts["spawn"] + parts["advect"] == pytest.approx(scene["spawn + advect"])
    assert data["rows"][-1]["density_error"] > 0.0          # spawns at the centre: it shows
    assert "| spawn |" in data["table"] and "| half the pool" in data["table"]
    look = data["look"]                      # --frames: the sprites, the look on and off
    assert look["frames"] == 2 and look["look ms"] > 0 and look["plain ms"] > 0
    assert "the scene's look against it off" in data["table"]


@pytest.mark.parametrize(("args", "needle"), [
    (["--steps", "0"], "--steps"),
    (["--scene", "sky"], "has no [particles]"),
    (["--set", "particles.count=0"], "particles.count"),
])
def test_bad_profile_arguments_are_one_line_and_exit_2(args: list[str], needle: str) -> None:
    bad = run_cli("bench", "particles-profile", *args)
    assert bad.returncode == 2, bad.stderr
    assert needle in bad.stderr and bad.stderr.count("\n") == 1, bad.stderr


def test_the_density_error_sees_a_moved_plume_and_not_a_reordered_one() -> None:
    """Binned on the showcase's fluid box: the same particles in another order have error 0,
    the plume moved by a bin's width has error well above it; unborn particles are not
    counted."""
    s = load_scene("showcase").passes["particles"]
    rng = np.random.default_rng(3)
    state = np.zeros(4000, dtype=STATE_DTYPE)
    state["pos_age"][:, :3] = rng.normal((0.0, 2.0, 0.0), 0.4, (4000, 3))
    ref = density(state, s)
    assert density_error(density(state[::-1].copy(), s), ref) == 0.0
    moved = state.copy()
    moved["pos_age"][:, 0] += 4 * (s.fluid.hi[0] - s.fluid.lo[0]) / s.fluid.cells[0]
    assert density_error(density(moved, s), ref) > 0.5
    unborn = state.copy()
    unborn["pos_age"][:, 3] = -1.0
    assert density(unborn, s).sum() == 0.0
