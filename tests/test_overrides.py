"""Typed overrides (issue 24): :class:`Override` is what code in the process passes; the
``--set`` strings stay at the edges and mean the same thing."""

from __future__ import annotations

import pytest

from noisefx.scene.loader import load_scene
from noisefx.scene.overrides import Override, apply_overrides, apply_sets, override_of
from noisefx.schema.kinds import SceneError


def test_an_override_is_its_set_string() -> None:
    cfg = load_scene("fire_campfire")
    typed = [Override.at("fire.steps", 64), Override(("fire", "jitter"), False),
             Override.at("render.size", (64, 36)), Override.at("fire.variant", "turbulence4")]
    assert [str(o) for o in typed] == ["fire.steps=64", "fire.jitter=false",
                                       "render.size=[64, 36]", 'fire.variant="turbulence4"']
    assert apply_overrides(cfg, typed) == apply_sets(cfg, [str(o) for o in typed])
    assert [override_of(str(o)) for o in typed] == [
        Override(o.path, list(o.value) if isinstance(o.value, tuple) else o.value)
        for o in typed]


def test_an_override_is_validated_like_the_file_and_none_restores_the_default() -> None:
    cfg = load_scene("fire_campfire")
    with pytest.raises(SceneError, match=r"^tuner: fire\.steps = -1: "):
        apply_overrides(cfg, [Override.at("fire.steps", -1)], "tuner")
    changed = apply_overrides(cfg, [Override.at("fire.steps", 7)])
    back = apply_overrides(changed, [Override.at("fire.steps", None)])
    default = type(cfg.fire)().steps
    assert changed.fire.steps == 7 and back.fire.steps == default
