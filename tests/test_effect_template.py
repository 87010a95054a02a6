"""Every effect follows one template (docs/adding-an-effect.md, "The package")::

    <package>/__init__.py   SPEC (a plugin: SPECS)
              settings.py   its section(s)
              <name>.py     the pass; its GPU helpers in their own modules beside it
              twin/         the float64 twins, one module per GPU stage, named after it
              studies/      sweeps, benchmarks, tuning knobs, extreme cases and their helpers

A module renders (top level), proves (``twin/``) or measures (``studies/``). The rules, read
from the files (imports inside functions and ``TYPE_CHECKING`` blocks count), checked on every
built-in effect and on the plugin of tests/test_plugin_effect.py, and shown to fail on broken
copies of that plugin:

1. the only subpackages are ``twin/`` and ``studies/``, each of modules only;
2. everything at the top level renders: each top-level module is in the import closure of the
   package's ``__init__`` (its spec) through modules outside ``studies/`` - a twin or a study
   left at the top level is imported by nothing that renders - and no top-level module's name
   says it proves or measures (:data:`NOT_RUNTIME`);
3. the pass (the spec's factory) is ``<package>.<name>``;
4. nothing outside ``studies/`` imports ``studies/`` (``lint-imports`` checks the same for the
   whole of noisefx: the scene layer reaches a study only through ``PassSpec.studies`` and
   ``.extremes``);
5. a twin imports no GL: neither it nor a module of its effect it imports (directly or through
   other modules of the effect) imports moderngl, glcontext, ``noisefx.gl`` or a module that
   imports one of those itself (``noisefx.passes.api``, ``noisefx.noise.bindings``, the effect's
   GPU helpers); and each twin module is named after a stage of ``glsl/<name>/``: a file's stem,
   a stage's extension (``tese``) or a subfolder (``fluid/``). (What the layers below import in
   turn is theirs: a twin may import its effect's settings, whose noise table,
   ``noisefx.noise.settings``, imports the noise bindings.)
6. the spec's ``studies=`` is ``<package>.studies`` and ``extremes=`` is
   ``<package>.studies.extremes``, or empty, and ``studies/extremes.py`` exists exactly when
   ``extremes=`` names it.

The runtime may import a twin (the landscape pass computes its LOD uniforms with the twin's
formulas, the fluid uploads the twin's ground columns); a twin may import runtime modules
that import no GL (limits, settings, the step's parameters). Effects without a twin or a study
(the sky and the occluders have no twin) have no empty package for it.
"""

from __future__ import annotations

import ast
import dataclasses
import importlib
import re
import shutil
import sys
import textwrap
from collections.abc import Callable
from pathlib import Path

import pytest

from noisefx.passes.spec import PassSpec
from noisefx.scene.registry import BUILTIN
from tests.scenes import ROOT
from tests.test_plugin_effect import FILES, PKG

SUBPACKAGES = ("twin", "studies")
GL = ("moderngl", "glcontext", "noisefx.gl")
# a top-level module named like this proves or measures (rule 2)
NOT_RUNTIME = re.compile(r"twin|reference|^ref_|sweep|bench|extreme|stud|tuning|scaling|check")
UNUSED = "at the top level, but nothing that renders imports it (a twin: twin/, a study: studies/)"
STAGE_EXTENSIONS = {".vert", ".tesc", ".tese", ".geom", ".frag", ".comp"}


@dataclasses.dataclass(frozen=True)
class Effect:
    """An effect's package as the rules see it: its name and folder, and its spec's
    factory module, studies and extremes modules and GLSL folder."""

    package: str
    folder: Path
    name: str
    factory: str
    studies: str
    extremes: str
    glsl: Path

    @classmethod
    def of(cls, spec: PassSpec, package: str, folder: Path) -> Effect:
        glsl = (spec.glsl_root or ROOT / "glsl") / spec.name
        return cls(package, folder, spec.name, spec.factory.__module__, spec.studies,
                   spec.extremes, glsl)


