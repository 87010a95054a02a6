"""Regenerate the generated documentation: whole pages and blocks inside hand-written pages.

Usage: .venv/bin/python tools/update_docs.py           write every generated page and block
       .venv/bin/python tools/update_docs.py --check   exit 1 listing the stale files

Generated pages, each opening with a one-line comment that says so: ``docs/api.md`` (from the
public docstrings, :mod:`tools.api_docs`), ``docs/cli.md`` (from the argument parser),
``docs/scene-reference.md`` (from the scene schema) and ``docs/benchmarks.md`` (from the saved
``noisefx bench ... --json`` results in ``docs/bench``). Generated blocks sit between
``<!-- generated NAME: tools/update_docs.py -->`` and ``<!-- end generated NAME -->`` in the
pages :func:`blocks` names: the effects table of the README, the noise function table, the
paper's figures beside ours, and the tables filled from the saved sweep reports
(``docs/report/NAME.csv``) and the saved extreme cases (``docs/report/extremes.csv``).
``tests/test_docs.py`` fails when any of them is stale.

noisefx is imported from the installed package, and only by the generators that need it.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import re
import sys
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from functools import partial
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:       # run as a script: tools.api_docs is imported as a package
    sys.path.insert(0, str(ROOT))
DOCS = ROOT / "docs"
BENCH_DIR = DOCS / "bench"
REPORT_DIR = DOCS / "report"
HELP_COLUMNS = 100          # terminal width argparse formats the help for (deterministic)
COMMAND = "tools/update_docs.py"
BENCH_KEYS = ("bench", "command", "date", "renderer", "backend", "gl_version", "cpu_count",
              "table")


def generated_comment(source: str) -> str:
    """The first line of a generated page: what made it and how to remake it."""
    return (f"<!-- Generated from {source} by `.venv/bin/python {COMMAND}`; "
            "do not edit by hand. -->")


def relative_link(target: Path, page: Path) -> str:
    """``target`` as a link relative to the folder of ``page`` (both absolute paths)."""
    return Path(os.path.relpath(target, page.parent)).as_posix()


def cell(text: object) -> str:
    """``text`` made safe for one Markdown table cell (pipes escaped, no line breaks)."""
    return " ".join(str(text).split()).replace("|", "\\|")


# --- docs/cli.md ------------------------------------------------------------------------------

CLI_INTRO = """\
`noisefx` (or `python -m noisefx`, or `tools/run ARGS...`). Every command has `--help`; this
page is that help. Bad input prints one line on stderr and exits with status 2; nothing is
written. Ctrl-C exits 130 and SIGTERM (what `timeout` and schedulers send) 143, both leaving
only complete files behind.

SCENE is a path to a `.toml` file or the name of a bundled scene in `assets/scenes/`.
`--set section.key=value` (repeatable) overrides any scene key with the scene file's checks and
messages (`--set sky.sun_size=2`, `--set render.size=[320,180]`, `--set
fire.variant=flow_turbulence3`: the value is read as TOML, else as a string); `--size`, `--seed`
and `--fps` are short for `--set render.…`. Capture is deterministic: frame `i` is rendered at `t =
i / fps` on a fixed clock, never the wall clock, with simulations stepped exactly `i` times, so the
same frame is pixel-identical on every run, whatever was rendered before it. The keys are in the
[scene-file reference](scene-reference.md).

