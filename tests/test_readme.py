"""The README's generated parts stay true."""

from __future__ import annotations

from pathlib import Path

from app.scene.config import reference_markdown
from tools.update_readme import END, START

README = (Path(__file__).resolve().parents[1] / "README.md").read_text()


def test_scene_reference_is_current() -> None:
    block = README.split(START, 1)[1].split(END, 1)[0].strip()
    assert block == reference_markdown().strip(), "run tools/update_readme.py"


def test_two_commands_come_first() -> None:
    first_block = README.split("```sh", 1)[1].split("```", 1)[0]
    assert "tools/run" in first_block and "tools/test" in first_block
