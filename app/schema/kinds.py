"""Value kinds of the scene file and the one-line messages their checks produce.

A *kind* says how a TOML value is named in the docs (``type_name``, ``range_text``), what it
allows (``allowed``) and how a value is checked and stored (``coerce``, raising
:class:`KindError`). :mod:`noisefx.schema.fields` attaches a kind to every section field; the
validator knows no key by name. Nested kinds (:class:`Tables`, :class:`Table`) are declarations
only: the validator walks them itself, because it needs the key path for messages.

Every failure ends as a :class:`SceneError` whose message is one line:
``<file>: <key.path> = <value>: <what is allowed>``.
"""

from __future__ import annotations

import dataclasses
import datetime
import difflib
import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar, Protocol

_REPR_LIMIT = 80  # longest value repr shown in a message; the full value stays on the error

class _Missing:
    """Marker for a required key that is absent (shown as ``<missing>``)."""

    def __repr__(self) -> str:
        return "<missing>"


MISSING: Any = _Missing()
REQUIRED: Any = _Missing()  # pass as ``setting(REQUIRED, ...)`` for a key with no default


def show(value: object) -> str:
    """A value as the message shows it: TOML-like (tuples as lists, paths as strings), clipped."""

    def plain(v: object) -> object:
        if isinstance(v, (tuple, list)):
            return [plain(x) for x in v]
        if isinstance(v, dict):
            return {k: plain(x) for k, x in v.items()}
        if isinstance(v, Path):
            return str(v)
        return v

    text = repr(plain(value)).replace("\n", " ")
    return text if len(text) <= _REPR_LIMIT else text[: _REPR_LIMIT - 3] + "..."


class SceneError(Exception):
    """A scene file (or override) that cannot be used; ``str(err)`` is one line.

    ``file`` is the scene file (as given), ``key`` the dotted key path (``camera.path[2].time``;
    empty for whole-file problems such as TOML syntax), ``value`` the offending value and
    ``allowed`` what would have been accepted.
    """

    def __init__(self, file: str, key: str, value: object, allowed: str) -> None:
        self.file, self.key, self.value, self.allowed = str(file), key, value, allowed
        if key:
            message = f"{self.file}: {key} = {show(value)}: {allowed}"
        else:
            message = f"{self.file}: {allowed}"
        super().__init__(" ".join(message.splitlines()))

    def __reduce__(self) -> tuple[type, tuple[str, str, object, str]]:
        return (SceneError, (self.file, self.key, self.value, self.allowed))


class KindError(Exception):
    """Raised by a kind's ``coerce``; the argument says what is allowed (caller adds the key)."""


@dataclass(frozen=True)
class Context:
    """Where values come from: the file name for messages and the folders asset paths may use."""

    file: str
    base_dir: Path  # the scene file's folder: relative asset paths resolve from here first
    roots: tuple[Path, ...]  # every asset must resolve inside one of these (scene folder, assets)


def suggest(word: str, choices: Iterable[str]) -> str | None:
    """The closest of ``choices`` to a misspelt ``word`` (difflib), or None when none is close."""
    close = difflib.get_close_matches(word, list(choices), n=1, cutoff=0.6)
    return close[0] if close else None


def type_label(value: object) -> str:
    """The TOML name of a Python value's type, for "got ..." in messages."""
    if isinstance(value, bool):
        return "boolean"
    if isinstance(value, int):
        return "integer"
    if isinstance(value, float):
        return "float"
    if isinstance(value, str):
        return "string"
    if isinstance(value, (list, tuple)):
        return "array"
    if isinstance(value, dict):
        return "table"
    if isinstance(value, (datetime.date, datetime.time)):
        return "date/time"
    return type(value).__name__


def fmt_num(x: float) -> str:
    """A bound as the docs print it: ints exactly, floats short (``30``, ``0.05``, ``1e6``)."""
    if isinstance(x, int):
        return str(x)
    return f"{x:g}".replace("e+0", "e").replace("e+", "e").replace("e-0", "e-")


