"""GLSL loader: ``#include`` resolution, define injection, ``#line`` mapping, program cache.

Preprocessing is plain string work (testable without a GPU):

* ``#include "lib/x.glsl"`` is resolved relative to the glsl root; each file is pasted at most once
  per program stage (include-once, like ``#pragma once``); nested includes work; a cycle is an
  error naming the chain.
* Defines are inserted right after ``#version``.
* Conditionals (``#if``, ``#ifdef``, ``#ifndef``, ``#elif``, ``#else``, ``#endif``) decide which
  ``#include`` lines are followed: the loader evaluates them with the defines it knows (the
  injected ones and the ``#define`` / ``#undef`` lines of the branches taken so far, in source
  order, as the driver's preprocessor will see them) and pastes an include only in a taken
  branch; an include in an untaken branch becomes a comment naming the file (without the
  ``#include`` text, which moderngl would try to resolve even in a comment) and does not count
  for include-once. Everything else passes through unchanged (the driver evaluates the same
  conditionals again). An unbalanced ``#if`` / ``#endif``, an ``#elif`` / ``#else`` after
  ``#else``, a malformed expression and an ``#error`` in a taken branch are a
  :class:`ShaderError` naming ``file:line``; so is an include whose branch depends on what the
  loader cannot know (a name never defined, a driver macro such as ``GL_ARB_...`` or
  ``__LINE__``, a function-like macro). A condition no include depends on may use those: the
  driver decides it.
* Lines ending in a backslash are joined (GLSL 4.10 has no line continuation; 4.20 added it):
  the joined line is emitted once, followed by blank lines for the lines it swallowed, so
  every later line keeps its number. Multi-line macros work on every driver.
* ``#line L N`` is emitted before and after every included file, so the driver reports
  ``N:L`` where N indexes :attr:`Preprocessed.files`. :func:`map_driver_log` turns that back into
  ``file:line`` and :class:`ShaderCache` re-raises driver errors as :class:`ShaderError`.

GLSL >= 3.30 semantics are assumed: ``#line L`` makes the *next* line number L. Mesa sometimes
reports source number 0 for errors inside an included file, so the file index is also encoded in
the line number (``index * LINE_STRIDE + line``); the mapping trusts that over the source number.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from noisefx import paths

Define = str | int | float | bool
LINE_STRIDE = 10000  # lines per file in the encoded #line numbers; files must be shorter
_VERSION = re.compile(r"^\s*#\s*version\b")
_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
# Mesa: "0:12(5): error: ..."   NVIDIA: "0(12) : error C1008: ..."   AMD: "ERROR: 0:12: ..."
_LOG_LOCATIONS = (
    re.compile(r"(?P<src>\d+):(?P<line>\d+)\(\d+\)"),
    re.compile(r"(?P<src>\d+)\((?P<line>\d+)\)"),
    re.compile(r"ERROR:\s*(?P<src>\d+):(?P<line>\d+)"),
)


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


@dataclass(frozen=True)
class Preprocessed:
    """A stage's final source and the file table its ``#line`` directives refer to."""

    source: str
    files: tuple[str, ...]  # index = GLSL source-string number

    def origin(self, file_index: int, line: int) -> tuple[str, int]:
        """The original (file, line) for a driver-reported source number and line."""
        if line >= LINE_STRIDE:
            file_index, line = divmod(line, LINE_STRIDE)
        if 0 <= file_index < len(self.files):
            return self.files[file_index], line
        return f"<source {file_index}>", line


def format_define(name: str, value: Define) -> str:
    """``#define NAME VALUE``; bools become 1/0, ``True``-only flags may pass ``True``."""
    if not _NAME.match(name):
        raise ShaderError(f"invalid define name {name!r}")
    if isinstance(value, bool):
        value = int(value)
    text = str(value)
    if "\n" in text:
        raise ShaderError(f"define {name} has a newline in its value")
    return f"#define {name} {text}"


