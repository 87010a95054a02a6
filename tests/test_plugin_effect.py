"""An effect from outside the package: a throw-away plugin written into a temporary folder,
built from the effect template (docs/adding-an-effect.md; tests/test_effect_template.py checks
it: settings with two keys, a pass drawing from its own GLSL folder, the float64 twin of its
fragment stage, and studies/ with one sweep, one benchmark and one extreme case) joins through
``NOISEFX_PASS_MODULES`` alone - the scene schema, the generated scene reference, the host,
``noisefx report`` (``all`` and ``extremes`` too) and ``noisefx bench`` - with no edit anywhere
in noisefx (docs/adding-an-effect.md, "Plugins").

In-process checks set the variable with monkeypatch (and check it is read each time, not
cached: the plugin is gone again without it); the commands that make their own GL context
run as subprocesses with the variable and PYTHONPATH in their environment.
"""

from __future__ import annotations

import csv
import json
import sys
import textwrap
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from noisefx.cli.main import main
from noisefx.scene.docs import reference_markdown
from noisefx.scene.loader import load_scene, parse_scene
from noisefx.scene.overrides import apply_sets
from noisefx.scene.registry import BUILTIN, ENV_MODULES, active_specs, plugin_specs
from noisefx.schema.kinds import SceneError
from tests.frames import hosted, read_hdr
from tests.scenes import expect_scene_error, read_png, run_cli

PKG = "nfx_plugin_tint"          # unique: never a real module
NAME = "nfx_tint"                # the pass and its scene section
SWEEP = "nfx-tint"
BENCH = "nfx-tint-frames"
COLOR = (0.25, 0.5, 0.75)        # the pass's default linear colour

