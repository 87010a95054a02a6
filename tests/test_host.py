"""The scene host: pass specs, phases over shared targets, GL state, seeds, the far-origin
inputs and simulations - generated for every registered pass, and proved with the test passes
(``tests/fixture_passes.py``) before any effect exists."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from noisefx.passes.api import GLState
from noisefx.passes.spec import PHASE_STATE, Phase, check_state
from noisefx.scene import host as scene_host
from noisefx.scene.config import scene_decls
from noisefx.scene.loader import load_scene, parse_document, parse_scene
from noisefx.scene.overrides import apply_sets
from noisefx.scene.registry import BUILTIN, check_specs, draw_order, plugin_specs
from noisefx.schema.fields import items_kind
from noisefx.testing import Golden
from tests import fixture_passes
from tests.frames import hosted
from tests.scenes import GOLDEN_FRAME, GOLDEN_SIZE, refused_or_skip

ALL = BUILTIN + fixture_passes.SPECS
LEAKY = (fixture_passes.LEAK, *ALL)
SIZE = GOLDEN_SIZE


def scene_of(spec, specs=ALL, sets: tuple[str, ...] = ()):
    """The spec's own scene at the golden size, with ``sets`` applied."""
    cfg = load_scene(spec.scene_name, specs=specs)
    return apply_sets(cfg, [f"render.size=[{SIZE[0]}, {SIZE[1]}]", *sets])


def render(ctx, cfg, frames=(GOLDEN_FRAME,)) -> np.ndarray:
    with hosted(ctx, cfg) as host:
        for i in frames:
            host.frame(i)
        return host.read_rgb()


def same(a: np.ndarray, b: np.ndarray) -> bool:
    return a.shape == b.shape and bool(np.array_equal(a, b))


# ---------------------------------------------------------------------------------------------
# the one list


# The frame's phases in the order docs/architecture.md ("The phases of a frame") states them.
FRAME_PHASES = (Phase.OPAQUE, Phase.BACKGROUND, Phase.TRANSLUCENT)   # the sky after the opaque


def expected_order(specs) -> list[str]:
    """The draw-order rule stated independently of ``draw_order`` (a sort on (phase, index)):
    phase by phase as FRAME_PHASES lists them, and within a phase in list order."""
    return [s.name for phase in FRAME_PHASES for s in specs if s.phase is phase]


def every_section(specs) -> str:
    """A scene with every pass's section at its defaults, written in reverse list order (file
    order must not matter); array-of-tables sections ([[occluders]]) given empty, first (TOML
    wants top-level keys before any table)."""
    arrays = [s for s in specs if items_kind(s.settings) is not None]
    return "".join(f"{s.name} = []\n" for s in reversed(arrays)) + "".join(
        f"[{s.name}]\n" for s in reversed(specs) if s not in arrays)


def test_schema_and_draw_order_come_from_the_spec_list(ctx) -> None:
    """The schema has one optional section per spec, in list order; the draw order (of the
    parsed scene and of the passes the host builds) is FRAME_PHASES, then list order - for
    the registry as it is, so a new effect needs no edit here."""
    decls = scene_decls(ALL)
    assert [d.name for d in decls if d.optional] == [s.name for s in ALL]
    assert all(d.cls is s.settings for d, s in zip(decls[3:], ALL, strict=True))
    assert set(FRAME_PHASES) == set(Phase)          # a new phase must be placed in the rule
    assert {s.phase for s in ALL} == set(Phase)     # every phase is exercised
    order = [s.name for s in draw_order(ALL)]
    assert order == expected_order(ALL)
    assert order != [s.name for s in ALL]           # the test passes interleave: a real sort
    # within a phase the list decides: reversed or rotated lists reorder each phase alike
    for specs in (ALL[::-1], ALL[3:] + ALL[:3]):
        assert [s.name for s in draw_order(specs)] == expected_order(specs)
    # the built-in registry alone follows the same rule
    assert [s.name for s in draw_order(BUILTIN)] == expected_order(BUILTIN)
    cfg = parse_scene(every_section(ALL), Path("/x/s.toml"), specs=ALL)
    assert list(cfg.passes) == order
    assert list(cfg.pass_sections()) == order
    with hosted(ctx, apply_sets(cfg, ["render.size=[32, 18]"])) as host:
        assert host.pass_names() == order


