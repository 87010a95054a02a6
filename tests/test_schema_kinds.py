"""The schema's bool, variable-length list and nested-table kinds, the shared noise sub-table
(validated through noisefx.noise.params), rules across sections, sections written as top-level
arrays of tables, and ``--set`` parsing."""

# setting() returns dataclasses.Field objects (like field()); RUF009 cannot see that.

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import pytest

from noisefx.noise.params import normalize
from noisefx.noise.registry import get
from noisefx.noise.settings import NoiseSettings, noise_table
from noisefx.passes.spec import PassSpec, Phase
from noisefx.scene.config import scene_decls
from noisefx.scene.docs import reference_markdown
from noisefx.scene.overrides import apply_sets, parse_set
from noisefx.scene.registry import BUILTIN
from noisefx.schema.fields import Needs, SceneRule, setting
from noisefx.schema.kinds import Bool, Float, KindError, List, SceneError, Tables
from noisefx.schema.reference import markdown_reference
from tests import fixture_passes
from tests.scenes import parse_text, scene_error

SPECS = BUILTIN + fixture_passes.SPECS


def parse(text: str, specs=SPECS):
    return parse_text(text, specs=specs)


def error(text: str, key: str, specs=SPECS) -> str:
    """The one-line message of the SceneError about ``key`` (tests/scenes.py)."""
    return str(scene_error(text, key, specs=specs))


def test_bool_kind_takes_only_toml_booleans() -> None:
    assert Bool().coerce(True, None) is True
    for bad in (1, 0, "true", 1.0):
        with pytest.raises(KindError, match="true or false"):
            Bool().coerce(bad, None)
    assert parse("[test_quad]\npattern = true\n").test_quad.pattern is True
    error("[test_quad]\npattern = 1\n", "test_quad.pattern")


def test_list_kind_bounds_its_length_and_elements() -> None:
    kind = List(Float(0.0, 1.0), 1, 3)
    assert kind.coerce([0.5, 1], None) == (0.5, 1.0)
    for bad, why in (([], "got 0"), ([0.1] * 4, "got 4"), ([0.5, 2.0], "element [1]"),
                     ("x", "got string")):
        with pytest.raises(KindError, match=why.replace("[", r"\[")):
            kind.coerce(bad, None)


def test_noise_table_defaults_and_partial_tables_keep_the_pass_defaults() -> None:
    cfg = parse("[test_quad]\n")
    assert cfg.test_quad.noise == NoiseSettings(function="simplex3", scale=0.5)
    cfg = parse("[test_quad.noise]\nfunction = \"fbm3\"\noctaves = 3.5\n")
    noise = cfg.test_quad.noise
    assert (noise.function, noise.octaves, noise.scale, noise.hash) == ("fbm3", 3.5, 0.5, 3)
    inline = parse("[test_quad]\nnoise = { function = \"fbm3\", octaves = 3.5 }\n")
    assert inline.test_quad.noise == noise
    p = noise.params(pass_seed := 99)
    assert p == normalize(get("fbm3"), {"seed": pass_seed, "hash": 3, "octaves": 3.5})
    assert noise.params(1).seed == 1 and parse(
        "[test_quad.noise]\nseed = 4\n").test_quad.noise.params(1).seed == 4


@pytest.mark.parametrize(("text", "key", "needle"), [
    ('[test_quad.noise]\nfunction = "curl3"\n', "test_quad.noise.function",
     "simplex3, fbm3 for this pass"),
    ('[test_quad.noise]\nfunction = "simplex33"\n', "test_quad.noise.function", "one of"),
    ("[test_quad.noise]\noctaves = 4\n", "test_quad.noise.octaves",
     "applies only to the fractal sums (fbm3), not to simplex3"),
    ('[test_quad.noise]\nfunction = "fbm3"\noctaves = 17\n', "test_quad.noise.octaves",
     "0..16"),
    ('[test_quad.noise]\nfunction = "fbm3"\nweights = []\n', "test_quad.noise.weights",
     "1 to 16"),
    ("[test_quad.noise]\nscale = 0\n", "test_quad.noise.scale", "> 0"),
    ("[test_quad.noise]\nhash = 4\n", "test_quad.noise.hash", "1..3"),
    ("[test_quad.noise]\nspeed = 1\n", "test_quad.noise.speed", "unknown key"),
    ("[test_quad]\nnoise = 3\n", "test_quad.noise", "a table"),
])
def test_noise_table_errors_name_the_key(text: str, key: str, needle: str) -> None:
    assert needle in error(text, key)


def test_noise_params_wrap_flow_time_for_the_far_origin_path() -> None:
    from noisefx.noise.ref_flow import wrap_time

    week = 7 * 86400.25
    p = noise_table(("flow3",)).default.params(0, time=week)
    assert p.time == normalize(get("flow3"), {"time": wrap_time(week)}).time
    assert 0.0 <= p.time < 256.0


