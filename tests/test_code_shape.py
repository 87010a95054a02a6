"""The shape the house keeps (issue 24): no function in app/ over 60 lines, and no import of a
noisefx module inside a function unless its line says why (``# lazy: <reason>``: an optional
package, or a measured start-up cost)."""

from __future__ import annotations

import ast
from collections.abc import Iterator
from pathlib import Path

import noisefx.paths

APP = Path(noisefx.paths.__file__).resolve().parent
MAX_LINES = 60


def functions(root: Path = APP) -> Iterator[tuple[int, str, ast.AST]]:
    """(lines, "file:line name", node) of every function and method under ``root``."""
    for path in sorted(root.rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                where = f"{path.relative_to(root)}:{node.lineno} {node.name}"
                yield node.end_lineno - node.lineno + 1, where, node


def unmarked_imports(root: Path = APP) -> list[str]:
    """Function-level imports of noisefx modules whose line has no ``# lazy:`` reason."""
    found = []
    for path in sorted(root.rglob("*.py")):
        lines = path.read_text(encoding="utf-8").splitlines()
        for node in ast.walk(ast.parse("\n".join(lines))):
            if not isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                continue
            for sub in ast.walk(node):
                names = [sub.module or ""] if isinstance(sub, ast.ImportFrom) else \
                    [a.name for a in sub.names] if isinstance(sub, ast.Import) else []
                if any(n == "noisefx" or n.startswith("noisefx.") for n in names) and \
                        "# lazy:" not in lines[sub.lineno - 1]:
                    found.append(f"{path.relative_to(root)}:{sub.lineno} {ast.unparse(sub)}")
    return found


def test_no_function_in_app_is_over_60_lines() -> None:
    longest = max(functions(), key=lambda row: row[0])
    assert longest[0] <= MAX_LINES, f"longest: {longest[1]} ({longest[0]} lines)"


def test_function_level_imports_say_why() -> None:
    assert unmarked_imports() == []


def test_the_shape_checks_see_what_they_look_for(tmp_path: Path) -> None:
    body = "\n".join(f"    x{i} = {i}" for i in range(MAX_LINES))
    (tmp_path / "long.py").write_text(
        f"def long():\n{body}\n\n\ndef lazy():\n    import noisefx.paths  # lazy: a reason\n\n\n"
        "def eager():\n    from noisefx import paths\n")
    assert max(functions(tmp_path))[0] == MAX_LINES + 1
    assert unmarked_imports(tmp_path) == ["long.py:69 from noisefx import paths"]


def test_no_argparse_namespace_below_the_command_line() -> None:
    """Benchmarks take typed options (noisefx.study.options); only noisefx.cli parses."""
    found = []
    for path in sorted(APP.rglob("*.py")):
        if path.relative_to(APP).parts[0] == "cli":
            continue
        tree = ast.parse(path.read_text(encoding="utf-8"))
        found += [f"{path.relative_to(APP)}:{node.lineno}" for node in ast.walk(tree)
                  if isinstance(node, ast.Attribute) and node.attr == "Namespace"]
    assert found == []