Backends: `--backend auto` (the default) tries EGL, then OSMesa, and says which it used; the
environment variable `NOISEFX_BACKEND` sets the default. On machines with several EGL devices
glcontext's `GLCONTEXT_DEVICE_INDEX` picks one (check the renderer in `noisefx info`).
`NOISEFX_OSMESA_LIBRARY` names a non-standard libOSMesa. OpenGL 4.0 core is required
(tessellation); the window asks for 4.1 core. `NOISEFX_PASS_MODULES` adds passes from outside
the package ([adding an effect](adding-an-effect.md#plugins)).
"""


@contextmanager
def fixed_terminal_width(columns: int = HELP_COLUMNS) -> Iterator[None]:
    """argparse wraps help to the terminal (``shutil.get_terminal_size`` reads ``COLUMNS``):
    fix the width while inside, restore the environment after."""
    saved = {key: os.environ.get(key) for key in ("COLUMNS", "LINES")}
    os.environ["COLUMNS"], os.environ["LINES"] = str(columns), "50"
    try:
        yield
    finally:
        for key, value in saved.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value


def subcommands(parser: argparse.ArgumentParser) -> Iterator[tuple[argparse.ArgumentParser, str]]:
    """Every sub-parser below ``parser`` with its one-line help, depth first in the order they
    were added (``bench`` and then each ``bench WHAT``)."""
    for action in parser._actions:
        if not isinstance(action, argparse._SubParsersAction):
            continue
        helps = {a.dest: a.help or "" for a in action._choices_actions}
        for name, child in action.choices.items():
            yield child, helps.get(name, "")
            yield from subcommands(child)


def slug(heading: str) -> str:
    """GitHub's anchor for a Markdown heading (lower case, punctuation dropped, spaces to -)."""
    text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", heading.strip().lower())
    return re.sub(r"[^\w\- ]", "", text).replace(" ", "-")


def command_section(parser: argparse.ArgumentParser) -> str:
    """One command's heading and its ``--help`` text in a code block."""
    return f"## {parser.prog}\n\n```text\n{parser.format_help().rstrip()}\n```\n"


def cli_markdown() -> str:
    """docs/cli.md: the intro, a table of every command, then each command's help."""
    from noisefx.cli.main import build_parser

    with fixed_terminal_width():
        parser = build_parser()
        commands = list(subcommands(parser))
        sections = [command_section(parser)] + [command_section(p) for p, _ in commands]
    rows = [f"| [`{p.prog}`](#{slug(p.prog)}) | {cell(text)} |" for p, text in commands]
    return "\n".join([
        generated_comment("`noisefx.cli.main.build_parser()`"), "", "# Command line", "",
        CLI_INTRO, "| command | what it does |", "|---|---|", *rows, "", *sections])


# --- docs/scene-reference.md ------------------------------------------------------------------

def reference_source() -> tuple[str, Callable[[], str]]:
    """The scene schema's Markdown generator and its dotted name, wherever it lives now."""
    try:
        from noisefx.scene.docs import reference_markdown
        return "noisefx.scene.docs.reference_markdown()", reference_markdown
    except ImportError:
        from noisefx.scene.docs import reference_markdown
        return "noisefx.scene.config.reference_markdown()", reference_markdown


def scene_reference_markdown() -> str:
    """docs/scene-reference.md: every section and key of a scene file, from the schema."""
    source, reference_markdown = reference_source()
    return "\n".join([
        generated_comment(f"`{source}`"), "", "# Scene files", "",
        reference_markdown().strip(), "",
        "The noise functions a `noise` sub-table may name are listed in the "
        "[noise library](noise.md#functions).", ""])


# --- docs/benchmarks.md -----------------------------------------------------------------------

BENCH_INTRO = """\
Saved results of `noisefx bench WHAT --json`, one file per run in `docs/bench/`. Every timing
is wall clock around `ctx.finish()` (GPU timer queries do not measure execution on llvmpipe),
median of several runs after a warm-up; a peer is measured in the same run on the same points,
so compare ratios within one run. A saved run also records the load average
before and after it and the ms of the reference pass (a fixed full-screen ALU-bound shader,
`noisefx.study.reference_pass`, timed after the bench in the same process): a figure's ratio to
it is what another machine or a busier run should reproduce. Tests never assert on time.

On a machine with a GPU, `tools/gpu-bench [OUT]` runs `info`, `bench noise`, `bench scenes`
(every bundled scene at 1280x720 and at 1920x1080), `bench particles --count 1000000` (against
the numpy twin), `bench particles --count 4000000 --scaling` (the step at 0.5, 1, 2 and 4
million) and `report all --quick` headless through EGL into one folder, within 8 minutes (JSON
per command, the quick report, `summary.md` with the renderer, each command's exit status and
time, the frame ms of every scene, the noise samples/s, the particles' step and the passes the
context builds), installing nothing from the network (a wheel folder made with
`tools/gpu-bench --wheels DIR` can be carried). CI runs it as `--dry-run` on llvmpipe (the same
files at small sizes) and checks the folder, so a real run only changes the numbers
([testing](testing.md#what-runs-where)). Its results join this page as a GPU column once they
are saved here; no GPU has been lent to this project so far, so every figure below is
llvmpipe's."""


def load_bench(path: Path) -> dict:
    """One saved benchmark (a JSON object with at least :data:`BENCH_KEYS`); ValueError naming
    the file otherwise."""
    try:
        data = json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path}: not JSON ({exc})") from None
    if not isinstance(data, dict):
        raise ValueError(f"{path}: expected one JSON object, got {type(data).__name__}")
    missing = [key for key in BENCH_KEYS if key not in data]
    if missing:
        raise ValueError(f"{path}: missing keys {', '.join(missing)}")
    return data


def bench_section(path: Path, data: dict) -> str:
    """A saved benchmark as a heading, its command, where and when it ran, and its table."""
    return "\n".join([
        f"## {data['bench']}: `{path.name}`", "", "```sh", str(data["command"]), "```", "",
        f"Renderer: {data['renderer']} ({data['backend']}, {data['gl_version']}); "
        f"{data['cpu_count']} CPUs; {data['date']}. {machine_note(data)}", "",
        str(data["table"]).strip(), ""])


def machine_note(data: dict) -> str:
    """What a saved run says about its machine: the load average before and after and the
    reference pass's ms (``bench --json`` records them; older files do not)."""
    if "reference_ms" not in data:
        return "Saved before runs recorded the load and the reference pass."
    size = "x".join(str(v) for v in data.get("reference_size", ()))
    load = ", ".join(f"{key[5:]} {' / '.join(f'{v:.2f}' for v in data.get(key) or [])}"
                     for key in ("load_before", "load_after"))
    return (f"Load average (1 / 5 / 15 min) {load}; the reference pass "
            f"(`noisefx.study.reference_pass`, {size}) {data['reference_ms']:.1f} ms.")


def benchmarks_markdown(folder: Path = BENCH_DIR) -> str:
    """docs/benchmarks.md: each ``folder/*.json`` (sorted by name), or a line saying none."""
    files = sorted(folder.glob("*.json")) if folder.is_dir() else []
    body = [bench_section(p, load_bench(p)) for p in files] or [
        "No benchmark results are saved yet: `docs/bench/` holds none. Save one with "
        "`noisefx bench WHAT ... --json > docs/bench/NAME.json`, then run "
        f"`.venv/bin/python {COMMAND}`.", ""]
    return "\n".join([generated_comment("`docs/bench/*.json`"), "", "# Benchmarks", "",
                      BENCH_INTRO, "", *body])


# --- generated blocks -------------------------------------------------------------------------

HEADLINE_SCENES = ("showcase", "showcase_far", "particles", "fire_campfire", "landscape")


def frame_times(page: Path, path: Path = BENCH_DIR / "scenes.json") -> str:
    """The README's headline frame times: a few scenes of the saved ``bench scenes`` run, with
    its command, renderer and size."""
    data = load_bench(path)
    rows = {r["scene"]: r for r in data["scenes"]}
    missing = [s for s in HEADLINE_SCENES if s not in rows]
    if missing:
        raise ValueError(f"{path}: no {', '.join(missing)} (rerun its command with them)")
    ref = data.get("reference_ms")
    lines = ["| scene | size | frame ms | fps | x reference |", "|---|---|---|---|---|"]
    for name in HEADLINE_SCENES:
        r = rows[name]
        ratio = f"{r['frame_ms'] / ref:.1f}" if ref else "-"
        lines.append(f"| {name} | {r['size'][0]}x{r['size'][1]} | {r['frame_ms']:.1f} | "
                     f"{r['fps']:.1f} | {ratio} |")
    link = relative_link(DOCS / "benchmarks.md", page)
    return "\n".join([
        *lines, "",
        f"{data['renderer']}, {data['cpu_count']} CPUs, {data['date'][:10]}: "
        f"`{data['command']}` (every scene and pass: [benchmarks]({link}#scenes-scenesjson)). "
        + (f"x reference: the frame's ms over the same run's reference pass ({ref:.1f} ms), "
           "comparable across machines and loads." if ref else
           "This run predates the reference pass: no ratio."),
    ])

# the paper's headline figures (GeForce 8800 GT) and the saved runs they are set beside
PAPER_FIGURES = (
    ("3, landscape", "about 100 fps", ("landscape",)),
    ("4, fire", "20 to 40 fps", ("fire_match", "fire_candle", "fire_campfire", "fire_house",
                                 "fire_occluder")),
    ("5, particles", "about 200,000 particles at 30 fps", ("particles",)),
)


def paper_figures(page: Path, path: Path = BENCH_DIR / "scenes.json",
                  steps: Path = BENCH_DIR / "particles.json") -> str:
    """docs/paper.md's table: each headline figure of the paper beside the saved ``bench
    scenes`` frame rates of the scenes that show it (and the saved particle step)."""
    data, step = load_bench(path), load_bench(steps)
    rows = {r["scene"]: r for r in data["scenes"]}
    lines = ["| paper section | paper (GeForce 8800 GT) | noisefx scene | size | frame ms | fps |",
             "|---|---|---|---|---|---|"]
    for section, theirs, scenes in PAPER_FIGURES:
        for k, name in enumerate(scenes):
            r = rows[name]
            lead = f"| {section} | {theirs} " if k == 0 else "| | "
            lines.append(f"{lead}| {name} | {r['size'][0]}x{r['size'][1]} | "
                         f"{r['frame_ms']:.1f} | {r['fps']:.1f} |")
    scene_row = step["rows"][0]
    return "\n".join([
        *lines, "",
        f"{data['renderer']}, {data['cpu_count']} CPUs, {data['date'][:10]}: `{data['command']}`"
        f". The particle step alone ({scene_row['name']}, {scene_row['count']:,} particles): "
        f"{scene_row['gpu_ms']:.1f} ms ({1000 / scene_row['gpu_ms']:.1f} steps/s), "
        f"{step['date'][:10]}: `{step['command']}` "
        f"([benchmarks]({relative_link(DOCS / 'benchmarks.md', page)})).",
    ])


def noise_table() -> str:
    """Markdown table of the noise registry (name, input, output, parameters, doc)."""
    from noisefx.noise.registry import REGISTRY

    outputs = {1: "float", 3: "vec3", 4: "vec4"}
    lines = ["| name | input | output | parameters | what |", "|---|---|---|---|---|"]
    for name, fn in REGISTRY.items():
        params = ", ".join(sorted(fn.params)) or "-"
        lines.append(f"| `{name}` | vec{fn.dim} | {outputs.get(fn.out, fn.out)} | {params} | "
                     f"{cell(fn.doc)} |")
    return "\n".join(lines)


def file_listing(path: Path, language: str = "python") -> str:
    """The whole of ``path`` as a fenced code block (docs show an example as it is tested)."""
    return f"```{language}\n{path.read_text(encoding='utf-8').rstrip()}\n```"


def summary(doc: str | None) -> str:
    """The first clause of a docstring (up to the first ':' or sentence end), in Markdown."""
    text = " ".join((doc or "").split()).replace("``", "`")
    return re.split(r"[:.](?:\s|$)", text, maxsplit=1)[0]


def effects_table(page: Path) -> str:
    """One row per built-in effect: its docs page, what it is, its phase and its scene."""
    from noisefx.scene.registry import BUILTIN

    lines = ["| effect | what | phase | try it |", "|---|---|---|---|"]
    for spec in BUILTIN:
        link = relative_link(DOCS / "effects" / f"{spec.name}.md", page)
        lines.append(f"| [{spec.name}]({link}) | {cell(summary(spec.settings.__doc__))} | "
                     f"{spec.phase.name.lower()} | `noisefx demo {spec.scene_name}` |")
    return "\n".join(lines)


@dataclass(frozen=True)
class Column:
    """A column of a report view: its header, the CSV column and a scale (e.g. s -> ms)."""

    header: str
    key: str
    scale: float = 1.0


@dataclass(frozen=True)
class ReportView:
    """Which rows (by ``kind``) and columns of a saved sweep report a page shows."""

    report: str
    kinds: tuple[str, ...]
    columns: tuple[Column, ...]


def number(text: str, scale: float = 1.0) -> str:
    """A CSV value for a table: integers as they are, other numbers to 3 significant
    digits, empty as '-', anything else unchanged."""
    if text == "":
        return "-"
    try:
        value = float(text)
    except ValueError:
        return cell(text)
    value *= scale
    if value.is_integer() and abs(value) < 1e9:
        return str(int(value))
    return f"{value:.3g}"


def report_rows(name: str) -> list[dict[str, str]]:
    """The rows of the saved report ``docs/report/NAME.csv``."""
    with (REPORT_DIR / f"{name}.csv").open(newline="") as f:
        return list(csv.DictReader(f))


DATE = r"\d{4}-\d\d-\d\d[ T]\d\d:\d\d"


def report_command(name: str, date: str | None) -> str:
    """The command that wrote ``docs/report/NAME.*``: the ``noisefx report all`` of the saved
    ``docs/report/report.md`` when ``date`` (the file's, from its header) lies within that run,
    else ``noisefx report NAME --out docs/report``."""
    page = REPORT_DIR / "report.md"
    if date and page.is_file():
        text = page.read_text()
        command = re.search(r"^\| command \| `([^`]*)` \|", text, re.M)
        dates = re.search(rf"^\| date \| ({DATE}) to ({DATE})", text, re.M)
        if command and dates and dates.group(1) <= date <= dates.group(2):
            return command.group(1)
    return f"noisefx report {name} --out docs/report"


def report_origin(name: str, page: Path) -> str:
    """Where a report's figures come from: its files, the command, renderer and date (read
    from the first line of ``docs/report/NAME.md``)."""
    header = (REPORT_DIR / f"{name}.md").read_text().split("\n", 1)[0]
    found = re.search(rf"Renderer: (.*?); ({DATE})", header)
    where = f", {found.group(1)}, {found.group(2)}" if found else ""
    command = report_command(name, found.group(2) if found else None)
    md, csv_file = (relative_link(REPORT_DIR / f"{name}.{ext}", page) for ext in ("md", "csv"))
    return (f"From [`docs/report/{name}.csv`]({csv_file}) (`{command}`{where}; every row and "
            f"column: [{name}.md]({md})).")


def extremes_table(page: Path) -> str:
    """The saved extreme cases (``docs/report/extremes.csv``): case, expected, measured, holds."""
    lines = ["| effect | case | expected | measured | holds |", "|---|---|---|---|---|"]
    for row in report_rows("extremes"):
        holds = {"1": "yes", "0": f"**no**: {row['failed']}", "": "not run"}[row["holds"]]
        lines.append(f"| {row['effect']} | {cell(row['case'])} | {cell(row['expected'])} | "
                     f"{cell(row['measured'])} | {cell(holds)} |")
    return "\n".join([*lines, "", report_origin("extremes", page)])


def report_table(view: ReportView, page: Path) -> str:
    """The rows of ``view.kinds`` of a saved report, in ``view.columns``."""
    lines = ["| " + " | ".join(c.header for c in view.columns) + " |",
             "|" + "---|" * len(view.columns)]
    for row in report_rows(view.report):
        if row["kind"] in view.kinds:
            values = (number(row[c.key], c.scale) for c in view.columns)
            lines.append("| " + " | ".join(values) + " |")
    return "\n".join([*lines, "", report_origin(view.report, page)])


def report_goals(name: str, page: Path) -> str:
    """The goal rows of a saved report: what each goal asks, what was measured, met or not."""
    lines = ["| goal | measured | met |", "|---|---|---|"]
    for row in report_rows(name):
        if row["kind"] == "goal" or row["kind"].endswith("-goal"):
            lines.append(f"| {cell(row['case'])} | {cell(row['goal'])} | {cell(row['met'])} |")
    return "\n".join([*lines, "", report_origin(name, page)])


VIEWS = {
    "landscape-lod": ReportView("landscape", ("reference", "lod"), (
        Column("case", "case"), Column("ms", "seconds", 1e3), Column("frame ms", "frame_ms"),
        Column("primitives", "primitives"), Column("p95 px", "p95_px"),
        Column("max px", "max_px"), Column("cheapest uniform as good", "vs_uniform"),
        Column("primitives ×", "prim_ratio"), Column("time ×", "time_ratio"))),
    "landscape-far": ReportView("landscape", ("far-reference", "far"), (
        Column("case", "case"), Column("ms", "seconds", 1e3), Column("frame ms", "frame_ms"),
        Column("patches", "patches"), Column("primitives", "primitives"),
        Column("p95 px", "p95_px"), Column("max px", "max_px"))),
    "fire-steps": ReportView("fire", ("reference", "steps"), (
        Column("case", "case"), Column("ms", "ms"), Column("RMSE % of peak", "rmse_pct"),
        Column("PSNR dB", "psnr_db"), Column("mean / reference", "mean_vs_ref"),
        Column("pixels", "pixels"))),
    "fire-occluder": ReportView("fire", ("occluder",), (
        Column("case", "case"), Column("ms", "ms"), Column("RMSE % of peak", "rmse_pct"),
        Column("fixed / adaptive", "factor"))),
    "particles-fluid": ReportView("particles", ("fluid",), (
        Column("case", "case"), Column("max \\|div u\\| 1/s", "max_div"),
        Column("mean \\|div u\\| 1/s", "mean_div"), Column("ms", "ms"))),
}


def normals_table(page: Path) -> str:
    """The saved ``report landscape_normals``: each view's rows against ``off`` (ms beside it,
    the speedup, the normal angle's p95 and max, the shaded RMSE, on the view's front)."""
    lines = ["| view | case | ms | off ms | speedup | p95 ° | max ° | RMSE | front |",
             "|---|---|---|---|---|---|---|---|---|"]
    for row in report_rows("landscape_normals"):
        case = row["case"].split(": ", 1)[-1]
        values = [number(row[k]) for k in ("ms", "off_ms")]
        values += [f"{float(row['speedup']):.2f}"]
        values += [number(row[k]) for k in ("error", "max_deg", "rmse")]
        front = "yes" if row["pareto"] == "1" else ""
        lines.append(f"| {row['scene']} | {cell(case)} | " + " | ".join(values)
                     + f" | {front} |")
    return "\n".join([*lines, "", report_origin("landscape_normals", page)])


def sprites_table(page: Path, folder: Path = BENCH_DIR) -> str:
    """The particles page's points-against-splat table: the particles pass's median ms per
    scene in the saved ``sprites_points.json`` and ``sprites_splat.json`` runs."""
    runs = {name: load_bench(folder / f"sprites_{name}.json") for name in ("points", "splat")}
    passes = {name: {s["scene"]: s["passes"].get("particles") for s in d["scenes"]}
              for name, d in runs.items()}
    frames = {name: {s["scene"]: s["frame_ms"] for s in d["scenes"]}
              for name, d in runs.items()}
    lines = ["| scene | points: sprites ms | splat: sprites ms | points: frame ms | "
             "splat: frame ms |", "|---|---|---|---|---|"]
    for scene in passes["points"]:
        cells = [passes["points"][scene], passes["splat"].get(scene),
                 frames["points"][scene], frames["splat"].get(scene)]
        lines.append(f"| {scene} | " + " | ".join("-" if c is None else f"{c:.1f}"
                                                   for c in cells) + " |")
    link = relative_link(DOCS / "benchmarks.md", page)
    d = runs["points"]
    return "\n".join([*lines, "", f"{d['renderer']}, {d['cpu_count']} CPUs, "
                      f"{d['date'][:16]}: `{d['command']}`, then the same with `\"splat\"` "
                      f"([benchmarks]({link}#scenes-sprites_pointsjson))."])


def scaling_lines(page: Path, path: Path = BENCH_DIR / "particles_scaling.json") -> str:
    """The saved ``bench particles --count N --scaling`` run: its rows, the fitted lines, its
    command and renderer."""
    d = load_bench(path)
    link = relative_link(DOCS / "benchmarks.md", page)
    body = str(d["table"]).split("\n\n", 1)[-1].strip()      # less the renderer line
    return "\n".join([body, "", f"{d['renderer']}, {d['cpu_count']} CPUs, {d['date'][:16]}: "
                      f"`{d['command']}` ([benchmarks]({link}#particles-particles_scalingjson))."])


def demo_fps_table(page: Path, path: Path = BENCH_DIR / "demo.json") -> str:
    """The saved window frame rates (``tools/demo_fps.py --json``): its table, renderer and
    command."""
    d = load_bench(path)
    link = relative_link(DOCS / "benchmarks.md", page)
    return "\n".join([str(d["table"]).strip(), "",
                      f"{d['renderer']} ({d['backend']}), {d['cpu_count']} CPUs, "
                      f"{d['date'][:16]}: `{d['command']}` ([benchmarks]({link}#demo-demojson))."])


def _chosen(data: dict) -> str:
    """A tune run's choice, effect by effect (knob = value)."""
    parts = []
    for name, c in data["chosen"].items():
        values = ", ".join(f"`{k}` {v:g}" if isinstance(v, float) else f"`{k}` {v}"
                           for k, v in sorted(c["point"].items()))
        parts.append(f"{name}: {values}")
    return "; ".join(parts)


def tune_table(page: Path, folder: Path = BENCH_DIR) -> str:
    """docs/tune.md's measured runs: every saved ``noisefx tune ... --verify --json``
    (``docs/bench/tune_*.json``): the choice, expected and measured ms, their ratio and the
    cheapest choice its tables allow."""
    lines = ["| command | chosen | expected ms | measured ms | measured / expected | "
             "cheapest choice ms | the scene as written ms |", "|---|---|---|---|---|---|---|"]
    runs = [load_bench(p) for p in sorted(folder.glob("tune_*.json"))]
    if not runs:
        raise ValueError(f"{folder}: no tune_*.json (save `noisefx tune ... --verify --json`)")
    for d in runs:
        measured = "-" if d["measured_ms"] is None else f"{d['measured_ms']:.1f}"
        ratio = "-" if d["ratio"] is None else f"{d['ratio']:.2f}"
        lines.append(f"| `{d['command']}` | {_chosen(d)} | {d['expected_ms']:.1f} | {measured} "
                     f"| {ratio} | {d['cheapest_ms']:.1f} | {d['scene_ms']:.1f} |")
    first = runs[0]
    link = relative_link(DOCS / "benchmarks.md", page)
    return "\n".join([*lines, "", f"{first['renderer']}, {first['cpu_count']} CPUs, "
                      f"{first['size'][0]}x{first['size'][1]}, "
                      f"{', '.join(sorted({d['date'][:16] for d in runs}))}; each run's "
                      f"tables and choice: [benchmarks]({link})."])


def blocks() -> dict[Path, dict[str, Callable[[], str]]]:
    """Every hand-written page with generated blocks: block name -> its generator."""
    effects = DOCS / "effects"
    page_blocks: dict[Path, dict[str, Callable[[], str]]] = {
        ROOT / "README.md": {"effects": partial(effects_table, ROOT / "README.md"),
                             "frame-times": partial(frame_times, ROOT / "README.md")},
        DOCS / "noise.md": {"noise-functions": noise_table,
                            "noise-example": partial(file_listing,
                                                     ROOT / "examples/noise_in_your_shader.py")},
        DOCS / "paper.md": {"paper-figures": partial(paper_figures, DOCS / "paper.md")},
        DOCS / "testing.md": {"extremes": partial(extremes_table, DOCS / "testing.md")},
        DOCS / "tune.md": {"tune-measured": partial(tune_table, DOCS / "tune.md")},
    }
    for report in ("landscape", "fire", "particles"):
        page = effects / f"{report}.md"
        found = {f"{report}-goals": partial(report_goals, report, page)}
        found.update({name: partial(report_table, view, page) for name, view in VIEWS.items()
                      if view.report == report})
        page_blocks[page] = found
    page_blocks[effects / "landscape.md"]["landscape-normals"] = partial(
        normals_table, effects / "landscape.md")
    page_blocks[effects / "particles.md"].update({
        "particles-sprites": partial(sprites_table, effects / "particles.md"),
        "demo-fps": partial(demo_fps_table, effects / "particles.md"),
        "particles-scaling": partial(scaling_lines, effects / "particles.md")})
    return page_blocks


def markers(name: str) -> tuple[str, str]:
    """The comments that open and close generated block ``name``."""
    return f"<!-- generated {name}: {COMMAND} -->", f"<!-- end generated {name} -->"


def block_text(text: str, name: str) -> str:
    """What stands between block ``name``'s markers in ``text``; ValueError without them."""
    start, end = markers(name)
    _, found, rest = text.partition(start)
    body, closed, _ = rest.partition(end)
    if not (found and closed):
        raise ValueError(f"no {start} ... {end} block")
    return body.strip()


def replace_blocks(text: str, renders: dict[str, Callable[[], str]]) -> str:
    """``text`` with each named block's content replaced by its generator's output."""
    for name, render in renders.items():
        block_text(text, name)  # ValueError unless both markers are there
        start, end = markers(name)
        head, _, rest = text.partition(start)
        tail = rest.partition(end)[2]
        text = f"{head}{start}\n{render().strip()}\n{end}{tail}"
    return text


# --- docs/api.md ------------------------------------------------------------------------------

def api_page() -> str:
    """docs/api.md: the public names and their docstrings (tools/api_docs.py)."""
    from tools.api_docs import api_markdown

    return generated_comment("the public docstrings (tools/api_docs.py)") + "\n\n" \
        + api_markdown()


# --- all together -----------------------------------------------------------------------------

def pages() -> dict[Path, Callable[[], str]]:
    """Every wholly generated page and its generator."""
    return {DOCS / "api.md": api_page,
            DOCS / "cli.md": cli_markdown,
            DOCS / "scene-reference.md": scene_reference_markdown,
            DOCS / "benchmarks.md": benchmarks_markdown}


def expected(paths: Sequence[Path] | None = None) -> dict[Path, str]:
    """What each generated file (or just ``paths``) should contain now."""
    wanted: dict[Path, str] = {}
    for path, render in pages().items():
        if paths is None or path in paths:
            wanted[path] = render().rstrip("\n") + "\n"
    for path, renders in blocks().items():
        if paths is None or path in paths:
            wanted[path] = replace_blocks(path.read_text(), renders)
    return wanted


def stale(wanted: dict[Path, str]) -> list[Path]:
    """The files whose text differs from ``wanted`` (missing files count)."""
    return [p for p, text in wanted.items() if not p.is_file() or p.read_text() != text]


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    parser.add_argument("--check", action="store_true",
                        help="write nothing; exit 1 listing the files that are stale")
    args = parser.parse_args(argv)
    wanted = expected()
    old = stale(wanted)
    if args.check:
        for path in old:
            print(f"stale: {path.relative_to(ROOT)} (run {COMMAND})")
        return 1 if old else 0
    for path in old:
        path.write_text(wanted[path])
        print(f"wrote {path.relative_to(ROOT)}")
    print(f"{len(wanted) - len(old)} generated files already current")
    return 0


if __name__ == "__main__":
    sys.exit(main())