def test_noise_table_checks_its_own_defaults() -> None:
    with pytest.raises(ValueError, match="defaults"):
        noise_table(("simplex3",), octaves=3.0)
    with pytest.raises(KeyError):
        noise_table(("simplex9",))


def test_set_reaches_nested_tables_and_is_validated_like_the_file() -> None:
    cfg = parse('[test_quad.noise]\nfunction = "fbm3"\n')
    new = apply_sets(cfg, ["test_quad.noise.octaves=2.5", "test_quad.pattern=true",
                           'test_quad.blend="additive"', "test_quad.noise.function=fbm3"])
    assert new.test_quad.noise.octaves == 2.5 and new.test_quad.pattern
    assert new.test_quad.blend == "additive" and cfg.test_quad.noise.octaves is None
    with pytest.raises(SceneError) as info:
        apply_sets(cfg, ["test_quad.noise.octaves=99"])
    assert info.value.key == "test_quad.noise.octaves" and info.value.file == "--set"


def test_parse_set_reads_toml_values_else_strings() -> None:
    assert parse_set("a.b=2") == (["a", "b"], 2)
    assert parse_set("a.b = 2.5") == (["a", "b"], 2.5)
    assert parse_set("a.b=[1, 2]") == (["a", "b"], [1, 2])
    assert parse_set("a.b=true") == (["a", "b"], True)
    assert parse_set("a.b=flow3") == (["a", "b"], "flow3")
    assert parse_set('a.b="x y"') == (["a", "b"], "x y")
    assert parse_set("a.b.c=nan")[1] != parse_set("a.b.c=nan")[1]   # NaN, rejected later
    for bad in ("a=1", "a.b", ".b=1", "a..b=1"):
        with pytest.raises(SceneError):
            parse_set(bad)


@dataclass(frozen=True)
class NeedsBox:
    """A section that needs the box (test)."""

    use_box: bool = setting(False, Bool(), "draw next to the box")
    SCENE_RULES: ClassVar[tuple[SceneRule, ...]] = (Needs("use_box", "test_box"),)


def test_rule_across_sections() -> None:
    specs = (*SPECS, PassSpec("needs_box", NeedsBox, fixture_passes.BoxPass, Phase.OPAQUE))
    assert parse("[needs_box]\nuse_box = false\n", specs).needs_box.use_box is False
    assert parse("[needs_box]\nuse_box = true\n[test_box]\n", specs).needs_box.use_box
    assert "needs a [test_box] section" in error("[needs_box]\nuse_box = true\n",
                                                 "needs_box.use_box", specs)
    assert "`use_box` = true needs a `[test_box]` section" in Needs("use_box", "test_box").doc()


def test_reference_documents_the_noise_table_once() -> None:
    text = reference_markdown()
    assert text.count("### `noise` sub-table of a pass") == 1
    for key in ("function", "hash", "seed", "weights", "lacunarity", "octaves", "scale"):
        assert f"| `{key}` |" in text
    assert "test_quad" not in text      # test passes never reach the README


@dataclass(frozen=True)
class Dot:
    """One dot (test)."""

    r: float = setting(1.0, Float(0.0, 10.0, lo_open=True), "radius")


@dataclass(frozen=True)
class Dots:
    """Dots, one [[dots]] table each (test): a section written as a top-level array."""

    items: tuple[Dot, ...] = setting((), Tables(Dot, most=3), "the dots", default_doc="none")
    ITEMS: ClassVar[str] = "items"


def test_section_written_as_a_top_level_array_of_tables() -> None:
    specs = (*SPECS, PassSpec("dots", Dots, fixture_passes.BoxPass, Phase.OPAQUE))
    cfg = parse("[[dots]]\nr = 2.0\n[[dots]]\n", specs)
    assert cfg.dots == Dots(items=(Dot(2.0), Dot(1.0)))
    assert parse("dots = []\n", specs).dots == Dots() and "dots" in parse("dots = []\n",
                                                                          specs).passes
    assert parse("", specs).dots is None
    assert "> 0" in error("[[dots]]\n[[dots]]\nr = 0\n", "dots[1].r", specs)   # no ".items"
    assert "at most 3 [[dots]] tables (got 4)" in error("[[dots]]\n" * 4, "dots", specs)
    assert "one [[dots]] table per entry" in error("[dots]\nr = 1\n", "dots", specs)
    assert "allowed: " in error("r = 1\n", "r", specs)          # no hint towards dots.items
    with pytest.raises(SceneError, match="array of tables"):
        apply_sets(cfg, ["dots.r=3"])
    text = markdown_reference(scene_decls(specs))
    part = text.split("### `[[dots]]`", 1)[1].split("\n### ", 1)[0]
    assert "Dots, one [[dots]] table each" in part and "At most 3 tables." in part
    assert "| `r` |" in part and "`dots = []`" in part
    assert "[dots]`" not in text and "dots.items" not in text