def test_spec_names_are_unique_and_not_fixed_sections() -> None:
    with pytest.raises(ValueError, match="taken"):
        check_specs((*BUILTIN, BUILTIN[0]))
    with pytest.raises(ValueError, match="taken"):
        check_specs((dataclasses.replace(BUILTIN[0], name="render"),))
    with pytest.raises(ValueError, match="cannot import"):
        plugin_specs("no_such_module_here")
    assert plugin_specs("tests.fixture_passes") == fixture_passes.SPECS


def test_every_builtin_pass_has_a_bundled_scene_and_a_golden() -> None:
    from noisefx.scene.loader import bundled_scenes

    golden = Path(__file__).parent / "golden"
    for spec in BUILTIN:
        assert spec.scene_name in bundled_scenes(), spec.name
        assert (golden / f"{spec.name}.png").is_file(), spec.name
        assert spec.name in load_scene(spec.scene_name).passes


@pytest.mark.gl41
@pytest.mark.parametrize("spec", BUILTIN, ids=lambda s: s.name)
def test_golden_of_every_builtin_pass(ctx, golden: Golden, spec) -> None:
    cfg = scene_of(spec, BUILTIN)
    refused_or_skip(ctx, cfg)
    golden(spec.name, render(ctx, cfg))


def test_phase_states_and_what_they_forbid() -> None:
    assert PHASE_STATE[Phase.BACKGROUND] == GLState(depth_test=True, at_far=True)   # no write
    assert PHASE_STATE[Phase.OPAQUE] == GLState(depth_test=True, depth_write=True)
    assert not PHASE_STATE[Phase.TRANSLUCENT].depth_write
    assert PHASE_STATE[Phase.TRANSLUCENT].blend is not None
    with pytest.raises(ValueError, match="only opaque passes may write depth"):
        check_state(Phase.TRANSLUCENT, GLState(depth_test=True, depth_write=True), "x")
    with pytest.raises(ValueError, match="do not blend"):
        check_state(Phase.OPAQUE, GLState(blend="additive", depth_test=True, depth_write=True),
                    "x")
    for no_depth in (GLState(depth_test=True), GLState(depth_write=True)):
        with pytest.raises(ValueError, match="opaque passes test and write depth"):
            check_state(Phase.OPAQUE, no_depth, "x")
    with pytest.raises(ValueError):
        GLState(blend="multiply")


# ---------------------------------------------------------------------------------------------
# generated for every registered pass


@pytest.mark.parametrize("spec", ALL, ids=lambda s: s.name)
def test_absent_section_builds_nothing_of_the_pass(ctx, spec) -> None:
    cfg = scene_of(spec)
    others = {k: v for k, v in cfg.raw.items() if k != spec.name}
    with hosted(ctx, parse_document(others, cfg.source, specs=ALL)) as host:
        assert spec.name not in host.pass_names()
        assert [b for b in host.built() if b.owner == spec.name] == []
        host.frame(1)
        assert [b for b in host.built() if b.owner == spec.name] == []
    with hosted(ctx, cfg) as host:
        assert spec.name in host.pass_names()
        built = [b for b in host.built() if b.owner == spec.name]
        # it did build something (a pass that only emits light, test_lamp, builds nothing of
        # its own: its output is the light)
        assert built or spec.lights_of(cfg.passes[spec.name]) > 0


HOST_OBJECTS = ("target/", "output/", "common/")   # the host's own: targets, the output step


