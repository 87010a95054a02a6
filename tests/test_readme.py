"""The README's generated parts stay true."""

from __future__ import annotations

from pathlib import Path

import pytest

from tools.update_readme import BLOCKS, current

README = (Path(__file__).resolve().parents[1] / "README.md").read_text()


@pytest.mark.parametrize("block", sorted(BLOCKS))
def test_generated_blocks_are_current(block: str) -> None:
    assert current(README, block) == BLOCKS[block]().strip(), "run tools/update_readme.py"


def test_two_commands_come_first() -> None:
    first_block = README.split("```sh", 1)[1].split("```", 1)[0]
    assert "tools/run" in first_block and "tools/test" in first_block
