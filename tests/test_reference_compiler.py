"""Every stage noisefx compiles, through a second compiler: Khronos' ``glslangValidator``
(:mod:`tests.reference_compiler`), under the OpenGL rules of each stage's ``#version``.

Collected the way the driver gets them (:func:`noisefx.gl.shaders.recording`): every bundled
scene built and its first frame rendered, with its wireframe, sprite and fluid variants; every
registered noise function on every hash back-end, plain, far-origin and grid (the sampler's stages,
:func:`noisefx.noise.sampler.program_sources`); the demo panel's. Every stage file under
``glsl/`` must be among them. The exported GLSL (``noisefx glsl``, equal to
``noisefx.noise.glsl``) of every function on every back-end is compiled in a minimal vertex
shader calling it. The one allowance is glslang's own bug (``reference_compiler.ALLOWED``).

Skipped without ``glslangValidator`` (Debian: ``apt-get install glslang-tools``), unless
``NOISEFX_REQUIRE_GLSLANG`` is set (CI), when that fails.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path

import pytest

from noisefx import paths
from noisefx.gl.shaders import ShaderCache, Stage, preprocess, recording
from noisefx.noise import functions, glsl
from noisefx.noise.registry import registry
from noisefx.noise.sampler import program_sources
from noisefx.scene.host import SceneHost
from noisefx.scene.loader import bundled_scenes, load_scene
from noisefx.scene.overrides import apply_sets
from noisefx.study.reference_pass import REFERENCE_SHADER
from tests import reference_compiler as rc
from tests.bare_programs import vertex_source

PARTICLE_VARIANTS = (('particles.render="sprites"', 'particles.sprites="points"'),
                     ('particles.render="sprites"', 'particles.sprites="splat"'),
                     ('particles.render="voxels"',),
                     # the other fluid kernels: the Jacobi solver, vorticity confinement
                     ('particles.fluid.solver="jacobi"', "particles.fluid.vorticity=1.0"),
                     # both steppers whatever `auto` picks here (compute on llvmpipe)
                     ('particles.stepper="feedback"',), ('particles.stepper="compute"',))


@pytest.fixture(scope="module")
def glslang() -> Iterator[str]:
    exe = rc.executable()
    if exe is None:
        if os.environ.get(rc.ENV_REQUIRE):
            pytest.fail(f"{rc.ENV_REQUIRE} is set but glslangValidator is not installed "
                        "(apt-get install glslang-tools)")
        pytest.skip("glslangValidator is not installed (apt-get install glslang-tools)")
    yield exe


def scene_variants() -> Iterator[tuple[str, tuple[str, ...]]]:
    """Every bundled scene as it is, with the landscape's wireframe, and with each sprite path
    and the other fluid kernels of the particles (at a small size, a small pool); the sky at
    half render scale with the upscalers (easu_rcas draws easu and rcas)."""
    for name in bundled_scenes():
        passes = load_scene(name).passes
        variants: list[tuple[str, ...]] = [()]
        if "landscape" in passes:
            variants.append(("landscape.wireframe=true",))
        if "particles" in passes:
            variants += PARTICLE_VARIANTS
        if name == "sky":
            variants += [("render.scale=0.5", f'render.upscaler="{u}"')
                         for u in ("easu_rcas", "bilinear")]
        for sets in variants:
            extra = ("particles.count=1000",) if "particles" in passes else ()
            yield name, ("render.size=[32, 18]", *extra, *sets)


def scene_programs(ctx) -> list[tuple[Stage, ...]]:
    """What the bundled scenes and the demo panel hand the driver (scenes built and frame 0
    rendered: what a pass compiles when it first draws counts too), and the benchmarks'
    reference pass."""
    with recording() as programs:
        for name, sets in scene_variants():
            host = SceneHost(ctx, apply_sets(load_scene(name), list(sets)))
            try:
                host.frame(0)
            finally:
                host.release()
        ShaderCache(ctx).program(vertex="demo/imgui.vert", fragment="demo/imgui.frag").release()
        ShaderCache(ctx).program(vertex="common/fullscreen.vert",
                                 fragment=REFERENCE_SHADER).release()   # bench --json times it
    return programs


def noise_programs() -> list[tuple[Stage, ...]]:
    """The sampler's stages for every function x hash back-end x (plain, far origin) x (points,
    grid)."""
    out = []
    for fn in registry().values():
        for backend in fn.hashes:
            for origin in (False, True):
                for grid in (False, True):
                    vert, frag = program_sources(fn, backend, origin, grid)
                    out.append((Stage("vertex_shader", vert), Stage("fragment_shader", frag)))
    return out


def stage_files() -> set[str]:
    """Every stage file under glsl/ (relative), by extension."""
    root = paths.GLSL_ROOT
    return {p.relative_to(root).as_posix() for ext in rc.EXTENSIONS.values()
            for p in root.rglob(f"*.{ext}")}


def test_every_stage_noisefx_compiles_passes_the_reference_compiler(ctx, glslang: str,
                                                                     tmp_path: Path) -> None:
    scenes = scene_programs(ctx)
    noise = noise_programs()
    stages = {(s.kind, s.source): s for p in (*scenes, *noise) for s in p}
    assert {s.entry for s in stages.values()} == stage_files()       # every stage file
    assert {s.kind for s in stages.values()} == set(rc.EXTENSIONS)   # every kind of stage
    # the scenes' programs linked; the sampler's share one interface per vertex stage
    one_per_vertex = {p[0].source: p for p in noise}
    bad, allowed = rc.check(glslang, [*scenes, *noise], tmp_path,
                            linked=[*scenes, *one_per_vertex.values()])
    assert not bad, f"{len(bad)} findings:\n" + "\n".join(map(str, bad))
    counted = {s.source for p in scenes for s in p
               if s.kind == "tess_control_shader" and "#define LANDSCAPE_COUNTERS 1" in s.source}
    if rc.version(glslang)[:2] < rc.ALLOWED[0].fixed_in:
        # the bug shows exactly where it must: every TCS with the counters, nothing else
        assert {s.source for _, s in allowed} == counted and counted
        assert {a for a, _ in allowed} == {rc.ALLOWED[0]}
    else:
        assert allowed == []


def exported(name: str, backend: int, capsys: pytest.CaptureFixture[str]) -> str:
    """``noisefx glsl NAME --hash N`` (in-process), checked equal to ``noisefx.noise.glsl``."""
    from noisefx.cli.main import main

    capsys.readouterr()
    assert main(["glsl", name, "--hash", str(backend)]) == 0
    out = capsys.readouterr().out
    assert out.rstrip("\n") == glsl(name, hash=backend).rstrip("\n")
    return out


def test_the_exported_glsl_of_every_function_passes_the_reference_compiler(
        glslang: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    programs = []
    for info in functions():
        for backend in info.hashes:
            source = vertex_source(exported(info.name, backend, capsys), [info])
            pre = preprocess("export.vert", read={"export.vert": source}.__getitem__)
            programs.append((Stage("vertex_shader", pre),))
    assert len(programs) == sum(len(fn.hashes) for fn in registry().values())
    bad, allowed = rc.check(glslang, programs, tmp_path)
    assert not bad, f"{len(bad)} findings:\n" + "\n".join(map(str, bad))
    assert allowed == []


# -- the checker itself ------------------------------------------------------------------------

VERT = ("#version 410 core\nout vec3 v_x;\nvoid main()\n{\n    v_x = vec3(1.0);\n"
        "    gl_Position = vec4(0.0);\n}\n")


def stage(kind: str, name: str, text: str, files: dict[str, str] | None = None) -> Stage:
    tree = {name: text, **(files or {})}
    return Stage(kind, preprocess(name, {"K": 1}, read=tree.__getitem__))


def test_the_checker_reports_a_bad_stage_where_it_is_and_a_bad_interface(
        glslang: str, tmp_path: Path) -> None:
    lib = {"lib/f.glsl": "float f(vec3 v)\n{\n    return v;\n}\n"}    # vec3 -> float: error
    frag = stage("fragment_shader", "bad.frag",
                 '#version 410 core\n#include "lib/f.glsl"\nout vec4 c;\n'
                 "void main() { c = vec4(f(vec3(1.0))); }\n", lib)
    vert = stage("vertex_shader", "ok.vert", VERT)
    other = stage("fragment_shader", "other.frag",
                  "#version 410 core\nin vec2 v_x;\nout vec4 c;\nvoid main() "
                  "{ c = vec4(v_x, 0.0, 1.0); }\n")
    bad, allowed = rc.check(glslang, [(vert, frag), (vert, other)], tmp_path)
    compiled = [f for f in bad if not f.linking]
    assert compiled and compiled[0].where == "lib/f.glsl:3", bad
    assert compiled[0].stage == "fragment_shader bad.frag"
    linked = [f for f in bad if f.linking]
    assert len(linked) == 1 and "v_x" in linked[0].message, bad     # vec3 out, vec2 in
    assert allowed == []


def test_the_allowance_covers_only_its_stage_and_its_messages(glslang: str,
                                                               tmp_path: Path) -> None:
    """The landscape TCS's shape of the bug (a #version 410 atomicAdd through the extension)
    is allowed under that file's name only, and only with exactly its messages; an allowed
    stage is still checked as GLSL 4.30."""
    if rc.version(glslang)[:2] >= rc.ALLOWED[0].fixed_in:
        pytest.skip("this glslang has the fix: nothing to allow")
    body = ("#version 410 core\n#ifdef K\n#extension GL_ARB_shader_storage_buffer_object : "
            "require\n#endif\nlayout(vertices = 4) out;\nlayout(std430) buffer B { uint n; };\n"
            "void main()\n{\n#ifdef K\n    atomicAdd(n, 1u);\n#endif\n%s}\n")
    entry = rc.ALLOWED[0].entry
    ok = stage("tess_control_shader", entry, body % "")
    elsewhere = stage("tess_control_shader", "landscape/other.tesc", body % "")
    also_bad = stage("tess_control_shader", entry, body % "    float x = vec2(1.0);\n")
    bad, allowed = rc.check(glslang, [(ok,)], tmp_path)
    assert bad == [] and [s for _, s in allowed] == [ok]
    bad, allowed = rc.check(glslang, [(elsewhere,)], tmp_path)
    assert allowed == [] and "atomicAdd" in bad[0].message
    bad, allowed = rc.check(glslang, [(also_bad,)], tmp_path)       # error after the bug:
    assert [s for _, s in allowed] == [also_bad]                     # the first error stops
    assert len(bad) == 1 and bad[0].where == f"{entry}:12", bad      # it; the 4.30 pass not
