"""The sdist holds what its own tests need and builds a non-editable install that carries its
shaders, scenes and images (glsl/ and assets/ ship, the README gallery does not); the wheel
holds exactly the package noisefx (from app/, glsl/ and assets/), py.typed and its metadata."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import tarfile
import zipfile
from pathlib import Path

from tests.scenes import ROOT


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


# what the unpacked sdist runs of its own suite: a golden (tests/golden and the plugin), the
# golden rules against mutated copies of a shader, and the renderer on a test scene
SDIST_TESTS = ("tests/test_sky.py", "tests/test_golden_harness.py", "tests/test_render_api.py")


def build_sdist(src: Path, dist: Path) -> Path:
    """The sdist of the checkout copy ``src`` (setuptools' PEP 517 hook, no isolation)."""
    made = subprocess.run([sys.executable, "-c", "import sys; from setuptools import "
                           "build_meta; print(build_meta.build_sdist(sys.argv[1]))", str(dist)],
                          capture_output=True, text=True, timeout=300, cwd=src)
    assert made.returncode == 0, made.stderr
    return dist / made.stdout.strip().splitlines()[-1]


def test_the_sdist_installs_renders_from_elsewhere_and_passes_its_tests(tmp_path: Path) -> None:
    """sdist -> a non-editable install built from it -> capture and ``noisefx.render`` from
    another folder agree; the licence is in the metadata; the unpacked sdist holds what its
    tests need (goldens, test scenes, test shaders) and passes :data:`SDIST_TESTS`."""
    target, work = tmp_path / "site", tmp_path / "elsewhere"
    work.mkdir()
    sdist = build_sdist(source_copy(tmp_path), tmp_path / "dist")
    with tarfile.open(sdist) as tar:
        tar.extractall(tmp_path / "unpacked", filter="data")
    unpacked = tmp_path / "unpacked" / sdist.name.removesuffix(".tar.gz")
    for need in ("LICENSE", "CITATION.cff", "CHANGELOG.md", "tests/golden/sky.png",
                 "tests/scenes/particles_tiny.toml", "tests/glsl", "docs/api.md", "examples"):
        assert (unpacked / need).exists(), f"{need} missing from the sdist"
    # a real build of the distribution from the sdist (no deps: the test venv has them)
    build = subprocess.run(
        [sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--no-build-isolation",
         "--target", str(target), str(sdist)],
        capture_output=True, text=True, timeout=300, cwd=work)
    assert build.returncode == 0, build.stderr
    assert (target / "noisefx/glsl/sky/sky.frag").is_file()
    assert (target / "noisefx/assets/scenes/sky.toml").is_file()
    assert not (target / "noisefx/assets/gallery").exists()     # the README's images stay out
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
    script = ("import importlib.metadata as m, numpy as np, noisefx; from PIL import Image; "
              "a = noisefx.render('sky', 0, size=(64, 36)); "
              "b = np.asarray(Image.open('frames/frame_00000.png').convert('RGB')); "
              "print(a.shape, a.dtype, np.array_equal(a, b), "
              "m.metadata('noisefx')['License-Expression'])")
    api = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         env=env, cwd=work, timeout=120)
    assert api.stdout.split() == ["(36,", "64,", "3)", "uint8", "True", "MIT"], api.stderr
    tests = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                            "-p", "no:xdist", *SDIST_TESTS], capture_output=True, text=True,
                           env=env, cwd=unpacked, timeout=300)
    assert tests.returncode == 0, tests.stdout[-3000:] + tests.stderr[-2000:]
    assert re.search(r"\d+ passed", tests.stdout), tests.stdout[-2000:]
    assert str(target) in subprocess.run(
        [sys.executable, "-c", "import noisefx.testing.plugin as p; print(p.__file__)"],
        capture_output=True, text=True, env=env, cwd=unpacked).stdout   # the installed plugin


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
    every asset of assets/ but the gallery (as noisefx/assets), py.typed; the console script,
    the pytest plugin and the licence are declared."""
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
        metadata = wheel.read(next(n for n in info if n.endswith("/METADATA"))).decode()
    tops = {n.split("/", 1)[0] for n in names}
    dist_info = {t for t in tops if t != "noisefx"}
    assert len(dist_info) == 1 and re.fullmatch(r"noisefx-[^/-]+\.dist-info",
                                                dist_info.pop()), tops
    assert "noisefx" in tops and not {"app", "tests", "tools", "glsl", "assets"} & tops
    expected = {f"noisefx/{p}" for p in _tracked("app") if p.endswith(".py")}
    expected |= {f"noisefx/glsl/{p}" for p in _tracked("glsl")}
    expected |= {f"noisefx/assets/{p}" for p in _tracked("assets")
                 if not p.startswith("gallery/")}      # the README's images are not shipped
    expected.add("noisefx/py.typed")
    # the listing is not vacuous: it holds a module, a shader and a scene we know of
    assert {"noisefx/cli/main.py", "noisefx/glsl/sky/sky.frag",
            "noisefx/assets/scenes/sky.toml"} <= expected
    shipped = {n for n in names if n.startswith("noisefx/")}
    assert sorted(expected - shipped) == [], "missing from the wheel"
    assert sorted(shipped - expected) == [], "in the wheel but not in app/, glsl/ or assets/"
    assert "noisefx = noisefx.cli.main:main" in entry_points.decode()
    assert "[pytest11]\nnoisefx = noisefx.testing.plugin" in entry_points.decode()
    assert any(n.endswith(".dist-info/licenses/LICENSE") for n in info), info
    assert "License-Expression: MIT" in metadata