class Modules:
    """The Python modules under some roots (package name -> its folder), by dotted name, and
    what each imports (by the source: nothing is imported here)."""

    def __init__(self, roots: dict[str, Path]) -> None:
        self.paths: dict[str, Path] = {}
        for package, folder in roots.items():
            for path in sorted(folder.rglob("*.py")):
                parts = list(path.relative_to(folder).with_suffix("").parts)
                if parts[-1] == "__init__":
                    parts = parts[:-1]
                self.paths[".".join([package, *parts])] = path
        self._imports: dict[str, set[str]] = {}

    def imports(self, name: str) -> set[str]:
        """The modules ``name`` imports anywhere in its source (a ``from X import y`` of a
        submodule y names ``X.y``; external modules by the name given)."""
        if name not in self._imports:
            path = self.paths[name]
            package = name if path.name == "__init__.py" else name.rpartition(".")[0]
            found: set[str] = set()
            for node in ast.walk(ast.parse(path.read_text(), str(path))):
                if isinstance(node, ast.Import):
                    found.update(alias.name for alias in node.names)
                elif isinstance(node, ast.ImportFrom):
                    base = node.module or ""
                    if node.level:
                        parent = package.split(".")[:len(package.split(".")) - node.level + 1]
                        base = ".".join([*parent, *([base] if base else [])])
                    for alias in node.names:
                        sub = f"{base}.{alias.name}"
                        found.add(sub if sub in self.paths else base)
            self._imports[name] = found
        return self._imports[name]

    def closure(self, start: str, follow: Callable[[str], bool] = lambda m: True) -> set[str]:
        """Every module reachable from ``start`` by imports, through the known modules that
        ``follow`` accepts (the others are reached but not followed)."""
        seen, todo = set(), [start]
        while todo:
            name = todo.pop()
            if name in seen:
                continue
            seen.add(name)
            if name in self.paths and (name == start or follow(name)):
                todo.extend(self.imports(name))
        return seen


def _under(name: str, package: str) -> bool:
    return name == package or name.startswith(package + ".")


def _is_gl(name: str) -> bool:
    return any(_under(name, gl) for gl in GL)


def stage_names(glsl: Path) -> set[str]:
    """What a twin module may be named after: every GLSL file's stem, the stage extensions in
    use (``tese``) and the subfolders of the effect's GLSL folder."""
    names = set()
    for path in glsl.rglob("*"):
        if path.is_dir():
            names.add(path.name)
        else:
            names.add(path.stem)
            if path.suffix in STAGE_EXTENSIONS:
                names.add(path.suffix[1:])
    return names


def deviations(effect: Effect) -> list[str]:
    """Where ``effect`` breaks the template (the module docstring's rules), one line each."""
    pkg, folder = effect.package, effect.folder
    studies = f"{pkg}.studies"
    out: list[str] = []
    # 1. the subpackages
    for sub in sorted(p for p in folder.iterdir() if p.is_dir() and any(p.rglob("*.py"))):
        if sub.name not in SUBPACKAGES:
            out.append(f"{pkg}.{sub.name}: a subpackage other than twin/ and studies/")
        elif not (sub / "__init__.py").is_file():
            out.append(f"{pkg}.{sub.name}: no __init__.py")
        else:
            out += [f"{pkg}.{sub.name}.{deep.name}: a folder inside {sub.name}/"
                    for deep in sorted(sub.iterdir()) if deep.is_dir() and any(deep.rglob("*.py"))]
    roots = {"noisefx": ROOT / "app"}
    if not _under(pkg, "noisefx"):
        roots[pkg] = folder
    modules = Modules(roots)
    own = {m for m in modules.paths if _under(m, pkg)}
    # 2. the top level renders
    runtime = modules.closure(pkg, lambda m: _under(m, pkg) and not _under(m, studies))
    top = sorted(m for m in own if m.count(".") == pkg.count(".") + 1
                 and modules.paths[m].name != "__init__.py")
    for module in top:
        short = module.rpartition(".")[2]
        if module not in runtime:
            out.append(f"{module}: {UNUSED}")
        if NOT_RUNTIME.search(short):
            out.append(f"{module}: at the top level, but its name says it proves or measures")
    # 3. the pass
    if effect.factory != f"{pkg}.{effect.name}":
        out.append(f"{effect.factory}: the pass is not {pkg}.{effect.name}")
    # 4. nothing that renders imports a study
    for module in sorted(own):
        if _under(module, studies):
            continue
        out += [f"{module}: imports the study {imported} (outside studies/)"
                for imported in sorted(modules.imports(module)) if _under(imported, studies)]
    # 5. twins: no GL, named after a stage
    stages = stage_names(effect.glsl)
    for module in sorted(m for m in own if _under(m, f"{pkg}.twin")):
        chain = gl_chain(modules, module, pkg)
        if chain:
            out.append(f"{module}: a twin that imports GL ({' -> '.join(chain)})")
        short = module.rpartition(".")[2]
        if module != f"{pkg}.twin" and short not in stages:
            out.append(f"{module}: a twin named after no stage of {effect.glsl.name}/ "
                       f"({', '.join(sorted(stages))})")
    # 6. the spec's studies and extremes
    if effect.studies not in ("", studies):
        out.append(f"spec studies={effect.studies!r}: not {studies}")
    has_extremes = (folder / "studies" / "extremes.py").is_file()
    if effect.extremes not in ("", f"{studies}.extremes"):
        out.append(f"spec extremes={effect.extremes!r}: not {studies}.extremes")
    elif has_extremes != bool(effect.extremes):
        out.append(f"{studies}.extremes: " + ("not named by the spec's extremes="
                                              if has_extremes else "named, but missing"))
    return out


