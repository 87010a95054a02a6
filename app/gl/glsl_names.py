"""The names a GLSL text defines at file scope: functions, variables (``const``, ``uniform``,
plain globals), interface blocks and macros. Plain string work, no GL: a small tokenizer over
the code (comments dropped), enough for the project's library style; used to prefix the helpers
of :func:`noisefx.noise.glsl` exports and by the tests that check them."""

from __future__ import annotations

import re

from noisefx.gl.glsl_text import code_part

__all__ = ["defined_names"]

_TOKEN = re.compile(r"[A-Za-z_]\w*|\d[\w.]*|\S")
_IDENT = re.compile(r"^[A-Za-z_]\w*$")
_MACRO = re.compile(r"^\s*#\s*define\s+([A-Za-z_]\w*)")
def defined_names(text: str) -> dict[str, str]:
    """File-scope name -> kind ("function", "const", "uniform", "global", "block" or "macro"),
    in order of first definition (overloads and prototypes count once)."""
    names: dict[str, str] = {}
    code: list[str] = []
    in_block = False
    for line in text.split("\n"):
        part, starts_in_block, in_block = code_part(line, in_block)
        macro = None if starts_in_block else _MACRO.match(part)
        if macro:
            names.setdefault(macro.group(1), "macro")
        elif starts_in_block or not part.lstrip().startswith("#"):
            code.append(part)
    for head in _statements(_TOKEN.findall("\n".join(code))):
        for name, kind in _declared(head):
            names.setdefault(name, kind)
    return names


def _statements(tokens: list[str]) -> list[list[str]]:
    """The file-scope statements' tokens: up to ``;`` or a function / block body's ``{``
    (bodies skipped)."""
    heads: list[list[str]] = []
    current: list[str] = []
    braces = parens = 0
    for token in tokens:
        if braces:
            braces += {"{": 1, "}": -1}.get(token, 0)
            continue
        if token == "{" and parens == 0:
            if current:
                heads.append(current)
            current, braces = [], 1
        elif token == ";" and parens == 0:
            if current:
                heads.append(current)
            current = []
        else:
            parens += {"(": 1, "[": 1, ")": -1, "]": -1}.get(token, 0)
            current.append(token)
    return heads


def _declared(head: list[str]) -> list[tuple[str, str]]:
    """What one statement head declares."""
    tokens = list(head)
    if tokens[:2] == ["layout", "("]:             # layout(...) qualifiers
        depth, at = 0, 1
        for at in range(1, len(tokens)):
            depth += {"(": 1, ")": -1}.get(tokens[at], 0)
            if depth == 0:
                break
        tokens = tokens[at + 1:]
    if not tokens or tokens[0] == "precision":
        return []
    kind = "uniform" if "uniform" in tokens[:3] else "const" if "const" in tokens[:3] \
        else "global"
    first_paren = tokens.index("(") if "(" in tokens else len(tokens)
    first_eq = tokens.index("=") if "=" in tokens else len(tokens)
    if first_paren < first_eq and first_paren > 0 and _IDENT.match(tokens[first_paren - 1]):
        return [(tokens[first_paren - 1], "function")]
    if len(tokens) == 2 and tokens[0] in ("uniform", "buffer"):
        return [(tokens[1], "block")]            # `uniform Block` before its `{ ... };`
    return [(name, kind) for name in _declarators(tokens)]


def _declarators(tokens: list[str]) -> list[str]:
    """The variable names of ``type a [= x], b[2], ...``."""
    names: list[str] = []
    depth = 0
    expect_name = True          # the next identifier at depth 0 before '=' / '[' may be a name
    last: str | None = None
    for token in tokens:
        if token in "([":
            if depth == 0 and last is not None and expect_name:
                names.append(last)
                expect_name = False
            depth += 1
        elif token in ")]":
            depth -= 1
        elif depth == 0 and token == "=":
            if expect_name and last is not None:
                names.append(last)
            expect_name = False
        elif depth == 0 and token == ",":
            if expect_name and last is not None:
                names.append(last)
            expect_name, last = True, None
        elif depth == 0 and _IDENT.match(token):
            last = token
    if expect_name and last is not None:
        names.append(last)
    return names
