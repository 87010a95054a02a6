"""A non-editable install carries its shaders, scenes and images (glsl/ and assets/ ship)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from tests.scenes import ROOT, read_png


def test_non_editable_install_captures_from_elsewhere(tmp_path: Path) -> None:
    target, work = tmp_path / "site", tmp_path / "elsewhere"
    work.mkdir()
    # a real build of the distribution (no deps: the test venv already has them)
    build = subprocess.run(
        [sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--no-build-isolation",
         "--target", str(target), str(ROOT)],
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
