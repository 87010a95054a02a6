"""The public API is small, typed and documented: every name in ``__all__`` of ``noisefx``,
``noisefx.noise`` and ``noisefx.testing`` resolves and has a docstring, docs/api.md lists
each, the package is marked typed, and ``import noisefx`` stays cheap (no GL, no moderngl)."""

from __future__ import annotations

import importlib
import subprocess
import sys

from tools import api_docs
from tools.update_docs import DOCS


def test_every_public_name_has_a_docstring() -> None:
    assert api_docs.undocumented() == []


def test_the_doc_check_can_fail(monkeypatch) -> None:
    """A public function without a docstring is named (the check is not vacuous)."""
    noisefx = importlib.import_module("noisefx")

    def bare(x: int) -> int:
        return x

    monkeypatch.setattr(noisefx, "bare", bare, raising=False)
    monkeypatch.setattr(noisefx, "__all__", [*noisefx.__all__, "bare"])
    assert api_docs.undocumented() == ["noisefx.bare"]


def test_api_page_lists_every_public_name() -> None:
    page = (DOCS / "api.md").read_text()
    names = [f"{e.module}.{e.name}" for e in api_docs.entries() if e.name]
    assert len(names) > 20
    missing = [n for n in names if f"`{n}" not in page]
    assert missing == []


def test_public_modules_are_typed_and_list_their_names() -> None:
    for module_name in api_docs.PUBLIC:
        module = importlib.import_module(module_name)
        assert len(set(module.__all__)) == len(module.__all__), module_name
        for name in module.__all__:
            assert hasattr(module, name), f"{module_name}.{name}"
    assert (importlib.import_module("noisefx").__file__ or "").endswith("__init__.py")
    from noisefx import paths
    assert (paths.Path(paths.__file__).parent / "py.typed").is_file()


def test_import_noisefx_loads_no_gl() -> None:
    """pytest autoloads the plugin (and so ``noisefx``) in every session where noisefx is
    installed: neither may pull in moderngl or the renderer."""
    code = ("import sys, noisefx, noisefx.testing.plugin; "
            "print(sorted(m for m in ('moderngl', 'noisefx.scene', 'noisefx.capture') "
            "if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "[]"