def preprocess(entry: str, defines: Mapping[str, Define] | None = None, *,
               root: Path | Sequence[Path] | None = None,
               read: Callable[[str], str] | None = None) -> Preprocessed:
    """Expand ``entry`` (a path relative to ``root``) into one compilable source string.

    ``read`` maps a relative path to its text (tests pass a dict lookup); by default files are read
    from ``root`` (default ``noisefx.paths.GLSL_ROOT``, read at call time; a sequence of folders is
    searched in order, each file taken from the first that has it). Raises
    :class:`ShaderError` for a missing file, a path leaving the root, a cycle, a missing
    ``#version``, a ``#version`` inside an included file, unbalanced or malformed conditionals,
    an ``#error`` in a taken branch and an include inside a condition the loader cannot
    evaluate (see the module docstring).
    """
    reader = read or _file_reader(root or paths.GLSL_ROOT)
    files: list[str] = []
    included: set[str] = set()
    out: list[str] = []
    macros = _Macros({key: _define_body(value) for key, value in (defines or {}).items()})

    def index_of(name: str) -> int:
        files.append(name)
        return len(files) - 1

    def expand(name: str, stack: tuple[str, ...], top: bool) -> None:
        idx = index_of(name)
        lines = _read(reader, name, stack).split("\n")
        if len(lines) >= LINE_STRIDE:
            raise ShaderError(f"file longer than {LINE_STRIDE - 1} lines", name)
        start = 0
        if top:
            version_at = _find_version(lines)
            if version_at is None:
                raise ShaderError("no #version directive before the first statement", name)
            out.extend(lines[: version_at + 1])
            for key, value in sorted((defines or {}).items()):
                out.append(format_define(key, value))
            out.append(_line_directive(version_at + 2, idx))
            macros.version(lines[version_at])
            start = version_at + 1
        branches = _Branches()
        in_block = False
        number = start
        while number < len(lines):
            first = number
            text, number = _logical_line(lines, number)
            joined = number - first - 1                    # physical lines swallowed
            line_no = first + 1
            code, starts_in_block, in_block = _code(text, in_block)
            directive = None if starts_in_block else _DIRECTIVE.match(code)
            if directive is None:
                out.append(text)
            else:
                word, rest = directive.group(1), directive.group(2).strip()
                where = (name, line_no, text)
                if word == "include":
                    handle_include(text, rest, where, branches, idx, stack)
                else:
                    if word in _CONDITIONALS:
                        branches.directive(word, rest, where, macros)
                    elif word in ("define", "undef"):
                        macros.directive(word, rest, where, branches.state)
                    elif word == "error" and branches.state is _LIVE:
                        raise ShaderError(f"#error {rest}", name, line_no, text)
                    elif word == "version" and not top:
                        raise ShaderError("#version in an included file", name, line_no, text)
                    out.append(text)
            out.extend([""] * joined)
        branches.close()

    def handle_include(text: str, rest: str, where: tuple[str, int, str],
                       branches: _Branches, idx: int, stack: tuple[str, ...]) -> None:
        name, number, _ = where
        match = _INCLUDE_TARGET.match(rest)
        if match is None:
            raise ShaderError('malformed #include: write #include "lib/file.glsl"',
                              name, number, text)
        state = branches.state
        if state is _DEAD:
            # no '#include "..."' text left behind: moderngl pastes its own includes for that
            # pattern anywhere in a source, comments too
            out.append(f"// not included (untaken branch): {match.group(1)}")
            return
        if state is not _LIVE:
            raise ShaderError(f"#include inside a condition the loader cannot evaluate "
                              f"({state.reason})", name, number, text)
        child = _normalize(match.group(1), name, number)
        if child in stack or child == name:
            chain = " -> ".join((*stack, name, child))
            raise ShaderError(f"include cycle: {chain}", name, number, text)
        if child not in included:
            included.add(child)
            out.append(_line_directive(1, len(files)))
            expand(child, (*stack, name), top=False)
        out.append(_line_directive(number + 1, idx))

    included.add(entry)
    expand(entry, (), top=True)
    return Preprocessed("\n".join(out), tuple(files))


# -- conditionals ---------------------------------------------------------------------------

_DIRECTIVE = re.compile(r"^\s*#\s*([A-Za-z_]\w*)(.*)$")
_INCLUDE_TARGET = re.compile(r'^"([^"]+)"$')
_CONDITIONALS = frozenset({"if", "ifdef", "ifndef", "elif", "else", "endif"})
_RESERVED = re.compile(r"^GL_|__")      # names a driver may define (GLSL reserves them)