def gl_chain(modules: Modules, start: str, package: str) -> list[str] | None:
    """The shortest chain of imports (breadth first, in name order) from ``start`` through
    modules of ``package`` to GL (rule 5: a GL module, or one that imports a GL module
    itself, then that), or None."""
    def gl_step(name: str) -> str | None:
        if _is_gl(name):
            return name
        direct = modules.imports(name) if name in modules.paths else set()
        return next((g for g in sorted(direct) if _is_gl(g)), None)

    before: dict[str, str | None] = {start: None}
    queue = [start]
    for name in queue:
        found = gl_step(name)
        if found is not None:
            chain = [found] if found != name else []
            chain.append(name)
            while (step := before[chain[-1]]) is not None:
                chain.append(step)
            return chain[::-1]
        if name in modules.paths and _under(name, package):
            for imported in sorted(modules.imports(name) - before.keys()):
                before[imported] = name
                queue.append(imported)
    return None


# ---------------------------------------------------------------------------------------------
# the built-in effects


@pytest.mark.parametrize("spec", BUILTIN, ids=[s.name for s in BUILTIN])
def test_every_built_in_effect_follows_the_template(spec: PassSpec) -> None:
    effect = Effect.of(spec, f"noisefx.effects.{spec.name}", ROOT / "app" / "effects" / spec.name)
    assert deviations(effect) == []


def test_the_template_s_rooms_hold_what_they_should() -> None:
    """The rules hold for something: the effects with twins and studies have them, every
    twin is named after a stage, and the particles' twins reach runtime modules (so the GL
    check follows imports beyond twin/)."""
    for name in ("landscape", "fire", "particles"):
        assert (ROOT / "app" / "effects" / name / "twin").is_dir(), name
        assert (ROOT / "app" / "effects" / name / "studies" / "sweep.py").is_file(), name
    modules = Modules({"noisefx": ROOT / "app"})
    reached = modules.closure("noisefx.effects.particles.twin.step")
    assert {"noisefx.effects.particles.params", "noisefx.effects.particles.vortex",
            "numpy"} <= reached
    assert "moderngl" in modules.closure("noisefx.effects.particles.particles")


# ---------------------------------------------------------------------------------------------
# the plugin, and broken copies of it


def write_plugin(root: Path) -> Path:
    """tests/test_plugin_effect.py's plugin written under ``root``; its package folder."""
    for rel, text in FILES.items():
        path = root / PKG / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(textwrap.dedent(text).lstrip())
    return root / PKG


