"""Khronos' reference compiler, ``glslangValidator``, as a second compiler for the stages noisefx
hands its driver (:func:`noisefx.gl.shaders.recording`).

Each stage is compiled under the OpenGL rules of its own ``#version`` (plain validation: no
``-V``/``-G``, which would apply Vulkan's or GL_ARB_gl_spirv's rules - explicit locations for
every input and uniform - that a GLSL program for glShaderSource does not follow), the stage
from the file's extension. The stages go in one invocation (glslang prints each file's name
and then its messages); each multi-stage program is then linked (``-l``), which checks the
interfaces between its stages (an output and the next stage's input of another type, a
uniform declared twice with two types), one invocation per program, one per core at a time.

A finding is one located ``ERROR:`` or ``WARNING:`` line, mapped back to ``file:line`` through
the stage's ``#line`` table. :data:`ALLOWED` holds the one known bug of glslang itself, by
stage and exact messages; an allowed stage is compiled again as ``#version 430`` (where
glslang has the functions it lacks), so the rest of it is still checked.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from collections.abc import Iterable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

from noisefx.gl.shaders import Preprocessed, Stage

EXTENSIONS = {"vertex_shader": "vert", "tess_control_shader": "tesc",
              "tess_evaluation_shader": "tese", "geometry_shader": "geom",
              "fragment_shader": "frag", "compute_shader": "comp"}
ENV_REQUIRE = "NOISEFX_REQUIRE_GLSLANG"       # set in CI: a missing glslangValidator fails
_LOCATED = re.compile(r"^(?P<severity>ERROR|WARNING): (?P<src>\d+):(?P<line>\d+): (?P<msg>.*)$")
_TERMINATED = "'' : compilation terminated"    # glslang stopping after an error: no finding
_VERSION = re.compile(r"Glslang Version: \d+:(?P<major>\d+)\.(?P<minor>\d+)\.(?P<patch>\d+)")


@dataclass(frozen=True)
class Finding:
    """One located message of glslang about a stage (or, ``linking``, about a program)."""

    stage: str          # the stage's kind and entry file, e.g. "tess_control_shader landscape/..."
    where: str          # file:line in glsl/ terms
    severity: str       # ERROR or WARNING
    message: str        # the text after the location, stripped
    linking: bool = False

    def __str__(self) -> str:
        what = "link" if self.linking else "compile"
        return f"{self.stage}: {what} {self.severity} at {self.where}: {self.message}"


@dataclass(frozen=True)
class Allowance:
    """A bug of glslang itself, allowed for exactly one stage (its kind and entry file) and
    exactly these messages (in order, locations aside), in the versions before ``fixed_in``."""

    kind: str
    entry: str
    messages: tuple[str, ...]
    fixed_in: tuple[int, int]
    why: str

    def covers(self, stage: Stage, findings: Sequence[Finding],
               version: tuple[int, int, int]) -> bool:
        return (version[:2] < self.fixed_in and (stage.kind, stage.entry) == (self.kind,
                                                                              self.entry)
                and tuple(f.message for f in findings) == self.messages)


# glslang 12 enables GL_ARB_shader_storage_buffer_object's atomic memory functions only from
# GLSL 4.20 on, though the extension needs only OpenGL 4.0; the landscape's TCS (#version 410,
# with its counters) calls atomicAdd. Reported as KhronosGroup/glslang#3263, fixed by #3392
# (merged 2023-11-07; in 14.0.0). glslang stops at the error, inside the #ifdef: the second
# message.
ALLOWED = (
    Allowance("tess_control_shader", "landscape/landscape.tesc",
              ("'atomicAdd' : no matching overloaded function found",
               "'' : missing #endif"),
              fixed_in=(14, 0),
              why="glslang < 14 lacks the atomic* functions GL_ARB_shader_storage_buffer_object "
                  "adds below GLSL 4.20 (KhronosGroup/glslang#3263)"),
)


def executable() -> str | None:
    """The path of ``glslangValidator``, None when it is not installed."""
    return shutil.which("glslangValidator")


def version(exe: str) -> tuple[int, int, int]:
    """glslang's own version, e.g. (12, 0, 0) for Debian 12's ``glslang-tools``."""
    text = subprocess.run([exe, "--version"], capture_output=True, text=True,
                          check=True).stdout
    match = _VERSION.search(text)
    if match is None:
        raise RuntimeError(f"cannot read glslang's version from {text.splitlines()[:1]}")
    return int(match["major"]), int(match["minor"]), int(match["patch"])


def label(stage: Stage) -> str:
    return f"{stage.kind} {stage.entry}"


def _located(out: str, pre: Preprocessed, stage: str) -> list[Finding]:
    found = []
    for raw in out.splitlines():
        match = _LOCATED.match(raw.strip())
        if match and match["msg"].strip() != _TERMINATED:
            file, line = pre.origin(int(match["src"]), int(match["line"]))
            found.append(Finding(stage, f"{file}:{line}", match["severity"],
                                 match["msg"].strip()))
    return found


def _split(out: str, paths: Sequence[Path]) -> dict[Path, str]:
    """glslang's output of one invocation cut into each file's part (a file's name line opens
    it; with one file there may be none)."""
    by_name = {str(p): p for p in paths}
    parts: dict[Path, list[str]] = {p: [] for p in paths}
    current = paths[0] if len(paths) == 1 else None
    for raw in out.splitlines():
        if raw.strip() in by_name:
            current = by_name[raw.strip()]
        elif current is not None:
            parts[current].append(raw)
    return {p: "\n".join(lines) for p, lines in parts.items()}


def compile_stages(exe: str, stages: Sequence[Stage], folder: Path) -> dict[Stage, list[Finding]]:
    """Every stage compiled in one invocation: its findings (empty when clean)."""
    paths = []
    for i, stage in enumerate(stages):
        path = folder / f"s{i:04d}.{EXTENSIONS[stage.kind]}"
        path.write_text(stage.source, encoding="utf-8")
        paths.append(path)
    if not paths:
        return {}
    result = subprocess.run([exe, *map(str, paths)], capture_output=True, text=True)
    parts = _split(result.stdout + result.stderr, paths)
    out = {stage: _located(parts[path], stage.pre, label(stage))
           for stage, path in zip(stages, paths, strict=True)}
    if result.returncode != 0 and not any(out.values()):
        raise RuntimeError(f"glslangValidator exited {result.returncode} without a located "
                           f"message: {(result.stdout + result.stderr)[-400:]}")
    return out


def link_program(exe: str, program: Sequence[Stage], folder: Path, name: str) -> list[Finding]:
    """The link messages of one multi-stage program (``-l``: the interfaces between its
    stages), as one finding; none when it links cleanly. Its stages' own messages are
    :func:`compile_stages`' (they compiled cleanly before this is called)."""
    paths = []
    for stage in program:
        path = folder / f"{name}.{EXTENSIONS[stage.kind]}"
        path.write_text(stage.source, encoding="utf-8")
        paths.append(path)
    result = subprocess.run([exe, "-l", *map(str, paths)], capture_output=True, text=True)
    names = {str(p) for p in paths}
    said = [ln.strip() for ln in (result.stdout + result.stderr).splitlines()
            if ln.strip() and ln.strip() not in names]
    if result.returncode == 0 and not any(ln.startswith(("ERROR", "WARNING")) for ln in said):
        return []
    where = " + ".join(label(s) for s in program)
    return [Finding(where, "-", "ERROR" if result.returncode else "WARNING", " ".join(said),
                    linking=True)]


