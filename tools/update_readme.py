"""Regenerate the generated blocks of README.md (the scene-file reference).

Usage: .venv/bin/python tools/update_readme.py   (tests/test_readme.py checks they are current)
"""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from app.scene.config import reference_markdown  # noqa: E402

START, END = "<!-- scene-reference:start -->", "<!-- scene-reference:end -->"


def render_block() -> str:
    return f"{START}\n{reference_markdown().strip()}\n{END}"


def replace_block(text: str) -> str:
    head, _, rest = text.partition(START)
    _, _, tail = rest.partition(END)
    if not rest:
        raise SystemExit(f"README.md has no {START} marker")
    return head + render_block() + tail


if __name__ == "__main__":
    readme = ROOT / "README.md"
    readme.write_text(replace_block(readme.read_text()))
    print("README.md: scene reference regenerated")