@dataclass(frozen=True)
class Unknown:
    """A condition value the loader cannot know; ``reason`` says why (e.g. an undefined
    name). The third truth value of :class:`_Branches` besides True and False."""

    reason: str


Truth = bool | Unknown


@dataclass(frozen=True)
class _State:
    """Whether the current line is compiled: live, dead, or unknown (``reason``: why)."""

    kind: str
    reason: str = ""


_LIVE = _State("live")
_DEAD = _State("dead")


def _not(a: Truth) -> Truth:
    return a if isinstance(a, Unknown) else not a


def _and(a: Truth, b: Truth) -> Truth:
    if a is False or b is False:
        return False
    return a if isinstance(a, Unknown) else b


def _or(a: Truth, b: Truth) -> Truth:
    if a is True or b is True:
        return True
    return a if isinstance(a, Unknown) else b


@dataclass
class _Frame:
    """One open ``#if`` group: the state of its current branch, whether an earlier branch was
    taken, whether ``#else`` was seen, and where it opened (file, line, text)."""

    state: _State
    taken: Truth
    opened: tuple[str, int, str]
    seen_else: bool = False


class _Branches:
    """The conditional stack of one file (a group must close in the file that opens it)."""

    def __init__(self) -> None:
        self.frames: list[_Frame] = []

    @property
    def state(self) -> _State:
        """Dead if any open group's branch is dead, else unknown if any is, else live."""
        return _combined(self.frames)

    def directive(self, word: str, rest: str, where: tuple[str, int, str],
                  macros: _Macros) -> None:
        """Apply ``#word rest`` (one of :data:`_CONDITIONALS`) at ``where``."""
        file, line, text = where
        if word in ("if", "ifdef", "ifndef"):
            if self.state is _DEAD:                 # nested in a dead branch: not evaluated
                self.frames.append(_Frame(_DEAD, True, where))
                return
            cond = _condition(word, rest, where, macros)
            self.frames.append(_Frame(_branch(cond, where), cond, where))
            return
        if not self.frames:
            raise ShaderError(f"#{word} without #if", file, line, text)
        frame = self.frames[-1]
        if word == "endif":
            if _strip_comment(rest):
                raise ShaderError("#endif takes no expression", file, line, text)
            self.frames.pop()
            return
        if frame.seen_else:
            raise ShaderError(f"#{word} after #else", file, line, text)
        outer = _combined(self.frames[:-1])
        if word == "else":
            frame.seen_else = True
            cond: Truth = True
        elif frame.taken is True or outer is _DEAD:
            cond = False                            # not evaluated, as in C
        else:
            cond = _condition("elif", rest, where, macros)
        live = _and(_not(frame.taken), cond)
        frame.state = _DEAD if outer is _DEAD else _branch(live, where)
        frame.taken = _or(frame.taken, cond)

    def close(self) -> None:
        """End of the file: every group must be closed."""
        if self.frames:
            file, line, text = self.frames[-1].opened
            raise ShaderError("#if without #endif before the end of the file", file, line,
                              text)


def _combined(frames: Sequence[_Frame]) -> _State:
    unknown = None
    for frame in frames:
        if frame.state is _DEAD:
            return _DEAD
        if frame.state is not _LIVE and unknown is None:
            unknown = frame.state
    return unknown or _LIVE


def _branch(cond: Truth, where: tuple[str, int, str]) -> _State:
    if isinstance(cond, Unknown):
        return _State("unknown", f"{where[0]}:{where[1]}: {cond.reason}")
    return _LIVE if cond else _DEAD


def _condition(word: str, rest: str, where: tuple[str, int, str], macros: _Macros) -> Truth:
    """The truth of ``#word rest``; a malformed one is a :class:`ShaderError`."""
    file, line, text = where
    expr = _strip_comment(rest)
    if word in ("ifdef", "ifndef"):
        if not _NAME.match(expr):
            raise ShaderError(f"#{word} needs one name", file, line, text)
        defined = macros.defined(expr)
        return defined if word == "ifdef" else _not(defined)
    if not expr:
        raise ShaderError(f"#{word} without an expression", file, line, text)
    try:
        value = _Expression(expr, macros).value()
    except ValueError as exc:
        raise ShaderError(f"cannot evaluate #{word} {expr}: {exc}", file, line, text) from None
    return value if isinstance(value, Unknown) else value != 0


