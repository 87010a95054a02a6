"""A non-editable install carries its shaders, scenes and images (glsl/ and assets/ ship), and
the wheel holds exactly the package noisefx (from app/, glsl/ and assets/) and its metadata."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

from tests.scenes import ROOT, read_png


def source_copy(tmp_path: Path) -> Path:
    """The checkout's files as a clean clone has them (git's list where there is one), copied
    to ``tmp_path/src``: builds run there, so a stale ``build/`` folder in the checkout cannot
    leak old files into the distribution and nothing is written into the checkout."""
    src = tmp_path / "src"
    listed = subprocess.run(["git", "ls-files", "-z", "--cached", "--others",
                             "--exclude-standard"], cwd=ROOT, capture_output=True)
    if listed.returncode == 0 and listed.stdout:
        names = [n for n in listed.stdout.decode().split("\0") if n]
    else:
        skip = {".git", ".venv", "build", "dist", "out"}
        names = [str(p.relative_to(ROOT)) for p in ROOT.rglob("*") if p.is_file()
                 and not skip & set(p.relative_to(ROOT).parts)]
    for name in names:
        if (ROOT / name).is_file():
            (src / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / name, src / name)
    return src


def test_non_editable_install_captures_from_elsewhere(tmp_path: Path) -> None:
    target, work = tmp_path / "site", tmp_path / "elsewhere"
    work.mkdir()
    # a real build of the distribution (no deps: the test venv already has them)
    build = subprocess.run(
        [sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--no-build-isolation",
         "--target", str(target), str(source_copy(tmp_path))],
        capture_output=True, text=True, timeout=300, cwd=work)
    assert build.returncode == 0, build.stderr
    assert (target / "noisefx/glsl/sky/sky.frag").is_file()
    assert (target / "noisefx/assets/scenes/sky.toml").is_file()
    assert not (target / "app").exists()         # no top-level `app` package is installed
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(target)
    where = subprocess.run([sys.executable, "-c", "import noisefx; print(noisefx.__file__)"],
                           capture_output=True, text=True, env=env, cwd=work)
    assert Path(where.stdout.strip()).is_relative_to(target)  # not the checkout
    old = subprocess.run([sys.executable, "-c", "import app"], capture_output=True, text=True,
                         env=env, cwd=work)
    assert old.returncode != 0 and "No module named 'app'" in old.stderr
    run = subprocess.run([sys.executable, "-m", "noisefx", "capture", "sky", "--size", "64x36",
                          "--out", "frames"], capture_output=True, text=True, env=env,
                         cwd=work, timeout=120)
    assert run.returncode == 0, run.stderr
    assert read_png(work / "frames/frame_00000.png").shape == (36, 64, 3)


def _tracked(folder: str) -> list[str]:
    """The files under ``folder`` of the checkout (git's list where there is one, so stray
    build or editor files do not count), as paths relative to it."""
    base = ROOT / folder
    listed = subprocess.run(["git", "ls-files", "-z", "--cached", "--others",
                             "--exclude-standard", folder], cwd=ROOT, capture_output=True)
    if listed.returncode == 0 and listed.stdout:
        names = [n for n in listed.stdout.decode().split("\0") if n]
        return sorted(str(Path(n).relative_to(folder)) for n in names)
    return sorted(str(p.relative_to(base)) for p in base.rglob("*")
                  if p.is_file() and "__pycache__" not in p.parts)


def test_wheel_holds_exactly_the_package_its_shaders_and_assets(tmp_path: Path) -> None:
    """The wheel (pip wheel, no build isolation) has only ``noisefx/`` and its
    ``noisefx-*.dist-info/`` at the top (no ``app/``, ``tests/`` or ``tools/``), and under
    ``noisefx/`` exactly every module of app/, every shader of glsl/ (as noisefx/glsl) and
    every asset of assets/ (as noisefx/assets); the console script is declared."""
    build = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "--no-build-isolation",
         "-w", str(tmp_path), str(source_copy(tmp_path))], capture_output=True, text=True,
        timeout=300,
        cwd=tmp_path)
    assert build.returncode == 0, build.stderr
    wheels = list(tmp_path.glob("noisefx-*.whl"))
    assert len(wheels) == 1, wheels
    with zipfile.ZipFile(wheels[0]) as wheel:
        names = [n for n in wheel.namelist() if not n.endswith("/")]
        info = [n for n in names if n.split("/", 1)[0].endswith(".dist-info")]
        entry_points = wheel.read(next(n for n in info if n.endswith("/entry_points.txt")))
    tops = {n.split("/", 1)[0] for n in names}
    dist_info = {t for t in tops if t != "noisefx"}
    assert len(dist_info) == 1 and re.fullmatch(r"noisefx-[^/-]+\.dist-info",
                                                dist_info.pop()), tops
    assert "noisefx" in tops and not {"app", "tests", "tools", "glsl", "assets"} & tops
    expected = {f"noisefx/{p}" for p in _tracked("app") if p.endswith(".py")}
    expected |= {f"noisefx/glsl/{p}" for p in _tracked("glsl")}
    expected |= {f"noisefx/assets/{p}" for p in _tracked("assets")}
    # the listing is not vacuous: it holds a module, a shader and a scene we know of
    assert {"noisefx/cli/main.py", "noisefx/glsl/sky/sky.frag",
            "noisefx/assets/scenes/sky.toml"} <= expected
    shipped = {n for n in names if n.startswith("noisefx/")}
    assert sorted(expected - shipped) == [], "missing from the wheel"
    assert sorted(shipped - expected) == [], "in the wheel but not in app/, glsl/ or assets/"
    assert "noisefx = noisefx.cli.main:main" in entry_points.decode()