FILES = {
    "__init__.py": '''
        """A plugin effect made by tests/test_plugin_effect.py: a flat full-screen colour."""
        from __future__ import annotations

        from pathlib import Path

        from noisefx.passes.spec import PassSpec, Phase

        from nfx_plugin_tint.nfx_tint import TintPass
        from nfx_plugin_tint.settings import TintSettings

        HERE = Path(__file__).parent

        SPECS = (PassSpec("nfx_tint", TintSettings, TintPass, Phase.BACKGROUND,
                          scene=str(HERE / "tint.toml"), glsl_root=HERE / "glsl",
                          studies="nfx_plugin_tint.studies",
                          extremes="nfx_plugin_tint.studies.extremes"),)
        ''',
    "settings.py": '''
        """The plugin's section, [nfx_tint]."""
        # ruff: noqa: RUF009
        from __future__ import annotations

        from dataclasses import dataclass

        from noisefx.schema.fields import setting
        from noisefx.schema.kinds import Float, Vec


        @dataclass(frozen=True)
        class TintSettings:
            """A flat linear colour over the whole screen (a plugin made by the tests)."""

            color: tuple[float, float, float] = setting(
                (0.25, 0.5, 0.75), Vec(3, Float(0.0, 1.0), label="RGB"),
                "linear colour of every pixel")
            gain: float = setting(1.0, Float(0.0, 4.0), "multiplier on color")
        ''',
    "nfx_tint.py": '''
        """The plugin's pass: one full-screen triangle of the settings' colour."""
        from __future__ import annotations

        import moderngl

        from noisefx.passes.api import BuildContext, FrameInputs, Pass, set_uniforms

        from nfx_plugin_tint.settings import TintSettings


        class TintPass(Pass):
            name = "nfx_tint"

            def __init__(self, build: BuildContext, settings: TintSettings) -> None:
                self.settings = settings
                self.program = build.program(vertex="nfx_tint/fill.vert",
                                             fragment="nfx_tint/fill.frag")
                self.vao = build.res.vertex_array("nfx_tint/fill", self.program)

            def render(self, frame: FrameInputs) -> None:
                s = self.settings
                set_uniforms(self.program, {"u_color": tuple(c * s.gain for c in s.color)})
                self.vao.render(moderngl.TRIANGLES, vertices=3)
        ''',
    "twin/__init__.py": '''
        """The plugin's float64 twins: fill.py, of glsl/nfx_tint/fill.frag."""
        ''',
    "twin/fill.py": '''
        """The float64 twin of glsl/nfx_tint/fill.frag: every pixel the colour times the gain."""
        from __future__ import annotations

        import numpy as np


        def color(rgb, gain: float) -> np.ndarray:
            """The linear colour of every pixel (3,), float64."""
            return np.asarray(rgb, dtype=np.float64) * gain
        ''',
    "studies/extremes.py": '''
        """The plugin's extreme case."""
        from __future__ import annotations

        from noisefx.schema.override import Override
        from noisefx.study.extreme import ExtremeCase, Measured

        from nfx_plugin_tint import HERE


        def _run(session) -> Measured:
            config = session.scene(str(HERE / "tint.toml"), [Override.at("nfx_tint.gain", 4.0)])
            with session.host(config) as host:
                host.frame(0)
                top = int(host.read_rgb().max())
            return Measured({"max": top}, f"brightest level {top}")


        EXTREMES = (ExtremeCase("gain 4", "clips to white, no higher", _run,
                                {"at most 255": lambda v: v["max"] <= 255}),)
        ''',
    "studies/__init__.py": '''
        """The plugin's studies: one sweep and one benchmark (its extreme case: extremes.py)."""
        from __future__ import annotations

        from dataclasses import dataclass

        from noisefx.study.harness import Bench, BenchResult, Case, Row, Sweep
        from noisefx.study.options import option, positive_int

        from nfx_plugin_tint import HERE


        def _cases(quick: bool) -> list[Case]:
            gains = (0.5, 2.0) if quick else (0.5, 1.0, 2.0)
            return [Case(f"gain {g}", {"nfx_tint.gain": g}) for g in gains]


        def _run(session, case: Case) -> Row:
            g = case.settings["nfx_tint.gain"]
            return Row(case.label, case.settings, 0.001 * g, 1.0 / g, {"pixels": 64})


        SWEEPS = (Sweep("nfx-tint", "nfx_tint: a made-up error against gain (plugin test)",
                        _cases, _run, columns=("pixels",), needs_gl=False),)


        @dataclass(frozen=True)
        class TintOptions:
            """The benchmark's options."""

            frames: int = option(2, "frames to render", type=positive_int)


        def _bench(session, args: TintOptions) -> BenchResult:
            config = session.scene(str(HERE / "tint.toml"))
            with session.host(config) as host:
                for i in range(args.frames):
                    host.frame(i)
                mean = float(host.read_rgb().mean())
            table = f"| frames | mean level |\\n|---|---|\\n| {args.frames} | {mean:.3f} |"
            return BenchResult(table, {"frames": args.frames, "mean_level": mean})


        BENCHES = (Bench("nfx-tint-frames", "render the tint plugin's scene (plugin test)",
                         "Renders the plugin's scene for --frames frames.", _bench,
                         TintOptions),)
        ''',
    "tint.toml": '''
        [render]
        size = [32, 18]
        [nfx_tint]
        gain = 1.0
        ''',
    "glsl/nfx_tint/fill.vert": '''
        #version 410 core
        // nfx_tint: a full-screen triangle from gl_VertexID (no vertex buffer).
        void main()
        {
            vec2 corner = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
            gl_Position = vec4(corner * 2.0 - 1.0, 0.0, 1.0);
        }
        ''',
    "glsl/nfx_tint/fill.frag": '''
        #version 410 core
        // nfx_tint: every pixel the uniform linear colour.
        uniform vec3 u_color;
        out vec4 frag_color;
        void main() { frag_color = vec4(u_color, 1.0); }
        ''',
}