# -- the defines the loader knows, and #if expressions -------------------------------------

_FUNCTION = Unknown("a function-like macro")     # its value in an #if is not evaluated
_MACRO = re.compile(r"^([A-Za-z_]\w*)(\()?(.*)$")
_TOKEN = re.compile(r"\s*(?:(?P<int>0[xX][0-9A-Fa-f]+|\d+)[uU]?\b|(?P<name>[A-Za-z_]\w*)|"
                    r"(?P<op>&&|\|\||<<|>>|<=|>=|==|!=|[-+*/%()<>!~&|^?:,]))")
_MAX_EXPANSION = 64                              # nested macro expansions in one #if


def _define_body(value: Define) -> str:
    """The body text of an injected define, as :func:`format_define` writes it."""
    return str(int(value) if isinstance(value, bool) else value)


class _Macros:
    """The defines in force at a point of the final source: the injected ones, then each
    ``#define`` / ``#undef`` in a taken branch. Object-like ones map to their body; a
    function-like one, or one (un)defined under an unknown condition, to an :class:`Unknown`."""

    def __init__(self, injected: Mapping[str, str]) -> None:
        self.table: dict[str, str | Unknown] = dict(injected)

    def version(self, line: str) -> None:
        """``__VERSION__`` from the ``#version`` line (the one driver macro the loader knows)."""
        number = re.search(r"\d+", line)
        if number:
            self.table["__VERSION__"] = number.group(0)

    def defined(self, name: str) -> Truth:
        """Whether ``name`` is defined here (unknown for names the driver may define)."""
        if name in self.table:
            value = self.table[name]
            return value if isinstance(value, Unknown) and value is not _FUNCTION else True
        if _RESERVED.search(name):
            return Unknown(f"{name} is a name the driver may define")
        return False

    def directive(self, word: str, rest: str, where: tuple[str, int, str],
                  state: _State) -> None:
        """Apply ``#define`` / ``#undef`` ``rest`` in a branch in ``state``."""
        if state is _DEAD:
            return
        file, line, text = where
        match = _MACRO.match(rest)
        if match is None or (word == "undef" and (match.group(2) or match.group(3).strip())):
            raise ShaderError(f"malformed #{word}", file, line, text)
        name = match.group(1)
        if state is not _LIVE:
            self.table[name] = Unknown(f"{name} is (un)defined under the condition at "
                                       f"{state.reason}")
        elif word == "undef":
            self.table.pop(name, None)
        else:
            self.table[name] = _FUNCTION if match.group(2) else match.group(3).strip()


