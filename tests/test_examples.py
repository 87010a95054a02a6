"""The scripts in examples/ run as a user runs them (a subprocess, from another folder) and do
what they say."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np

import noisefx
from tests.scenes import ROOT, read_png

EXAMPLES = ROOT / "examples"


def test_contact_sheet_tiles_the_frames_render_returns(tmp_path: Path) -> None:
    run = subprocess.run([sys.executable, str(EXAMPLES / "contact_sheet.py"), "fire_campfire",
                          "sheet.png"], capture_output=True, text=True, cwd=tmp_path,
                         timeout=120)
    assert run.returncode == 0, run.stderr
    assert "8 frames 160x90" in run.stdout and "wrote sheet.png (646x182)" in run.stdout
    sheet = read_png(tmp_path / "sheet.png")
    assert sheet.shape == (182, 646, 3)
    # tile (row 1, column 2) is frame 6 * 8 = 48
    np.testing.assert_array_equal(sheet[92:182, 324:484],
                                  noisefx.render("fire_campfire", 48, size=(160, 90)))
    assert not sheet[:, 160:162].any()                # the gap between tiles stays black


def test_noise_in_your_shader_matches_the_twin(tmp_path: Path) -> None:
    """The example of docs/noise.md: its own program with noisefx.noise.glsl, within 2e-5 of
    the float64 twin (it exits 1 above)."""
    run = subprocess.run([sys.executable, str(EXAMPLES / "noise_in_your_shader.py")],
                         capture_output=True, text=True, cwd=tmp_path, timeout=120)
    assert run.returncode == 0, run.stdout + run.stderr
    assert "simplex3 256x128 (seed 7)" in run.stdout and "max |GPU - float64| = " in run.stdout