def check(exe: str, programs: Iterable[Sequence[Stage]], folder: Path,
          linked: Iterable[Sequence[Stage]] | None = None
          ) -> tuple[list[Finding], list[tuple[Allowance, Stage]]]:
    """Every distinct stage of ``programs`` compiled, every distinct program of several stages
    of ``linked`` (default: ``programs``) linked: the findings no allowance covers, and the
    (allowance, stage) pairs it covered."""
    programs = list(programs)
    unique_programs = _unique(programs)
    stages = list({(s.kind, s.source): s for p in unique_programs for s in p}.values())
    ver = version(exe)
    compiled = compile_stages(exe, stages, folder)
    bad: list[Finding] = []
    allowed: list[tuple[Allowance, Stage]] = []
    recheck: list[Stage] = []
    for stage, findings in compiled.items():
        if not findings:
            continue
        allowance = next((a for a in ALLOWED if a.covers(stage, findings, ver)), None)
        if allowance is None:
            bad += findings
        else:
            allowed.append((allowance, stage))
            recheck.append(_as_430(stage))
    # an allowed stage's first error stops glslang: the rest is checked as GLSL 4.30
    bad += [f for findings in compile_stages(exe, recheck, folder).values() for f in findings]
    # programs link with an allowed stage's GLSL 4.30 text in its place; one with a stage
    # that does not compile is not linked (its findings are there already)
    instead = {stage: _as_430(stage) for _, stage in allowed}
    failed = {s for s, findings in compiled.items() if findings and s not in instead}
    todo = [(f"p{i:04d}", [instead.get(s, s) for s in program])
            for i, program in enumerate(_unique(programs if linked is None else linked))
            if len(program) > 1 and not failed & set(program)]
    with ThreadPoolExecutor(os.cpu_count() or 1) as pool:     # one process per program
        for found in pool.map(lambda job: link_program(exe, job[1], folder, job[0]), todo):
            bad += found
    return bad, allowed


def _unique(programs: Iterable[Sequence[Stage]]) -> list[tuple[Stage, ...]]:
    return list({tuple((s.kind, s.source) for s in p): tuple(p) for p in programs}.values())


def _as_430(stage: Stage) -> Stage:
    source = re.sub(r"^#version 4[0-2]0 core", "#version 430 core", stage.source, count=1,
                    flags=re.M)
    return Stage(stage.kind, Preprocessed(source, stage.pre.files))