class _Expression:
    """An ``#if`` / ``#elif`` expression: C's integer preprocessor arithmetic over literals,
    ``defined NAME`` / ``defined(NAME)`` and object-like macros (expanded, not
    self-recursively). Names it cannot resolve evaluate to an :class:`Unknown`, which
    ``&&``, ``||`` and ``?:`` short-circuit like C; :meth:`value` raises ``ValueError`` for
    a malformed expression."""

    def __init__(self, text: str, macros: _Macros) -> None:
        self.macros = macros
        self.tokens = self._expand(self._defined(_tokenize(text)), frozenset(), 0)
        self.pos = 0

    def value(self) -> int | Unknown:
        result = self._ternary()
        if self.pos != len(self.tokens):
            raise ValueError(f"unexpected {self.tokens[self.pos]!r}")
        return result

    # -- tokens -------------------------------------------------------------------------------

    def _defined(self, tokens: list[Any]) -> list[Any]:
        out: list[Any] = []
        i = 0
        while i < len(tokens):
            if tokens[i] == ("name", "defined"):
                parens = i + 1 < len(tokens) and tokens[i + 1] == "("
                at = i + 2 if parens else i + 1
                if at >= len(tokens) or not isinstance(tokens[at], tuple):
                    raise ValueError("defined needs a name")
                if parens and (at + 1 >= len(tokens) or tokens[at + 1] != ")"):
                    raise ValueError("defined( needs its )")
                truth = self.macros.defined(tokens[at][1])
                out.append(truth if isinstance(truth, Unknown) else int(truth))
                i = at + 2 if parens else at + 1
                continue
            out.append(tokens[i])
            i += 1
        return out

    def _expand(self, tokens: list[Any], hidden: frozenset[str], depth: int) -> list[Any]:
        if depth > _MAX_EXPANSION:
            raise ValueError("macro expansion too deep")
        out: list[Any] = []
        i = 0
        while i < len(tokens):
            token = tokens[i]
            i += 1
            if not isinstance(token, tuple):
                out.append(token)
                continue
            name = token[1]
            body = self.macros.table.get(name)
            if body is _FUNCTION and i < len(tokens) and tokens[i] == "(":
                i = _after_arguments(tokens, i)     # F(...) is one unknown value
            if name in hidden:
                out.append(Unknown(f"{name} refers to itself"))
            elif isinstance(body, Unknown):
                out.append(Unknown(f"{name} is {body.reason}") if body is _FUNCTION else body)
            elif body is not None:
                try:
                    inner = _tokenize(body)
                except ValueError as exc:
                    raise ValueError(f"{name} = {body!r}: {exc}") from None
                out.extend(self._expand(inner, hidden | {name}, depth + 1))
            elif _RESERVED.search(name):
                out.append(Unknown(f"{name} is a name the driver may define"))
            else:
                out.append(Unknown(f"{name} is not defined (the loader knows the defines "
                                   "from Python and the #defines before this line)"))
        if not out:
            raise ValueError("nothing to evaluate")
        return out

    # -- grammar (C's precedence, lowest first) -----------------------------------------------

    def _peek(self) -> Any:
        return self.tokens[self.pos] if self.pos < len(self.tokens) else None

    def _take(self, op: str) -> bool:
        if self._peek() == op:
            self.pos += 1
            return True
        return False

    def _ternary(self) -> int | Unknown:
        cond = self._binary(0)
        if not self._take("?"):
            return cond
        yes = self._ternary()
        if not self._take(":"):
            raise ValueError("? without :")
        no = self._ternary()
        if isinstance(cond, Unknown):
            return no if no == yes else cond
        return yes if cond else no

    def _binary(self, level: int) -> int | Unknown:
        if level == len(_LEVELS):
            return self._unary()
        left = self._binary(level + 1)
        while isinstance(self._peek(), str) and self._peek() in _LEVELS[level]:
            op = self.tokens[self.pos]
            self.pos += 1
            right = self._binary(level + 1)
            left = _apply(op, left, right)
        return left

    def _unary(self) -> int | Unknown:
        token = self._peek()
        if token in ("-", "+", "!", "~"):
            self.pos += 1
            value = self._unary()
            if isinstance(value, Unknown):
                return value
            return {"-": -value, "+": value, "!": int(not value), "~": ~value}[token]
        if token == "(":
            self.pos += 1
            value = self._ternary()
            if not self._take(")"):
                raise ValueError("( without )")
            return value
        if isinstance(token, int | Unknown):
            self.pos += 1
            return token
        raise ValueError("expression ends early" if token is None else f"unexpected {token!r}")


def _after_arguments(tokens: list[Any], at: int) -> int:
    """The index after the parenthesised arguments that open at ``tokens[at]``."""
    depth = 0
    for i in range(at, len(tokens)):
        depth += {"(": 1, ")": -1}.get(tokens[i], 0) if isinstance(tokens[i], str) else 0
        if depth == 0:
            return i + 1
    raise ValueError("macro arguments without )")


_LEVELS = (("||",), ("&&",), ("|",), ("^",), ("&",), ("==", "!="), ("<", ">", "<=", ">="),
           ("<<", ">>"), ("+", "-"), ("*", "/", "%"))