@pytest.fixture(scope="module")
def plugin_root(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The folder holding the plugin package (put it on the path to import it)."""
    root = tmp_path_factory.mktemp("plugin")
    for rel, text in FILES.items():
        path = root / PKG / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(textwrap.dedent(text).lstrip())
    return root


@pytest.fixture
def plugin(plugin_root: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[Path]:
    """The plugin joined in this process (path and environment variable), its modules
    forgotten after the test."""
    monkeypatch.syspath_prepend(str(plugin_root))
    monkeypatch.setenv(ENV_MODULES, PKG)
    yield plugin_root / PKG
    for name in [m for m in sys.modules if m == PKG or m.startswith(PKG + ".")]:
        del sys.modules[name]


def plugin_env(root: Path) -> dict[str, str]:
    """What a CLI subprocess needs to find the plugin (run_cli adds the repository)."""
    return {"PYTHONPATH": str(root), ENV_MODULES: PKG}


def help_text(argv: list[str], capsys: pytest.CaptureFixture[str]) -> str:
    with pytest.raises(SystemExit) as info:
        main(argv)
    assert info.value.code == 0
    return capsys.readouterr().out


# ---------------------------------------------------------------------------------------------
# the scene schema and the reference


def test_plugin_section_joins_the_scene_schema(plugin: Path) -> None:
    spec = next(s for s in active_specs() if s.name == NAME)
    assert spec in plugin_specs(PKG)
    cfg = parse_scene(f"[{NAME}]\ngain = 2.5\n", Path("/x/plugin.toml"))
    assert cfg.passes[NAME].gain == 2.5 and cfg.passes[NAME].color == COLOR
    assert list(cfg.passes) == [NAME]
    err = expect_scene_error(lambda: parse_scene(f"[{NAME}]\nbogus = 1\n",
                                                 Path("/x/plugin.toml")), f"{NAME}.bogus")
    assert "allowed: " in str(err) and "gain" in str(err)
    expect_scene_error(lambda: parse_scene(f"[{NAME}]\ngain = 5.0\n", Path("/x/plugin.toml")),
                       f"{NAME}.gain")


def test_without_the_variable_the_section_is_unknown(plugin: Path,
                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    """The registry reads the variable each time: unset, the same (already imported) plugin
    is not part of the schema."""
    parse_scene(f"[{NAME}]\n", Path("/x/plugin.toml"))
    monkeypatch.delenv(ENV_MODULES)
    assert NAME not in [s.name for s in active_specs()]
    with pytest.raises(SceneError, match=NAME):
        parse_scene(f"[{NAME}]\n", Path("/x/plugin.toml"))


def test_plugin_keys_in_the_generated_reference(plugin: Path) -> None:
    """Given the plugin's specs, the reference documents its section: each key with its
    type, default, range and doc; the built-in reference (docs/scene-reference.md) never
    names it."""
    text = reference_markdown(BUILTIN + plugin_specs(PKG))
    section = text.split(f"### `[{NAME}]`", 1)[1].split("\n### ", 1)[0]
    assert "A flat linear colour over the whole screen" in section
    assert "Optional: when the table is present the pass is built (background phase)" in section
    assert ("| `color` | RGB (3 floats) | `[0.25, 0.5, 0.75]` | each 0..1 | linear colour of "
            "every pixel |") in section
    assert "| `gain` | float | `1.0` | 0..4 | multiplier on color |" in section
    assert NAME not in reference_markdown()


# ---------------------------------------------------------------------------------------------
# the pass, drawn from its own GLSL folder


def test_plugin_pass_draws_from_its_glsl_root(ctx, plugin: Path) -> None:
    """Every pixel of the HDR target is the colour times the gain (the plugin's twin of its
    fragment stage), rounded to float16 (the target's format: exact for these values), and
    the program is the plugin's own files."""
    from nfx_plugin_tint.twin import fill

    cfg = apply_sets(load_scene(str(plugin / "tint.toml")), [f"{NAME}.gain=2.0"])
    with hosted(ctx, cfg) as host:
        host.frame(0)
        hdr = read_hdr(host)
        built = [b for b in host.built() if b.owner == NAME]
    expected = np.float16(fill.color(COLOR, 2.0)).astype(np.float64)
    assert hdr.shape == (18, 32, 3) and (hdr == expected).all()
    assert [b.name for b in built if b.kind == "program"] == ["nfx_tint/fill.vert+"
                                                              "nfx_tint/fill.frag"]


def test_capture_renders_the_plugin_scene(ctx, plugin: Path, tmp_path: Path) -> None:
    """``noisefx capture`` of the plugin's scene in a subprocess writes the frame the host
    renders here, bit for bit (the same renderer)."""
    cfg = load_scene(str(plugin / "tint.toml"))
    with hosted(ctx, cfg) as host:
        host.frame(0)
        here = host.read_rgb()
    result = run_cli("capture", str(plugin / "tint.toml"), "--frame", "0", "--out",
                     str(tmp_path), env=plugin_env(plugin.parent))
    assert result.returncode == 0, result.stderr
    assert np.array_equal(read_png(tmp_path / "frame_00000.png"), here)


# ---------------------------------------------------------------------------------------------
# noisefx report and noisefx bench


def test_report_lists_and_runs_the_plugin_sweep(plugin: Path, tmp_path: Path,
                                                monkeypatch: pytest.MonkeyPatch,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["report", "--list"]) == 0
    listed = dict(line.split(None, 1) for line in capsys.readouterr().out.splitlines())
    assert listed[SWEEP] == "nfx_tint: a made-up error against gain (plugin test)"
    assert main(["report", SWEEP, "--out", str(tmp_path)]) == 0
    capsys.readouterr()
    with (tmp_path / f"{SWEEP}.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert [r["case"] for r in rows] == ["gain 0.5", "gain 1.0", "gain 2.0"]
    assert [float(r["error"]) for r in rows] == [2.0, 1.0, 0.5]
    assert [float(r["seconds"]) for r in rows] == [0.0005, 0.001, 0.002]
    assert [r["pixels"] for r in rows] == ["64"] * 3
    assert (tmp_path / f"{SWEEP}.md").read_text().count("| gain ") == 3
    monkeypatch.delenv(ENV_MODULES)           # the list is built from the registry each time
    assert main(["report", "--list"]) == 0
    assert SWEEP not in capsys.readouterr().out


def test_report_all_and_extremes_take_the_plugin_s_sweep_and_case(
        ctx, plugin: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """``report all`` runs every registered sweep, the plugin's among them, and the plugin's
    extreme case joins ``report extremes`` (run here on its own: the real ones take long)."""
    from noisefx.analysis import extremes as extreme_cases
    from noisefx.analysis import report_all
    from noisefx.analysis.studies import extremes

    assert SWEEP in report_all.registered_sweeps()
    (case,) = extremes()[NAME]
    assert list(extremes())[:-1] == [s.name for s in BUILTIN]     # after the built-in ones
    found = extreme_cases.run_extremes(ctx, "test", table={NAME: (case,)})
    assert [(r.effect, r.case.name, r.holds) for r in found.rows] == [(NAME, "gain 4", True)]
    monkeypatch.delenv(ENV_MODULES)
    assert NAME not in extremes()


def test_bench_help_names_the_plugin_benchmark(plugin: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    text = help_text(["bench", "--help"], capsys)
    assert BENCH in text
    own = help_text(["bench", BENCH, "--help"], capsys)
    assert "Renders the plugin's scene for --frames frames." in own
    assert "--frames" in own and "--json" in own and "--backend" in own


def test_bench_runs_the_plugin_benchmark_with_json(ctx, plugin: Path) -> None:
    """``noisefx bench NAME`` prints the table; ``--json`` one object with the command as
    given, the date, the renderer and the benchmark's data (its mean level is the frame the
    host renders here)."""
    cfg = load_scene(str(plugin / "tint.toml"))
    with hosted(ctx, cfg) as host:
        for i in range(3):
            host.frame(i)
        mean = float(host.read_rgb().mean())
    env = plugin_env(plugin.parent)
    table = run_cli("bench", BENCH, "--frames", "3", env=env)
    assert table.returncode == 0, table.stderr
    assert f"| 3 | {mean:.3f} |" in table.stdout
    result = run_cli("bench", BENCH, "--frames", "3", "--json", env=env)
    assert result.returncode == 0, result.stderr
    doc = json.loads(result.stdout)
    assert doc["bench"] == BENCH
    assert doc["command"] == f"noisefx bench {BENCH} --frames 3 --json"
    time.strptime(doc["date"], "%Y-%m-%dT%H:%M:%S%z")           # a local ISO date
    assert doc["renderer"] and doc["backend"]
    assert doc["frames"] == 3 and doc["mean_level"] == mean
    assert doc["table"] in table.stdout
