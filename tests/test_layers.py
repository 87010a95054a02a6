"""The layers hold (docs/architecture.md, "Layers"): the import-linter contracts in
pyproject.toml pass, no module of noisefx is part of an import cycle (imports inside functions
and ``TYPE_CHECKING`` blocks included), and no command-line module names an effect (the
commands are built from the registry; effect names reach the help text at run time).
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import textwrap
from collections.abc import Callable, Iterable
from pathlib import Path

import pytest

from noisefx.scene.registry import BUILTIN
from tests.scenes import ROOT

grimp = pytest.importorskip("grimp", reason="grimp comes with import-linter (the test extra)")

# Cycles known and reported, each as the sorted modules of one strongly connected component:
# none (the last one, permutation <-> ref_hash through a function-level import of the gradient
# tables, went when gradient_block_bytes moved beside them). The test fails when the set
# changes, so a new cycle cannot join it unseen.
KNOWN_CYCLES: set[tuple[str, ...]] = set()


def import_cycles(modules: Iterable[str], imports: Callable[[str], Iterable[str]]
                  ) -> set[tuple[str, ...]]:
    """Every import cycle, as the sorted modules of each strongly connected component with
    more than one module or a module importing itself (Tarjan's algorithm, iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    on_stack: set[str] = set()
    stack: list[str] = []
    found: set[tuple[str, ...]] = set()
    for root in sorted(modules):
        if root in index:
            continue
        work = [(root, iter(sorted(imports(root))))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            node, targets = work[-1]
            for target in targets:
                if target not in index:
                    index[target] = low[target] = len(index)
                    stack.append(target)
                    on_stack.add(target)
                    work.append((target, iter(sorted(imports(target)))))
                    break
                if target in on_stack:
                    low[node] = min(low[node], index[target])
            else:
                work.pop()
                if work:
                    parent = work[-1][0]
                    low[parent] = min(low[parent], low[node])
                if low[node] == index[node]:
                    component = []
                    while True:
                        member = stack.pop()
                        on_stack.discard(member)
                        component.append(member)
                        if member == node:
                            break
                    if len(component) > 1 or node in imports(node):
                        found.add(tuple(sorted(component)))
    return found


def cycles_of(package: str, **options) -> set[tuple[str, ...]]:
    graph = grimp.build_graph(package, cache_dir=None, **options)
    return import_cycles(graph.modules, graph.find_modules_directly_imported_by)


# ---------------------------------------------------------------------------------------------
# the contracts


def test_lint_imports_passes() -> None:
    """``lint-imports`` (import-linter, in the test extra) keeps every contract."""
    pytest.importorskip("importlinter", reason="import-linter is in the test extra")
    exe = Path(sys.executable).with_name("lint-imports")
    command = str(exe) if exe.exists() else shutil.which("lint-imports")
    assert command, "import-linter is installed but its lint-imports script is not found"
    result = subprocess.run([command, "--no-cache"], cwd=ROOT, capture_output=True, text=True,
                            timeout=300)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "0 broken" in result.stdout and "acyclic_siblings" not in result.stderr


# ---------------------------------------------------------------------------------------------
# import cycles


def test_cycle_finder_on_made_up_imports() -> None:
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a", "e"}, "e": set(), "f": {"f"},
             "g": {"h"}, "h": {"g", "e"}}
    assert import_cycles(graph, graph.__getitem__) == {("a", "b", "c"), ("f",), ("g", "h")}
    acyclic = {"a": {"b", "c"}, "b": {"c"}, "c": set()}
    assert import_cycles(acyclic, acyclic.__getitem__) == set()


def test_graph_sees_imports_in_functions_and_type_checking_blocks(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A made-up package whose two cycles close only through an import inside a function and
    one under ``if TYPE_CHECKING:``: the graph the next test uses finds both."""
    pkg = tmp_path / "nfx_cycle_probe"
    files = {
        "__init__.py": "",
        "a.py": "from nfx_cycle_probe import b\n",
        "b.py": "def late():\n    from nfx_cycle_probe import a\n    return a\n",
        "c.py": "from nfx_cycle_probe import d\n",
        "d.py": ("from typing import TYPE_CHECKING\n\nif TYPE_CHECKING:\n"
                 "    from nfx_cycle_probe import c\n"),
    }
    pkg.mkdir()
    for name, text in files.items():
        (pkg / name).write_text(textwrap.dedent(text))
    monkeypatch.syspath_prepend(str(tmp_path))
    assert cycles_of("nfx_cycle_probe") == {("nfx_cycle_probe.a", "nfx_cycle_probe.b"),
                                            ("nfx_cycle_probe.c", "nfx_cycle_probe.d")}


def test_no_import_cycles_in_noisefx() -> None:
    """No module of noisefx is on an import cycle, counting imports inside functions and
    ``TYPE_CHECKING`` blocks, except the KNOWN_CYCLES (reported)."""
    graph = grimp.build_graph("noisefx", cache_dir=None)
    assert len(graph.modules) > 100 and "noisefx.cli.main" in graph.modules
    # that the graph holds imports inside functions and TYPE_CHECKING blocks (so a cycle
    # closing through one is found) is proved on the probe package below
    found = import_cycles(graph.modules, graph.find_modules_directly_imported_by)
    assert found == KNOWN_CYCLES, f"import cycles: {sorted(found - KNOWN_CYCLES)}; fixed: " \
                                  f"{sorted(KNOWN_CYCLES - found)}"


def test_no_cycles_between_sibling_packages() -> None:
    """Under every package, its children (each with all its descendants, as a package's
    imports are those of all its modules) import each other in no cycle, at any depth: e.g.
    noisefx.scene and noisefx.analysis, two effects, or two modules of one effect (the
    acyclic_siblings contract in pyproject.toml checks the same with lint-imports)."""
    graph = grimp.build_graph("noisefx", cache_dir=None)
    packages = {m for m in graph.modules if graph.find_children(m)}
    for parent in sorted(packages):
        children = graph.find_children(parent)

        def sibling_imports(child: str, children: set[str] = children) -> set[str]:
            found = set()
            for other in children - {child}:
                if graph.direct_import_exists(importer=child, imported=other,
                                              as_packages=True):
                    found.add(other)
            return found

        cycles = import_cycles(children, sibling_imports)
        known = {c for c in cycles if any(set(c) <= set(k) for k in KNOWN_CYCLES)}
        assert cycles == known, (parent, sorted(cycles - known))


# ---------------------------------------------------------------------------------------------
# the command line is built from the registry


def _names_word(name: str) -> re.Pattern[str]:
    """``name`` as a whole word (letters and digits around it end it: ``fire`` is named in
    "fire_units" and "fire-unit" too, not in "campfires"), any case."""
    return re.compile(rf"(?<![A-Za-z0-9]){re.escape(name)}(?![A-Za-z0-9])", re.IGNORECASE)


def test_no_cli_module_names_an_effect() -> None:
    sources = sorted((ROOT / "app" / "cli").glob("*.py"))
    assert len(sources) >= 8
    named = [(path.name, spec.name) for path in sources for spec in BUILTIN
             if _names_word(spec.name).search(path.read_text())]
    assert named == []


def test_word_pattern_finds_a_name() -> None:
    pattern = _names_word("fire")
    assert pattern.search('help="the Fire unit"') and pattern.search("fire_units")
    assert pattern.search("'fire-unit'") and not pattern.search("campfires spitfire3")


def test_effect_sweeps_reach_the_help_at_run_time(capsys: pytest.CaptureFixture[str]) -> None:
    """What the CLI sources never name, its help names from the registry: every built-in
    effect's sweeps in ``noisefx report --help``."""
    from noisefx.analysis.studies import sweeps
    from noisefx.cli.main import main

    with pytest.raises(SystemExit):
        main(["report", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    owned = [name for name, s in sweeps().items()
             if any(s.run.__module__.startswith(f"noisefx.effects.{spec.name}")
                    for spec in BUILTIN)]
    assert owned
    for name in owned:
        assert _names_word(name).search(text), name