def _apply(op: str, a: int | Unknown, b: int | Unknown) -> int | Unknown:
    if op == "&&":
        truth = _and(a if isinstance(a, Unknown) else a != 0,
                     b if isinstance(b, Unknown) else b != 0)
        return truth if isinstance(truth, Unknown) else int(truth)
    if op == "||":
        truth = _or(a if isinstance(a, Unknown) else a != 0,
                    b if isinstance(b, Unknown) else b != 0)
        return truth if isinstance(truth, Unknown) else int(truth)
    if isinstance(a, Unknown):
        return a
    if isinstance(b, Unknown):
        return b
    if op in ("/", "%"):
        if b == 0:
            raise ValueError("division by zero")
        quotient = abs(a) // abs(b) * (1 if (a < 0) == (b < 0) else -1)   # C: toward zero
        return quotient if op == "/" else a - b * quotient
    if op in ("<<", ">>") and b < 0:
        raise ValueError("negative shift")
    return int({"|": lambda: a | b, "^": lambda: a ^ b, "&": lambda: a & b,
                "==": lambda: a == b, "!=": lambda: a != b, "<": lambda: a < b,
                ">": lambda: a > b, "<=": lambda: a <= b, ">=": lambda: a >= b,
                "<<": lambda: a << b, ">>": lambda: a >> b, "+": lambda: a + b,
                "-": lambda: a - b, "*": lambda: a * b}[op]())


def _tokenize(text: str) -> list[Any]:
    """Integer literals as ints, names as ("name", NAME), operators as strings."""
    tokens: list[Any] = []
    pos = 0
    text = text.rstrip()
    while pos < len(text):
        match = _TOKEN.match(text, pos)
        if match is None:
            raise ValueError(f"unexpected {text[pos:].strip()!r}")
        if match.group("int") is not None:
            literal = match.group("int")
            if len(literal) > 1 and literal[0] == "0" and literal[1] not in "xX":
                if not set(literal) <= set("01234567"):
                    raise ValueError(f"bad octal literal {literal}")
                tokens.append(int(literal, 8))
            else:
                tokens.append(int(literal, 0))
        elif match.group("name") is not None:
            tokens.append(("name", match.group("name")))
        else:
            tokens.append(match.group("op"))
        pos = match.end()
    return tokens


# -- lines ----------------------------------------------------------------------------------

def _logical_line(lines: Sequence[str], at: int) -> tuple[str, int]:
    """The line at ``at`` joined with the lines its trailing backslashes continue onto, and
    the index after it."""
    text = lines[at]
    at += 1
    while text.endswith("\\") and at < len(lines):
        text = text[:-1] + lines[at]
        at += 1
    return text, at


def _code(text: str, in_block: bool) -> tuple[str, bool, bool]:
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


def _strip_comment(text: str) -> str:
    return _code(text, False)[0].strip()


def _line_directive(line: int, index: int) -> str:
    return f"#line {index * LINE_STRIDE + line} {index}"


def map_driver_log(log: str, pre: Preprocessed) -> list[tuple[str, int, str]]:
    """``(file, line, message)`` for every located line of a driver's compile log."""
    found = []
    for raw in log.splitlines():
        for pattern in _LOG_LOCATIONS:
            match = pattern.search(raw)
            if match:
                file, line = pre.origin(int(match.group("src")), int(match.group("line")))
                message = raw[match.end():].lstrip(" :")
                found.append((file, line, message))
                break
    return found


def _file_reader(root: Path | Sequence[Path]) -> Callable[[str], str]:
    bases = [r.resolve() for r in ([root] if isinstance(root, Path) else root)]

    def read(name: str) -> str:
        for base in bases:
            path = (base / name).resolve()
            if base in path.parents and path.is_file():
                return path.read_text(encoding="utf-8")
        raise FileNotFoundError(name)

    return read


def _read(reader: Callable[[str], str], name: str, stack: tuple[str, ...]) -> str:
    try:
        return reader(name).replace("\r\n", "\n")
    except (FileNotFoundError, KeyError, IsADirectoryError):
        where = stack[-1] if stack else None
        raise ShaderError(f"shader file not found: {name}", where) from None


def _normalize(target: str, parent: str, line: int) -> str:
    parts = [p for p in target.replace("\\", "/").split("/") if p not in ("", ".")]
    if target.startswith("/") or ".." in parts or not parts:
        raise ShaderError(f"include path must stay inside glsl/: {target!r}", parent, line)
    return "/".join(parts)


