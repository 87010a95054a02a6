"""The state key covers the code a simulation runs: every module the scene host can import and
every shader (tested on a copy of the package, installed as a wheel lays it out, with one shader
or one module changed), the pass plugins' modules, and the GL renderer and version."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Any

import grimp
import pytest

from noisefx.paths import GLSL_ROOT
from noisefx.scene import state_store
from noisefx.scene.loader import load_scene
from noisefx.scene.registry import ENV_MODULES

PACKAGE = Path(state_store.__file__).resolve().parents[1]
EDITS = {"shader": "glsl/particles/step.vert", "include": "glsl/lib/noise/simplex3d.glsl",
         "module": "effects/particles/particles.py", "paths": "paths.py"}

# Run in the copy: the key as it is, then with each file of EDITS changed (one at a time).
PROBE = """
import json, sys
from pathlib import Path
import noisefx
from noisefx.scene import state_store
from noisefx.scene.loader import load_scene
package = Path(noisefx.__file__).resolve().parent
assert package == Path(sys.argv[1]).resolve(), package
config = load_scene("particles")
keys = {"base": state_store.scene_key(config, "r")}
for name, rel in json.loads(sys.argv[2]).items():
    path = package / rel
    text = path.read_bytes()
    path.write_bytes(text + b"\\n")
    state_store.clear_code_digest()
    keys[name] = state_store.scene_key(config, "r")
    path.write_bytes(text)
state_store.clear_code_digest()
keys["restored"] = state_store.scene_key(config, "r")
print(json.dumps(keys))
"""


@pytest.fixture(scope="module")
def copied_keys(tmp_path_factory: pytest.TempPathFactory) -> dict[str, str]:
    """The particles scene's key in a copy of the package (``site/noisefx`` with ``glsl/`` and
    ``assets/`` inside, as a wheel installs it), as it is and with each of :data:`EDITS`."""
    site = tmp_path_factory.mktemp("site")
    skip = shutil.ignore_patterns("__pycache__")
    shutil.copytree(PACKAGE, site / "noisefx", ignore=skip)
    shutil.copytree(GLSL_ROOT, site / "noisefx" / "glsl", ignore=skip)
    shutil.copytree(PACKAGE.parent / "assets", site / "noisefx" / "assets", ignore=skip)
    env = {k: v for k, v in os.environ.items() if k != ENV_MODULES}
    env["PYTHONPATH"] = str(site)
    probe = site.parent / f"{site.name}_probe.py"
    probe.write_text(PROBE)
    done = subprocess.run([sys.executable, str(probe), str(site / "noisefx"), json.dumps(EDITS)],
                          capture_output=True, text=True, env=env, cwd=site, timeout=120)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


def test_a_copy_of_the_package_has_the_checkouts_key(copied_keys: dict[str, str],
                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(ENV_MODULES, raising=False)
    assert copied_keys["base"] == copied_keys["restored"]
    assert copied_keys["base"] == state_store.scene_key(load_scene("particles"), "r")


@pytest.mark.parametrize("edit", list(EDITS))
def test_changing_a_shader_or_a_module_changes_the_key(edit: str,
                                                       copied_keys: dict[str, str]) -> None:
    assert copied_keys[edit] != copied_keys["base"], EDITS[edit]
    assert len({copied_keys[e] for e in EDITS}) == len(EDITS)


def _module_file(name: str) -> Path:
    rel = Path(*name.split(".")[1:])
    folder = PACKAGE / rel
    return (folder / "__init__.py") if folder.is_dir() else folder.with_suffix(".py")


def test_the_digest_covers_every_module_the_host_imports_and_every_shader() -> None:
    covered = {path.resolve() for _, path in state_store.code_files("")}
    shaders = {p.resolve() for p in GLSL_ROOT.rglob("*") if p.is_file()}
    assert shaders and not shaders - covered
    graph = grimp.build_graph("noisefx")
    reached = {"noisefx", "noisefx.scene.host",
               *graph.find_upstream_modules("noisefx.scene.host")}
    assert {_module_file(m).resolve() for m in reached} - covered == set()
    # the noise families are imported by name: covered like every module below the uses
    families = {p.resolve() for p in (PACKAGE / "noise").glob("*.py")}
    assert not families - covered


def test_only_the_uses_above_the_scene_are_left_out() -> None:
    """What the digest skips: the CLI, capture, demo, analysis, testing and ``__main__``."""
    covered = {path.resolve() for _, path in state_store.code_files("")}
    skipped = {p.relative_to(PACKAGE) for p in PACKAGE.rglob("*.py")
               if p.resolve() not in covered and "__pycache__" not in p.parts}
    assert {p.parts[0] for p in skipped} == {"cli", "capture", "demo", "analysis", "testing",
                                             "__main__.py"}
    assert Path("study/tuning.py") not in skipped and Path("paths.py") not in skipped


def test_the_key_changes_with_the_code_digest(monkeypatch: pytest.MonkeyPatch) -> None:
    config = load_scene("particles")
    key = state_store.scene_key(config, "r")
    monkeypatch.setattr(state_store, "code_digest", lambda: "0" * 64)
    assert state_store.scene_key(config, "r") != key


def test_a_pass_plugins_module_counts(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A pass from ``NOISEFX_PASS_MODULES`` runs code outside the package: its module's bytes
    are in the digest too."""
    (tmp_path / "my_passes.py").write_text("SPECS = ()\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.delenv(ENV_MODULES, raising=False)
    plain = state_store.code_digest()
    monkeypatch.setenv(ENV_MODULES, "my_passes")
    with_plugin = state_store.code_digest()
    (tmp_path / "my_passes.py").write_text("SPECS = ()  # changed\n")
    state_store.clear_code_digest()
    changed = state_store.code_digest()
    assert len({plain, with_plugin, changed}) == 3
    assert (tmp_path / "my_passes.py").resolve() in {p.resolve() for _, p in
                                                      state_store.code_files("my_passes")}


RENDERERS = ["llvmpipe (LLVM 15.0.6, 256 bits) | 4.5 (Core Profile) Mesa 23.2.1",
             "llvmpipe (LLVM 15.0.6, 256 bits) | 4.5 (Core Profile) Mesa 24.0.0",
             "NVIDIA H100 | 4.6.0 NVIDIA 550.54"]


def test_the_key_changes_with_the_renderer_and_its_version() -> None:
    config = load_scene("particles")
    assert len({state_store.scene_key(config, r) for r in RENDERERS}) == len(RENDERERS)


def _snapshot() -> list[Any]:
    return [(b"\x01" * 64, b"\x02" * 32)]


def test_a_snapshot_of_another_renderer_is_not_loaded(tmp_path: Path) -> None:
    config = load_scene("particles")
    state_store.open_store(tmp_path, config, RENDERERS[0]).save(3, _snapshot())
    same = state_store.open_store(tmp_path, config, RENDERERS[0]).load_best(0, 5)
    assert same == (3, _snapshot())
    for renderer in RENDERERS[1:]:
        assert state_store.open_store(tmp_path, config, renderer).load_best(0, 5) is None
