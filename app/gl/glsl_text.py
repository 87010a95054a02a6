"""What the GLSL loader's parts share: the error every part raises (naming ``file:line``),
define values and their ``#define`` lines, logical lines (backslash continuations joined) and
comment stripping. Plain string work, no GL."""

from __future__ import annotations

import re
from collections.abc import Sequence

Define = str | int | float | bool
NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


class ShaderError(Exception):
    """A shader could not be preprocessed or compiled; the message names file:line."""

    def __init__(self, message: str, file: str | None = None, line: int | None = None,
                 source_line: str | None = None) -> None:
        self.file, self.line, self.source_line = file, line, source_line
        where = f"{file}:{line}: " if file and line else (f"{file}: " if file else "")
        text = f"{where}{message}"
        if source_line is not None:
            text += f"\n    {source_line.strip()}"
        super().__init__(text)


def format_define(name: str, value: Define) -> str:
    """``#define NAME VALUE``; bools become 1/0, ``True``-only flags may pass ``True``."""
    if not NAME.match(name):
        raise ShaderError(f"invalid define name {name!r}")
    if isinstance(value, bool):
        value = int(value)
    text = str(value)
    if "\n" in text:
        raise ShaderError(f"define {name} has a newline in its value")
    return f"#define {name} {text}"


def logical_line(lines: Sequence[str], at: int) -> tuple[str, int]:
    """The line at ``at`` joined with the lines its trailing backslashes continue onto, and
    the index after it."""
    text = lines[at]
    at += 1
    while text.endswith("\\") and at < len(lines):
        text = text[:-1] + lines[at]
        at += 1
    return text, at


def code_part(text: str, in_block: bool) -> tuple[str, bool, bool]:
    """``text`` without its comments (each replaced by a space), whether it starts inside a
    block comment, and whether it ends inside one."""
    starts_in_block = in_block
    out: list[str] = []
    i = 0
    while i < len(text):
        if in_block:
            close = text.find("*/", i)
            if close < 0:
                return "".join(out), starts_in_block, True
            in_block, i = False, close + 2
            out.append(" ")
        elif text.startswith("//", i):
            break
        elif text.startswith("/*", i):
            in_block, i = True, i + 2
        else:
            out.append(text[i])
            i += 1
    return "".join(out), starts_in_block, in_block


def strip_comment(text: str) -> str:
    return code_part(text, False)[0].strip()