@pytest.fixture
def plugin(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Effect:
    """The plugin as written, described by its own (imported) spec."""
    folder = write_plugin(tmp_path)
    monkeypatch.syspath_prepend(str(tmp_path))
    try:
        (spec,) = importlib.import_module(PKG).SPECS
        return Effect.of(spec, PKG, folder)
    finally:
        for name in [m for m in sys.modules if _under(m, PKG)]:
            del sys.modules[name]


def test_the_plugin_follows_the_template(plugin: Effect) -> None:
    assert plugin.factory == f"{PKG}.nfx_tint" and plugin.extremes == f"{PKG}.studies.extremes"
    assert sorted(p.name for p in plugin.folder.iterdir() if p.is_dir()) == [
        "glsl", "studies", "twin"]
    assert deviations(plugin) == []


def _append(path: Path, text: str) -> None:
    path.write_text(path.read_text() + textwrap.dedent(text))


def _top_level_twin(e: Effect) -> Effect:
    (e.folder / "fill_math.py").write_text('"""colour x gain in float64."""\n')
    return e


def _runtime_named_twin(e: Effect) -> Effect:
    (e.folder / "reference.py").write_text('"""colour x gain in float64."""\n')
    _append(e.folder / "nfx_tint.py", "\nfrom nfx_plugin_tint import reference  # noqa\n")
    return e


def _top_level_study(e: Effect) -> Effect:
    shutil.move(e.folder / "studies" / "extremes.py", e.folder / "extremes.py")
    return dataclasses.replace(e, extremes=f"{PKG}.extremes")


def _pass_imports_a_study(e: Effect) -> Effect:
    _append(e.folder / "nfx_tint.py", '''

        def _cases():
            from nfx_plugin_tint.studies import extremes
            return extremes.EXTREMES
        ''')
    return e


def _twin_imports_moderngl(e: Effect) -> Effect:
    _append(e.folder / "twin" / "fill.py", "\nimport moderngl  # noqa\n")
    return e


def _twin_reaches_gl_through_the_pass(e: Effect) -> Effect:
    _append(e.folder / "twin" / "fill.py", "\nfrom nfx_plugin_tint.nfx_tint import TintPass\n")
    return e


def _twin_imports_the_pass_api(e: Effect) -> Effect:
    _append(e.folder / "twin" / "fill.py", "\nfrom noisefx.passes.api import set_uniforms\n")
    return e


def _twin_named_after_no_stage(e: Effect) -> Effect:
    shutil.move(e.folder / "twin" / "fill.py", e.folder / "twin" / "tint_math.py")
    return e


def _another_subpackage(e: Effect) -> Effect:
    (e.folder / "sweeps").mkdir()
    (e.folder / "sweeps" / "__init__.py").write_text('"""a sweep."""\n')
    return e


def _nested_twin(e: Effect) -> Effect:
    (e.folder / "twin" / "fill").mkdir()
    (e.folder / "twin" / "fill" / "__init__.py").write_text('"""a twin package."""\n')
    return e


def _pass_elsewhere(e: Effect) -> Effect:
    shutil.move(e.folder / "nfx_tint.py", e.folder / "tint.py")
    init = e.folder / "__init__.py"
    init.write_text(init.read_text().replace(f"{PKG}.nfx_tint import", f"{PKG}.tint import"))
    return dataclasses.replace(e, factory=f"{PKG}.tint")


def _extremes_not_named(e: Effect) -> Effect:
    return dataclasses.replace(e, extremes="")


def _studies_elsewhere(e: Effect) -> Effect:
    return dataclasses.replace(e, studies=f"{PKG}.sweeps")


BROKEN: dict[str, tuple[Callable[[Effect], Effect], list[str]]] = {
    "a twin at the top level": (_top_level_twin, [
        f"{PKG}.fill_math: {UNUSED}"]),
    "a twin the pass imports, at the top level": (_runtime_named_twin, [
        f"{PKG}.reference: at the top level, but its name says it proves or measures"]),
    "a study at the top level": (_top_level_study, [
        f"{PKG}.extremes: {UNUSED}",
        f"{PKG}.extremes: at the top level, but its name says it proves or measures",
        f"spec extremes='{PKG}.extremes': not {PKG}.studies.extremes"]),
    "the pass imports a study": (_pass_imports_a_study, [
        f"{PKG}.nfx_tint: imports the study {PKG}.studies.extremes (outside studies/)"]),
    "a twin imports moderngl": (_twin_imports_moderngl, [
        f"{PKG}.twin.fill: a twin that imports GL ({PKG}.twin.fill -> moderngl)"]),
    "a twin reaches GL through the pass": (_twin_reaches_gl_through_the_pass, [
        f"{PKG}.twin.fill: a twin that imports GL ({PKG}.twin.fill -> {PKG}.nfx_tint -> "
        "moderngl)"]),
    "a twin imports a GL module of noisefx": (_twin_imports_the_pass_api, [
        f"{PKG}.twin.fill: a twin that imports GL ({PKG}.twin.fill -> noisefx.passes.api -> "
        "moderngl)"]),
    "a twin named after no stage": (_twin_named_after_no_stage, [
        f"{PKG}.twin.tint_math: a twin named after no stage of nfx_tint/ (fill, frag, vert)"]),
    "a third subpackage": (_another_subpackage, [
        f"{PKG}.sweeps: a subpackage other than twin/ and studies/"]),
    "a package inside twin/": (_nested_twin, [f"{PKG}.twin.fill: a folder inside twin/"]),
    "the pass not named after the effect": (_pass_elsewhere, [
        f"{PKG}.tint: the pass is not {PKG}.nfx_tint"]),
    "extremes the spec does not name": (_extremes_not_named, [
        f"{PKG}.studies.extremes: not named by the spec's extremes="]),
    "studies outside studies/": (_studies_elsewhere, [
        f"spec studies='{PKG}.sweeps': not {PKG}.studies"]),
}


@pytest.mark.parametrize("case", list(BROKEN))
def test_a_broken_copy_of_the_plugin_deviates(plugin: Effect, case: str) -> None:
    """Each rule fails on a copy of the plugin broken the way its name says, with exactly
    the expected lines."""
    breaks, expected = BROKEN[case]
    assert deviations(breaks(plugin)) == expected
