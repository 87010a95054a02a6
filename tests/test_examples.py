"""The scripts in examples/ run (each in its own process, from another folder) and succeed:
what docs/noise.md shows works as shown."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = sorted((Path(__file__).resolve().parents[1] / "examples").glob("*.py"))
PRINTS = {"noise_in_your_shader.py": "max |GPU - float64| = "}   # what each must report


def test_every_example_is_checked() -> None:
    assert EXAMPLES and {p.name for p in EXAMPLES} == set(PRINTS)


@pytest.mark.parametrize("script", EXAMPLES, ids=lambda p: p.name)
def test_example_runs(script: Path, tmp_path: Path) -> None:
    done = subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0, done.stdout + done.stderr
    assert PRINTS[script.name] in done.stdout, done.stdout
