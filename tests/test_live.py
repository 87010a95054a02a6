"""Live changes (noisefx.scene.live): after a change to a running scene the frame equals a fresh
capture of the changed scene, bit for bit, and the change cost what its key's class says.

Every key marked ``live="uniform"`` in any bundled scene's passes is changed (to a value its
kind accepts) and must apply in place, without building anything; for the other classes one
key per pass is changed (the issue's: a fire weight, a landscape ``target_px`` - uniform - and
a particle emitter rate, which resimulates). After a rebuild no object of the old pass is left
(programs aside: they stay cached)."""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest

from noisefx.scene.config import SceneConfig
from noisefx.scene.host import SceneHost
from noisefx.scene.live import apply_config, live_class
from noisefx.scene.loader import load_scene
from noisefx.scene.overrides import apply_sets, with_overrides
from noisefx.schema.fields import spec_fields
from noisefx.schema.kinds import Bool, Choice, Float, Int, SceneError, Vec, toml_literal

SIZE = (64, 36)
FRAME = 4
SCENES = ("sky", "landscape", "fire_campfire", "fire_occluder", "particles", "particles_fire",
          "occluders")


def _load(name: str) -> SceneConfig:
    return with_overrides(load_scene(name), size=SIZE)


def _candidates(kind: Any, value: Any) -> Iterator[Any]:
    """Other values ``kind`` accepts, nearest first."""
    if isinstance(kind, Bool):
        yield not value
    elif isinstance(kind, Choice):
        yield from (v for v in kind.values if v != value)
    elif isinstance(kind, Int):
        yield from (v for v in (value + 1, value - 1) if kind.lo <= v <= kind.hi)
    elif isinstance(kind, Float):
        yield from (value * 1.25 + 0.05, value * 0.8, value - 0.1)
    elif isinstance(kind, Vec) and isinstance(kind.elem, Float):
        yield tuple(v * 0.8 + 0.03 for v in value)
        yield tuple(v * 1.2 - 0.05 for v in value)


def _changed(config: SceneConfig, section: str, key: str) -> SceneConfig | None:
    """``config`` with ``section.key`` changed to another valid value, or None."""
    settings = config.passes.get(section) or getattr(config, section)
    field = next(f for f in spec_fields(type(settings)) if f.name == key)
    for value in _candidates(field.metadata["spec"].kind, getattr(settings, key)):
        try:
            return apply_sets(config, [f"{section}.{key}={toml_literal(value)}"])
        except SceneError:
            continue
    return None


def _frame(host: SceneHost) -> np.ndarray:
    host.frame(FRAME)
    return host.read_rgb()


def _objects(host: SceneHost) -> list[tuple[str, str, str]]:
    return sorted((b.kind, b.name, b.owner) for b in host.pass_objects())


def _check(ctx: Any, config: SceneConfig, changed: SceneConfig) -> Any:
    host = SceneHost(ctx, config)
    try:
        _frame(host)
        host, applied = apply_config(host, changed)
        live = _frame(host)
        fresh_host = SceneHost(ctx, changed)
        try:
            fresh = _frame(fresh_host)
            assert _objects(host) == _objects(fresh_host)
        finally:
            fresh_host.release()
        assert np.array_equal(live, fresh), applied.summary()
        return applied
    finally:
        host.release()


def _uniform_keys() -> list[tuple[str, str, str]]:
    out = []
    for scene in SCENES:
        config = load_scene(scene)
        for name, settings in config.passes.items():
            for f in spec_fields(type(settings)):
                if f.metadata["spec"].live == "uniform":
                    out.append((scene, name, f.name))
    return out


@pytest.mark.parametrize("scene, section, key", _uniform_keys(),
                         ids=lambda v: v if isinstance(v, str) else "")
def test_a_uniform_key_applies_in_place_and_equals_a_fresh_capture(
        ctx: Any, scene: str, section: str, key: str) -> None:
    config = _load(scene)
    changed = _changed(config, section, key)
    assert changed is not None, f"no other valid value for {section}.{key}"
    applied = _check(ctx, config, changed)
    in_place = not (section == "particles" and config.particles.render == "voxels")
    if in_place:
        assert applied.uniform == [section] and not applied.rebuilt, applied.summary()
        assert not applied.resimulated


@pytest.mark.parametrize("scene, section, key, expect", [
    ("fire_campfire", "fire", "noise.weights", "rebuild"),
    ("fire_campfire", "fire", "variant", "rebuild"),
    ("landscape", "landscape", "octaves", "rebuild"),
    ("particles", "particles", "emitters", "resimulate"),
    ("particles", "particles", "count", "resimulate"),
    ("sky", "sky", "sun_size", "uniform"),
])
def test_each_live_class_equals_a_fresh_capture(ctx: Any, scene: str, section: str, key: str,
                                                expect: str) -> None:
    config = _load(scene)
    if key == "emitters":                 # the first emitter's rate (entries are set whole)
        s = config.particles
        first = dataclasses.replace(s.emitters[0], rate=s.emitters[0].rate * 0.5)
        changed = config.with_pass("particles", dataclasses.replace(
            s, emitters=(first, *s.emitters[1:])))
    else:
        values = {"noise.weights": "[1.0, 0.6, 0.3, 0.1]", "variant": '"turbulence3"',
                  "octaves": "6", "count": "3000", "sun_size": "3"}
        changed = apply_sets(config, [f"{section}.{key}={values[key]}"])
    top = key.split(".")[0]
    assert live_class(config.spec(section), top, section == "particles") == expect
    applied = _check(ctx, config, changed)
    assert applied.resimulated == (expect == "resimulate")
    assert (section in applied.uniform) == (expect == "uniform")


def test_new_fps_seed_or_solids_build_a_new_host_equal_to_a_fresh_one(ctx: Any) -> None:
    config = _load("particles")
    for sets in (["render.fps=24"], ["render.seed=9"]):
        applied = _check(ctx, config, apply_sets(config, sets))
        assert applied.new_host
    # a solid moved: what the occluders offer the particles changed, so everything is rebuilt
    s = config.occluders
    moved = dataclasses.replace(s.solids[0], center=(0.1, 0.5, 0.0))
    changed = config.with_pass("occluders", dataclasses.replace(
        s, solids=(moved, *s.solids[1:])))
    assert _check(ctx, config, changed).new_host


def test_camera_light_and_output_keys_need_no_rebuild(ctx: Any) -> None:
    config = _load("landscape")
    changed = apply_sets(config, ["camera.fov=35", "light.intensity=1.7", "render.exposure=1.4"])
    applied = _check(ctx, config, changed)
    assert not applied.rebuilt and not applied.uniform and not applied.new_host