def toml_literal(value: object) -> str:
    """A Python default written as TOML (for the reference tables)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (tuple, list)):
        return "[" + ", ".join(toml_literal(v) for v in value) + "]"
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        keys = (f"{f.name} = {toml_literal(getattr(value, f.name))}"
                for f in dataclasses.fields(value) if getattr(value, f.name) is not None)
        return "{" + ", ".join(keys) + "}"     # one entry of an array of tables, inline
    return str(value)


# ---------------------------------------------------------------------------------------------
# value kinds


class Kind(Protocol):
    """A value type: how it is named in docs, what it allows, and how a TOML value is checked."""

    type_name: str

    def allowed(self) -> str:
        """What is accepted, as a noun phrase ("a finite number in 1..240")."""
        ...

    def coerce(self, value: object, ctx: Context | None) -> object:
        """The stored value for a TOML value; raises :class:`KindError` when it is not allowed."""
        ...


@dataclass(frozen=True)
class Float:
    """A finite number (TOML float or integer; never a boolean, NaN or ±inf), optionally bounded."""

    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False  # True: lo itself is excluded (``> lo``)
    type_name: ClassVar[str] = "float"

    def range_text(self) -> str:
        if self.lo is not None and self.hi is not None and not self.lo_open:
            return f"{fmt_num(self.lo)}..{fmt_num(self.hi)}"
        parts = []
        if self.lo is not None:
            parts.append(f"{'>' if self.lo_open else '>='} {fmt_num(self.lo)}")
        if self.hi is not None:
            parts.append(f"<= {fmt_num(self.hi)}")
        return " and ".join(parts) or "any"

    def allowed(self) -> str:
        text = self.range_text()
        if text == "any":
            return "a finite number"
        return f"a finite number {'in ' if '..' in text else ''}{text}"

    def coerce(self, value: object, ctx: Context | None) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise KindError(f"{self.allowed()} (got {type_label(value)})")
        try:
            x = float(value)
        except OverflowError:
            raise KindError(f"{self.allowed()} (too large)") from None
        if not math.isfinite(x):
            raise KindError(f"{self.allowed()} (NaN and inf are not allowed)")
        too_low = self.lo is not None and (x <= self.lo if self.lo_open else x < self.lo)
        if too_low or (self.hi is not None and x > self.hi):
            raise KindError(self.allowed())
        return x


@dataclass(frozen=True)
class Int:
    """A TOML integer (never a float, even ``3.0``, nor a boolean) in ``lo..hi``."""

    lo: int
    hi: int
    type_name: ClassVar[str] = "int"

    def range_text(self) -> str:
        return f"{self.lo}..{self.hi}"

    def allowed(self) -> str:
        return f"an integer in {self.range_text()}"

    def coerce(self, value: object, ctx: Context | None) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise KindError(f"{self.allowed()} (got {type_label(value)})")
        if not self.lo <= value <= self.hi:
            raise KindError(self.allowed())
        return value


@dataclass(frozen=True)
class Choice:
    """One of a fixed set of strings."""

    values: tuple[str, ...]
    type_name: ClassVar[str] = "string"

    def range_text(self) -> str:
        return ", ".join(f'"{v}"' for v in self.values)

    def allowed(self) -> str:
        return f"one of {self.range_text()}"

    def coerce(self, value: object, ctx: Context | None) -> str:
        if not isinstance(value, str):
            raise KindError(f"{self.allowed()} (got {type_label(value)})")
        if value not in self.values:
            near = suggest(value, self.values)
            raise KindError(self.allowed() + (f"; did you mean '{near}'?" if near else ""))
        return value


def _elements(elem: Float | Int, value: list[Any] | tuple[Any, ...], ctx: Context | None,
              allowed: str) -> list[Any]:
    """Each element of an array coerced by ``elem``; the error names the element."""
    out = []
    for i, item in enumerate(value):
        try:
            out.append(elem.coerce(item, ctx))
        except KindError as exc:
            inner, base = str(exc), elem.allowed()
            why = inner[len(base):].strip(" ()") if inner.startswith(base) else inner
            raise KindError(f"{allowed} (element [{i}] = {show(item)} is not"
                            f"{'; ' + why if why else ''})") from None
    return out


@dataclass(frozen=True)
class Vec:
    """A TOML array of exactly ``n`` elements of one kind, stored as a tuple.

    ``nonzero`` rejects the zero vector; ``normalize`` stores it scaled to length 1 (computed
    without overflow, so huge or tiny components are fine).
    """

    n: int
    elem: Float | Int
    nonzero: bool = False
    normalize: bool = False
    label: str = ""  # e.g. "RGB": shown as the type instead of "array of 3 floats"

    @property
    def type_name(self) -> str:
        plural = f"{self.n} {self.elem.type_name}s"
        return f"{self.label} ({plural})" if self.label else f"array of {plural}"

    def range_text(self) -> str:
        text = self.elem.range_text()
        extra = "non-zero" + (", stored normalized" if self.normalize else "")
        if text == "any":
            return extra if self.nonzero else "any"
        return f"each {text}" + (f"; {extra}" if self.nonzero else "")

    def allowed(self) -> str:
        text = f"an array of {self.n} elements, each {self.elem.allowed()}"
        return text + ("; not the zero vector" if self.nonzero else "")

    def coerce(self, value: object, ctx: Context | None) -> tuple[Any, ...]:
        if not isinstance(value, (list, tuple)):
            raise KindError(f"{self.allowed()} (got {type_label(value)})")
        if len(value) != self.n:
            raise KindError(f"{self.allowed()} (got {len(value)} elements)")
        out = _elements(self.elem, value, ctx, self.allowed())
        if self.nonzero or self.normalize:
            scale = max(abs(c) for c in out)
            if scale == 0:
                raise KindError(self.allowed())
            if self.normalize and abs(math.fsum(c * c for c in out) - 1.0) <= 4e-16:
                pass        # already unit length (a value written back): kept as it is, so
                # normalizing is idempotent and a saved scene loads back bit for bit
            elif self.normalize:
                scaled = [c / scale for c in out]
                length = math.sqrt(sum(c * c for c in scaled))
                out = [c / length for c in scaled]
        return tuple(out)


@dataclass(frozen=True)
class Asset:
    """A path to a data file shipped with a scene, stored as the resolved absolute Path.

    A relative path is looked up in the scene file's folder, then in the bundled assets folder;
    an absolute one is taken as is. Whatever it names must resolve (symlinks followed) inside one
    of those folders, exist as a file, end in one of ``exts``, and (for ``.png``) start with the
    PNG signature. ``""`` means "none" and is stored as None.
    """

    exts: tuple[str, ...]
    type_name: ClassVar[str] = "asset path"

    _PNG_SIGNATURE: ClassVar[bytes] = b"\x89PNG\r\n\x1a\n"

    def range_text(self) -> str:
        return (f"{'/'.join(self.exts)} file in the scene's folder or the bundled assets "
                f'folder; "" = none')

    def allowed(self) -> str:
        return f'a {self.range_text()}'

    def coerce(self, value: object, ctx: Context | None) -> Path | None:
        if not isinstance(value, str):
            raise KindError(f"{self.allowed()} (got {type_label(value)})")
        if value == "":
            return None
        if ctx is None or "\x00" in value:
            raise KindError(self.allowed())
        given = Path(value)
        if given.suffix.lower() not in self.exts:
            raise KindError(f"a path ending in {' or '.join(self.exts)}")
        resolved = self._find(given, ctx)
        if resolved.suffix.lower() == ".png":
            try:
                with resolved.open("rb") as fh:
                    head = fh.read(len(self._PNG_SIGNATURE))
            except OSError as exc:
                raise KindError(f"a readable PNG file ({exc.strerror})") from None
            if head != self._PNG_SIGNATURE:
                raise KindError(f"a PNG file ({resolved} is not one)")
        return resolved

    @staticmethod
    def _find(given: Path, ctx: Context) -> Path:
        roots = [r.resolve() for r in ctx.roots]
        bases = [ctx.base_dir.resolve(), *roots]
        candidates = [given] if given.is_absolute() else [b / given for b in dict.fromkeys(bases)]
        escaped: list[Path] = []  # candidates that resolve outside every root
        for cand in candidates:
            try:
                real = cand.resolve()
            except (OSError, RuntimeError):  # symlink loop
                continue
            inside = any(real.is_relative_to(r) for r in roots)
            if inside and real.is_file():
                return real
            if not inside:
                escaped.append(real)
        where = " and ".join(str(r) for r in roots)
        if any(p.exists() for p in escaped) or len(escaped) == len(candidates):
            raise KindError(f"a file inside {where} (this resolves to {escaped[0]})")
        raise KindError(f"an existing file (not found in {where})")


@dataclass(frozen=True)
class Tables:
    """A TOML array of tables (``[[camera.path]]``), each validated as the section ``cls``;
    ``most`` bounds how many there may be (None: any number)."""

    cls: type
    most: int | None = None
    type_name: ClassVar[str] = "array of tables"

    def range_text(self) -> str:
        limit = f"; at most {self.most}" if self.most is not None else ""
        return "see the [[...]] table below" + limit

    def allowed(self) -> str:
        return "an array of tables" + (f" (at most {self.most})" if self.most is not None
                                       else "")

    def coerce(self, value: object, ctx: Context | None) -> tuple[Any, ...]:
        raise NotImplementedError  # validate_section handles Tables itself (needs the key path)



@dataclass(frozen=True)
class Bool:
    """A TOML boolean (``true``/``false``; never 0/1 or a string)."""

    type_name: ClassVar[str] = "bool"

    def range_text(self) -> str:
        return "true, false"

    def allowed(self) -> str:
        return "true or false"

    def coerce(self, value: object, ctx: Context | None) -> bool:
        if not isinstance(value, bool):
            raise KindError(f"{self.allowed()} (got {type_label(value)})")
        return value


@dataclass(frozen=True)
class List:
    """A TOML array of ``lo..hi`` elements of one kind (variable length), stored as a tuple."""

    elem: Float | Int
    lo: int
    hi: int

    @property
    def type_name(self) -> str:
        return f"array of {self.lo}..{self.hi} {self.elem.type_name}s"

    def range_text(self) -> str:
        text = self.elem.range_text()
        return "any" if text == "any" else f"each {text}"

    def allowed(self) -> str:
        return f"an array of {self.lo} to {self.hi} elements, each {self.elem.allowed()}"

    def coerce(self, value: object, ctx: Context | None) -> tuple[Any, ...]:
        if not isinstance(value, (list, tuple)):
            raise KindError(f"{self.allowed()} (got {type_label(value)})")
        if not self.lo <= len(value) <= self.hi:
            raise KindError(f"{self.allowed()} (got {len(value)} elements)")
        return tuple(_elements(self.elem, value, ctx, self.allowed()))


@dataclass(frozen=True)
class Table:
    """A nested TOML table (``[fire.noise]`` or ``noise = {...}``) validated as the section
    ``cls``; keys it does not give keep ``default``'s values.

    ``check(obj, allowed)`` may reject the whole table after its keys validated (e.g. the
    noise sub-table asks :mod:`noisefx.noise.params`); it raises :class:`KindError` naming the key
    as ``"key: what is allowed"``. ``doc_title`` groups tables that share one reference table
    (every ``noise`` sub-table is documented once).
    """

    cls: type
    default: Any
    check: Callable[[Any], None] | None = None
    doc_title: str = ""
    note: str = ""        # what this use of the table allows (shown in the parent's row)
    type_name: ClassVar[str] = "table"

    def range_text(self) -> str:
        where = self.doc_title or "the table below"
        return f"see {where}" + (f"; {self.note}" if self.note else "")

    def allowed(self) -> str:
        return "a table"

    def coerce(self, value: object, ctx: Context | None) -> Any:
        raise NotImplementedError  # validate_section handles Table itself (needs the key path)