def _find_version(lines: Sequence[str]) -> int | None:
    in_block = False
    for i, text in enumerate(lines):
        stripped = text.strip()
        if in_block:
            if "*/" in stripped:
                in_block = False
            continue
        if not stripped or stripped.startswith("//"):
            continue
        if stripped.startswith("/*"):
            in_block = "*/" not in stripped
            continue
        return i if _VERSION.match(text) else None
    return None


_STAGES = ("vertex_shader", "tess_control_shader", "tess_evaluation_shader",
           "geometry_shader", "fragment_shader")


class ShaderCache:
    """Compiles programs from glsl files, caches them by (stage files, defines, varyings).

    ``on_build(kind, name, obj)`` is called for every newly compiled program, so a scene host can
    account for what it built.
    """

    def __init__(self, ctx: Any, root: Path | None = None,
                 on_build: Callable[[str, str, Any], None] | None = None) -> None:
        # the root is read when the cache is made (not at import), so a test can point
        # ``noisefx.paths.GLSL_ROOT`` at a mutated copy of glsl/
        self.ctx, self.root, self.on_build = ctx, root or paths.GLSL_ROOT, on_build
        self._cache: dict[tuple, Any] = {}

    def program(self, *, vertex: str, fragment: str | None = None,
                tess_control: str | None = None, tess_evaluation: str | None = None,
                geometry: str | None = None, defines: Mapping[str, Define] | None = None,
                varyings: Sequence[str] = (), search: Sequence[Path] = ()) -> Any:
        """A linked ``moderngl.Program`` for the given stage files (paths relative to glsl/;
        the folders in ``search`` are tried first, for passes that ship their own GLSL)."""
        stages = dict(zip(_STAGES, (vertex, tess_control, tess_evaluation, geometry, fragment),
                          strict=True))
        roots = (*search, self.root)
        key = (tuple(stages.values()), tuple(sorted((defines or {}).items())), tuple(varyings),
               tuple(search))
        if key in self._cache:
            return self._cache[key]
        pre = {stage: preprocess(path, defines, root=roots)
               for stage, path in stages.items() if path}
        try:
            prog = self.ctx.program(**{s: p.source for s, p in pre.items()},
                                    varyings=tuple(varyings))
        except Exception as exc:  # moderngl.Error carries the driver log
            raise compile_error(str(exc), pre, _file_reader(roots)) from None
        self._cache[key] = prog
        if self.on_build:
            self.on_build("program", "+".join(p for p in stages.values() if p), prog)
        return prog

    def compute(self, path: str, defines: Mapping[str, Define] | None = None) -> Any:
        """A ``moderngl.ComputeShader`` for ``path``."""
        key = ((path,), tuple(sorted((defines or {}).items())), ("compute",))
        if key in self._cache:
            return self._cache[key]
        pre = preprocess(path, defines, root=self.root)
        try:
            shader = self.ctx.compute_shader(pre.source)
        except Exception as exc:
            raise compile_error(str(exc), {"compute_shader": pre},
                                _file_reader(self.root)) from None
        self._cache[key] = shader
        if self.on_build:
            self.on_build("program", path, shader)
        return shader


def compile_error(log: str, pre: Mapping[str, Preprocessed],
                  read: Callable[[str], str], prefix: str = "") -> ShaderError:
    """Map a moderngl compile/link log onto the original files of the failing stage.

    ``pre`` maps moderngl stage names to their preprocessed sources; ``read`` gives a file's
    text (for the offending source line); ``prefix`` starts the message (e.g. the function).
    """
    stage = next((s for s in pre if s in log), None)
    candidates = [pre[stage]] if stage else list(pre.values())
    for p in candidates:
        located = map_driver_log(log, p)
        if located:
            file, line, message = located[0]
            return ShaderError(prefix + (message or "compile error"), file, line,
                               _source_line(read, file, line))
    first = next((ln for ln in log.splitlines() if ln.strip()), "link error")
    return ShaderError(prefix + first.strip())


def _source_line(read: Callable[[str], str], file: str, line: int) -> str | None:
    try:
        lines = read(file).split("\n")
    except (OSError, KeyError):
        return None
    return lines[line - 1] if 0 < line <= len(lines) else None
