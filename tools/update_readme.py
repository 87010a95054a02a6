"""Regenerate the generated blocks of README.md (scene-file reference, noise function table).

Usage: .venv/bin/python tools/update_readme.py   (tests/test_readme.py checks they are current)
"""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from noisefx.noise.registry import REGISTRY  # noqa: E402
from noisefx.scene.config import reference_markdown  # noqa: E402

START, END = "<!-- scene-reference:start -->", "<!-- scene-reference:end -->"


def noise_table() -> str:
    """Markdown table of the noise registry (name, input, output, parameters, doc)."""
    lines = ["| name | input | output | parameters | what |", "|---|---|---|---|---|"]
    outputs = {1: "float", 3: "vec3", 4: "vec4"}
    for name, fn in REGISTRY.items():
        params = ", ".join(sorted(fn.params)) or "-"
        lines.append(f"| `{name}` | vec{fn.dim} | {outputs.get(fn.out, fn.out)} | {params} | "
                     f"{fn.doc} |")
    return "\n".join(lines)


BLOCKS = {"scene-reference": lambda: reference_markdown().strip(),
          "noise-functions": noise_table}


def markers(block: str) -> tuple[str, str]:
    return f"<!-- {block}:start -->", f"<!-- {block}:end -->"


def current(text: str, block: str) -> str:
    """The text between a block's markers."""
    start, end = markers(block)
    if start not in text:
        raise SystemExit(f"README.md has no {start} marker")
    return text.split(start, 1)[1].split(end, 1)[0].strip()


def replace_blocks(text: str) -> str:
    for block, render in BLOCKS.items():
        start, end = markers(block)
        head, _, rest = text.partition(start)
        _, _, tail = rest.partition(end)
        if not rest:
            raise SystemExit(f"README.md has no {start} marker")
        text = f"{head}{start}\n{render()}\n{end}{tail}"
    return text


if __name__ == "__main__":
    readme = ROOT / "README.md"
    readme.write_text(replace_blocks(readme.read_text()))
    print("README.md: generated blocks regenerated")
