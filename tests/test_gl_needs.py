"""What a pass needs of the GL context (``PassSpec.requires``, :mod:`noisefx.gl.caps`): the
lines that name what is missing, the host's refusal of a scene before anything is built (the
whole list, not the first), ``noisefx info``'s list of the passes a context can build and the
CLI's one line and exit 2."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from noisefx.gl.caps import LIMIT_ENUMS, Capabilities, GLNeed
from noisefx.gl.shaders import recording
from noisefx.passes.spec import unbuildable
from noisefx.scene.host import SceneHost, UnbuildableError
from noisefx.scene.loader import parse_scene
from noisefx.scene.registry import BUILTIN
from tests import fixture_passes, needy_passes
from tests.scenes import run_cli

MODULES = {"NOISEFX_PASS_MODULES": "tests.fixture_passes,tests.needy_passes"}
OLD = Capabilities(410, frozenset({"GL_ARB_tessellation_shader"}),
                   {"GL_MAX_VERTEX_SHADER_STORAGE_BLOCKS": 0})
NEW = Capabilities(460, frozenset({"GL_ARB_shader_storage_buffer_object"}),
                   {"GL_MAX_VERTEX_SHADER_STORAGE_BLOCKS": 16})


def expected(caps: Capabilities) -> dict[str, str]:
    """The lines tests/needy_passes.py's passes are refused with on ``caps``."""
    values = {"version": caps.version_text,
              "storage": caps.limit("GL_MAX_VERTEX_SHADER_STORAGE_BLOCKS")}
    return {name: line.format(**values) for name, line in needy_passes.REFUSED.items()}


def test_a_need_names_the_first_thing_missing_and_why() -> None:
    need = GLNeed("storage buffers in the step", 430,
                  extensions=("GL_ARB_shader_storage_buffer_object",),
                  limits=(("GL_MAX_VERTEX_SHADER_STORAGE_BLOCKS", 1),))
    assert need.unmet(OLD) == "OpenGL 4.3 (storage buffers in the step); this context has 4.1"
    assert need.unmet(NEW) is None
    no_ext = Capabilities(460, frozenset(), NEW.limits)
    assert need.unmet(no_ext) == ("GL_ARB_shader_storage_buffer_object (storage buffers in "
                                  "the step); this context does not offer it")
    no_block = Capabilities(430, NEW.extensions, {"GL_MAX_VERTEX_SHADER_STORAGE_BLOCKS": 0})
    assert need.unmet(no_block) == ("GL_MAX_VERTEX_SHADER_STORAGE_BLOCKS >= 1 (storage buffers "
                                    "in the step); this context has 0")
    assert GLNeed("nothing").unmet(OLD) is None
    with pytest.raises(ValueError, match="unknown limits"):
        GLNeed("x", limits=(("GL_MAX_NOTHING", 1),))


def test_capabilities_are_the_contexts(ctx) -> None:
    caps = Capabilities.of(ctx)
    assert caps.version == ctx.version_code
    assert caps.extensions == frozenset(ctx.extensions)
    assert set(caps.limits) == set(LIMIT_ENUMS)
    assert all(value >= 0 for value in caps.limits.values())
    assert ctx.error == "GL_NO_ERROR"          # an enum the driver lacks left no error


def test_the_particles_declare_what_they_need_and_the_others_nothing() -> None:
    """On a 4.1 context without storage blocks only the particles are refused, with the line
    their own guard gives too; on a 4.6 one nothing is."""
    assert unbuildable(BUILTIN, OLD) == {
        "particles": "OpenGL 4.3 (storage buffers in the step); this context has 4.1"}
    assert unbuildable(BUILTIN, NEW) == {}


def test_the_host_refuses_a_scene_with_every_pass_it_cannot_build_before_building_any(
        ctx) -> None:
    specs = BUILTIN + fixture_passes.SPECS + needy_passes.SPECS
    cfg = parse_scene(needy_passes.SCENE, Path("/x/needy.toml"), specs=specs)
    with recording() as stages, pytest.raises(UnbuildableError) as info:
        SceneHost(ctx, cfg)
    message = str(info.value)
    caps = Capabilities.of(ctx)
    assert info.value.missing == expected(caps)          # all three, in scene order
    assert "\n" not in message
    assert message.startswith(f"this context (OpenGL {caps.version_text} on "
                              f"{caps.renderer}) cannot build 3 of 5 passes: ")
    for name, line in expected(caps).items():
        assert f"{name} needs {line}" in message
    assert "test_box" not in message and "sky" not in message
    assert stages == []                                  # not one stage compiled


def test_info_lists_what_each_pass_needs(tmp_path: Path) -> None:
    result = run_cli("info", "--json", env=MODULES)
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    caps_version = report["gl_version"].split()[0]
    passes = report["passes"]
    assert [name for name, can in passes.items() if can != "yes"] == list(needy_passes.REFUSED)
    assert passes["needs_gl99"] == f"OpenGL 9.9 (the far future); this context has {caps_version}"
    assert passes["test_box"] == "yes"
    text = run_cli("info", env=MODULES)
    assert text.returncode == 0, text.stderr
    lines = text.stdout.splitlines()
    built = next(line for line in lines if line.startswith("passes "))
    assert "test_box" in built.split() and "needs_gl99" not in built.split()
    assert f"cannot      needs_extension: needs {needy_passes.REFUSED['needs_extension']}" in lines


@pytest.mark.gl41
def test_capture_of_a_scene_it_cannot_build_is_one_line_exit_2(tmp_path: Path) -> None:
    scene = tmp_path / "needy.toml"
    scene.write_text(needy_passes.SCENE)
    out = tmp_path / "frames"
    result = run_cli("capture", str(scene), "--frames", "1", "--out", str(out), env=MODULES)
    assert result.returncode == 2, result.stderr
    assert result.stderr.count("\n") == 1, result.stderr
    assert "cannot build 3 of 5 passes: needs_gl99 needs OpenGL 9.9" in result.stderr
    assert "needs_extension needs GL_NOISEFX_imaginary" in result.stderr
    assert "needs_limit needs GL_MAX_VERTEX_SHADER_STORAGE_BLOCKS" in result.stderr
    assert not out.exists()
