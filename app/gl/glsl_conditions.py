"""The GLSL loader's conditionals: ``#if`` / ``#ifdef`` / ``#ifndef`` / ``#elif`` / ``#else`` /
``#endif`` tracked line by line and their conditions evaluated with the macros known so far
(the injected defines, then each ``#define`` / ``#undef`` of a taken branch), so
:func:`noisefx.gl.shaders.preprocess` follows only the includes of taken branches. What it
cannot know (a name never defined, a driver macro, a function-like macro) evaluates to
:class:`Unknown`; an include under such a condition is an error, any other line passes through
for the driver to decide. Plain string work, no GL."""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from noisefx.gl.glsl_text import NAME, Define, ShaderError, strip_comment

DIRECTIVE = re.compile(r"^\s*#\s*([A-Za-z_]\w*)(.*)$")
INCLUDE_TARGET = re.compile(r'^"([^"]+)"$')
CONDITIONALS = frozenset({"if", "ifdef", "ifndef", "elif", "else", "endif"})
_RESERVED = re.compile(r"^GL_|__")      # names a driver may define (GLSL reserves them)


@dataclass(frozen=True)
class Unknown:
    """A condition value the loader cannot know; ``reason`` says why (e.g. an undefined
    name). The third truth value of :class:`Branches` besides True and False."""

    reason: str


Truth = bool | Unknown


@dataclass(frozen=True)
class _State:
    """Whether the current line is compiled: live, dead, or unknown (``reason``: why)."""

    kind: str
    reason: str = ""


LIVE = _State("live")
DEAD = _State("dead")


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


class Branches:
    """The conditional stack of one file (a group must close in the file that opens it)."""

    def __init__(self) -> None:
        self.frames: list[_Frame] = []

    @property
    def state(self) -> _State:
        """Dead if any open group's branch is dead, else unknown if any is, else live."""
        return _combined(self.frames)

    def directive(self, word: str, rest: str, where: tuple[str, int, str],
                  macros: Macros) -> None:
        """Apply ``#word rest`` (one of :data:`CONDITIONALS`) at ``where``."""
        file, line, text = where
        if word in ("if", "ifdef", "ifndef"):
            if self.state is DEAD:                 # nested in a dead branch: not evaluated
                self.frames.append(_Frame(DEAD, True, where))
                return
            cond = _condition(word, rest, where, macros)
            self.frames.append(_Frame(_branch(cond, where), cond, where))
            return
        if not self.frames:
            raise ShaderError(f"#{word} without #if", file, line, text)
        frame = self.frames[-1]
        if word == "endif":
            if strip_comment(rest):
                raise ShaderError("#endif takes no expression", file, line, text)
            self.frames.pop()
            return
        if frame.seen_else:
            raise ShaderError(f"#{word} after #else", file, line, text)
        outer = _combined(self.frames[:-1])
        if word == "else":
            frame.seen_else = True
            cond: Truth = True
        elif frame.taken is True or outer is DEAD:
            cond = False                            # not evaluated, as in C
        else:
            cond = _condition("elif", rest, where, macros)
        live = _and(_not(frame.taken), cond)
        frame.state = DEAD if outer is DEAD else _branch(live, where)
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
        if frame.state is DEAD:
            return DEAD
        if frame.state is not LIVE and unknown is None:
            unknown = frame.state
    return unknown or LIVE


def _branch(cond: Truth, where: tuple[str, int, str]) -> _State:
    if isinstance(cond, Unknown):
        return _State("unknown", f"{where[0]}:{where[1]}: {cond.reason}")
    return LIVE if cond else DEAD


def _condition(word: str, rest: str, where: tuple[str, int, str], macros: Macros) -> Truth:
    """The truth of ``#word rest``; a malformed one is a :class:`ShaderError`."""
    file, line, text = where
    expr = strip_comment(rest)
    if word in ("ifdef", "ifndef"):
        if not NAME.match(expr):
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


def define_body(value: Define) -> str:
    """The body text of an injected define, as :func:`format_define` writes it."""
    return str(int(value) if isinstance(value, bool) else value)


class Macros:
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
        if state is DEAD:
            return
        file, line, text = where
        match = _MACRO.match(rest)
        if match is None or (word == "undef" and (match.group(2) or match.group(3).strip())):
            raise ShaderError(f"malformed #{word}", file, line, text)
        name = match.group(1)
        if state is not LIVE:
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

    def __init__(self, text: str, macros: Macros) -> None:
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