@pytest.mark.parametrize("spec", ALL, ids=lambda s: s.name)
def test_every_object_a_pass_makes_is_recorded_as_its_own(ctx, spec) -> None:
    """Also what a pass makes lazily while its simulation steps or it draws (noise blocks bound
    on first use): after a few frames every object without an owner is the host's."""
    with hosted(ctx, scene_of(spec)) as host:
        host.frame(3)
        host.frame(1)                     # a rewind: reset and replay
        orphans = [b.name for b in host.built()
                   if not b.owner and not b.name.startswith(HOST_OBJECTS)]
        assert orphans == []
        assert {b.owner for b in host.built()} - {""} <= set(host.pass_names())


@pytest.mark.parametrize("spec", ALL, ids=lambda s: s.name)
def test_frame_is_the_same_fresh_after_a_later_frame_and_twice(ctx, spec) -> None:
    cfg = scene_of(spec)
    fresh = render(ctx, cfg, (12,))
    assert same(fresh, render(ctx, cfg, (30, 12)))        # a later frame first (rewind)
    assert same(fresh, render(ctx, cfg, (12, 12)))        # twice
    assert same(fresh, render(ctx, cfg, (5, 12)))         # an earlier frame first (forward)


@pytest.mark.parametrize("spec", ALL, ids=lambda s: s.name)
def test_no_gl_state_leaks_into_a_pass_or_the_next_scene(ctx, spec) -> None:
    cfg = scene_of(spec, sets=("render.background=[0.3, 0.4, 0.5]",))
    alone = render(ctx, cfg)
    # a pass that changes blending, culling, depth and wireframe behind the host's back, drawn
    # first: the host restores GL's defaults after it, so the image is the same
    base = load_scene(spec.scene_name, specs=LEAKY)
    leaky = apply_sets(parse_document({**base.raw, "test_leak": {}}, base.source, LEAKY),
                       [f"render.size=[{SIZE[0]}, {SIZE[1]}]",
                        "render.background=[0.3, 0.4, 0.5]"])
    with hosted(ctx, leaky) as host:
        assert host.pass_names()[0] == "test_leak"
        host.frame(GOLDEN_FRAME)
        with_leak = host.read_rgb()
    assert same(alone, with_leak)
    # and another scene rendered on the same context in between changes nothing
    other = scene_of(ALL[(ALL.index(spec) + 1) % len(ALL)])
    render(ctx, other)
    assert same(alone, render(ctx, cfg))


@pytest.mark.parametrize("spec", ALL, ids=lambda s: s.name)
def test_targets_survive_a_resize(ctx, spec) -> None:
    cfg = scene_of(spec)
    with hosted(ctx, cfg) as host:
        host.frame(3)
        host.resize((100, 60))
        host.frame(GOLDEN_FRAME)
        resized = host.read_rgb()
        names = sorted(b.name for b in host.built() if b.name.startswith("target/"))
        assert len(names) == len(set(names))          # the old targets were released
    fresh = render(ctx, apply_sets(cfg, ["render.size=[100, 60]"]))
    assert same(resized, fresh)


def test_a_factory_that_makes_no_pass_is_named(ctx) -> None:
    """The host calls every member of :class:`Pass` without probing, so a factory must make a
    subclass of it; anything else stops the build with a TypeError naming the pass."""

    class NotAPass:
        name = "test_box"

        def render(self, frame) -> None: ...

    box = next(s for s in fixture_passes.SPECS if s.name == "test_box")
    specs = tuple(dataclasses.replace(s, factory=lambda build, settings: NotAPass())
                  if s is box else s for s in fixture_passes.SPECS)
    cfg = load_scene(box.scene_name, specs=BUILTIN + specs)
    with pytest.raises(TypeError) as info, hosted(ctx, cfg):
        pass
    assert str(info.value).startswith("pass 'test_box': its factory made a NotAPass, not a "
                                      "noisefx.passes.api.Pass")


def test_the_host_does_not_probe_its_passes() -> None:
    """Every member the host uses is the base class's (issue 24: no getattr probing)."""
    source = Path(scene_host.__file__).read_text()
    assert "getattr(" not in source and "hasattr(" not in source
