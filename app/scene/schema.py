"""Generic field specs and validation for the scene file (TOML -> frozen dataclasses).

A section is a frozen dataclass whose fields are made by :func:`setting`; each field carries a
:class:`Spec` (a value *kind*, a one-line doc, the TOML default) in its metadata. Cross-field
constraints are declared as :class:`Rule` objects in the class attribute ``RULES``. The
validator (:func:`validate_section`, :func:`validate_document`) only walks those fields, kinds
and rules; it knows no key by name. The scene-file reference is generated from the same
metadata (:func:`markdown_reference`), so the documentation cannot drift from the checks.

Every failure is a :class:`SceneError` whose message is one line:
``<file>: <key.path> = <value>: <what is allowed>``.
"""

from __future__ import annotations

import dataclasses
import datetime
import difflib
import math
from collections.abc import Iterable, Iterator, Sequence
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
        out = []
        for i, item in enumerate(value):
            try:
                out.append(self.elem.coerce(item, ctx))
            except KindError as exc:
                inner, base = str(exc), self.elem.allowed()
                why = inner[len(base):].strip(" ()") if inner.startswith(base) else inner
                raise KindError(f"{self.allowed()} (element [{i}] = {show(item)} is not"
                                f"{'; ' + why if why else ''})") from None
        if self.nonzero or self.normalize:
            scale = max(abs(c) for c in out)
            if scale == 0:
                raise KindError(self.allowed())
            if self.normalize:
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
    """A TOML array of tables (``[[camera.path]]``), each validated as the section ``cls``."""

    cls: type
    type_name: ClassVar[str] = "array of tables"

    def range_text(self) -> str:
        return "see the [[...]] table below"

    def allowed(self) -> str:
        return "an array of tables"

    def coerce(self, value: object, ctx: Context | None) -> tuple[Any, ...]:
        raise NotImplementedError  # validate_section handles Tables itself (needs the key path)


# ---------------------------------------------------------------------------------------------
# fields, rules


@dataclass(frozen=True)
class Spec:
    """What a section field carries in its metadata (under ``"spec"``)."""

    kind: Any  # a Kind
    doc: str
    default: object  # the default as written in TOML (REQUIRED when there is none)
    default_doc: str = ""  # shown instead of the default (e.g. "camera.fov" for an inherited one)

    @property
    def required(self) -> bool:
        return self.default is REQUIRED


def setting(default: object, kind: Any, doc: str, *, default_doc: str = "") -> Any:
    """A section field: ``default`` is the TOML value (checked by ``kind`` here, at import).

    ``REQUIRED`` makes the key mandatory; ``None`` makes it optional with no value (the code
    using it supplies one, described by ``default_doc``).
    """
    spec = Spec(kind, doc, default, default_doc)
    if default is REQUIRED:
        return dataclasses.field(metadata={"spec": spec})
    stored = default if default is None or isinstance(kind, Tables) else kind.coerce(default, None)
    return dataclasses.field(default=stored, metadata={"spec": spec})


def section(cls: type, *, is_pass: bool = False) -> Any:
    """A top-level table of the document: always present (defaults) or, for a pass, optional.

    A pass section is None when its table is absent: the host then builds no pass for it.
    """
    meta = {"section": cls, "is_pass": is_pass}
    if is_pass:
        return dataclasses.field(default=None, metadata=meta)
    return dataclasses.field(default_factory=cls, metadata=meta)


class Rule:
    """A constraint between fields of one section; ``check`` yields (key, value, allowed)."""

    def check(self, obj: Any, prefix: str) -> Iterator[tuple[str, object, str]]:
        raise NotImplementedError

    def doc(self) -> str:
        """One line for the reference."""
        raise NotImplementedError


@dataclass(frozen=True)
class Greater(Rule):
    """``a`` must be strictly greater than ``b``."""

    a: str
    b: str

    def check(self, obj: Any, prefix: str) -> Iterator[tuple[str, object, str]]:
        a, b = getattr(obj, self.a), getattr(obj, self.b)
        if not a > b:
            yield self.a, a, f"must be greater than {prefix}.{self.b} ({show(b)})"

    def doc(self) -> str:
        return f"`{self.a}` > `{self.b}`"


@dataclass(frozen=True)
class Differ(Rule):
    """``a`` and ``b`` must not be equal (e.g. a camera's position and target)."""

    a: str
    b: str

    def check(self, obj: Any, prefix: str) -> Iterator[tuple[str, object, str]]:
        a, b = getattr(obj, self.a), getattr(obj, self.b)
        if a == b:
            yield self.a, a, f"must differ from {prefix}.{self.b} ({show(b)})"

    def doc(self) -> str:
        return f"`{self.a}` != `{self.b}`"


@dataclass(frozen=True)
class Increasing(Rule):
    """In the array of tables ``items``, the key ``key`` must strictly increase."""

    items: str
    key: str

    def check(self, obj: Any, prefix: str) -> Iterator[tuple[str, object, str]]:
        seq = getattr(obj, self.items)
        for i in range(1, len(seq)):
            prev, cur = getattr(seq[i - 1], self.key), getattr(seq[i], self.key)
            if not cur > prev:
                yield (f"{self.items}[{i}].{self.key}", cur,
                       f"must be greater than {prefix}.{self.items}[{i - 1}].{self.key} "
                       f"({show(prev)}): strictly increasing")

    def doc(self) -> str:
        return f"`{self.items}[].{self.key}` strictly increasing"


def _parallel(u: Sequence[float], v: Sequence[float]) -> bool:
    """True when u and v (non-zero 3-vectors) are parallel to within ~0.06 degrees."""
    nu, nv = max(map(abs, u)), max(map(abs, v))
    if nu == 0 or nv == 0:
        return True
    a = [c / nu for c in u]
    b = [c / nv for c in v]
    cross = (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])
    return math.hypot(*cross) <= 1e-3 * math.hypot(*a) * math.hypot(*b)


@dataclass(frozen=True)
class NotParallel(Rule):
    """The vector ``axis`` must not be parallel to ``to - frm`` (also for each of ``items``)."""

    axis: str
    frm: str
    to: str
    items: str = ""

    def check(self, obj: Any, prefix: str) -> Iterator[tuple[str, object, str]]:
        axis = getattr(obj, self.axis)

        def direction(o: Any) -> list[float]:
            return [t - f for t, f in zip(getattr(o, self.to), getattr(o, self.frm), strict=True)]

        if _parallel(axis, direction(obj)):
            yield (self.axis, axis,
                   f"must not be parallel to the view direction {self.to} - {self.frm}")
        for i, item in enumerate(getattr(obj, self.items) if self.items else ()):
            if _parallel(axis, direction(item)):
                yield (f"{self.items}[{i}].{self.to}", getattr(item, self.to),
                       f"{self.to} - {self.frm} must not be parallel to {prefix}.{self.axis} "
                       f"({show(axis)})")

    def doc(self) -> str:
        also = f" (also for every `{self.items}` entry)" if self.items else ""
        return f"`{self.axis}` not parallel to `{self.to} - {self.frm}`{also}"


# ---------------------------------------------------------------------------------------------
# validation


def spec_fields(cls: type) -> list[dataclasses.Field[Any]]:
    """The fields of a section that are settings (carry a Spec)."""
    return [f for f in dataclasses.fields(cls) if "spec" in f.metadata]


def _reject_unknown(raw: dict[str, Any], allowed: list[str], ctx: Context, prefix: str,
                    what: str = "key", hints: dict[str, str] | None = None) -> None:
    for name, value in raw.items():
        if name in allowed:
            continue
        key = f"{prefix}.{name}" if prefix else name
        near = suggest(name, allowed) or (hints or {}).get(name)
        tail = f"did you mean '{near}'?" if near else "allowed: " + ", ".join(allowed)
        raise SceneError(ctx.file, key, value, f"unknown {what}; {tail}")


def validate_section(cls: type, raw: object, ctx: Context, prefix: str, base: Any = None) -> Any:
    """Build the section dataclass ``cls`` from a TOML table, checking every key and rule.

    ``prefix`` is the key path of the table (``"camera"``, ``"camera.path[1]"``). With ``base``
    (an existing instance) only the keys in ``raw`` change and nothing is required.
    """
    fields = spec_fields(cls)
    names = [f.name for f in fields]
    if not isinstance(raw, dict):
        raise SceneError(ctx.file, prefix, raw,
                         f"a table with keys {', '.join(names)} (got {type_label(raw)})")
    _reject_unknown(raw, names, ctx, prefix)
    values: dict[str, Any] = {}
    for f in fields:
        spec: Spec = f.metadata["spec"]
        key = f"{prefix}.{f.name}"
        if f.name not in raw:
            if spec.required and base is None:
                raise SceneError(ctx.file, key, MISSING, f"required: {spec.kind.allowed()}")
            continue
        value = raw[f.name]
        if isinstance(spec.kind, Tables):
            if not isinstance(value, (list, tuple)):
                raise SceneError(ctx.file, key, value,
                                 f"an array of tables [[{key}]] (got {type_label(value)})")
            values[f.name] = tuple(validate_section(spec.kind.cls, item, ctx, f"{key}[{i}]")
                                   for i, item in enumerate(value))
            continue
        try:
            values[f.name] = spec.kind.coerce(value, ctx)
        except KindError as exc:
            raise SceneError(ctx.file, key, value, str(exc)) from None
    obj = dataclasses.replace(base, **values) if base is not None else cls(**values)
    for rule in getattr(cls, "RULES", ()):
        for rel, value, allowed in rule.check(obj, prefix):
            raise SceneError(ctx.file, f"{prefix}.{rel}", value, allowed)
    return obj


def section_fields(root: type) -> list[dataclasses.Field[Any]]:
    """The fields of the document class that are sections, in declaration order."""
    return [f for f in dataclasses.fields(root) if "section" in f.metadata]


def validate_document(root: type, raw: dict[str, Any], ctx: Context, **extra: Any) -> Any:
    """Build the document class ``root`` from a parsed TOML file: each section in turn.

    Unknown top-level names are rejected (with a hint when the name is a key of some section,
    e.g. ``fps`` -> ``render.fps``). ``extra`` fills the non-section fields (e.g. ``source``).
    """
    secs = section_fields(root)
    names = [f.name for f in secs]
    hints = {}
    for f in reversed(secs):
        for sf in spec_fields(f.metadata["section"]):
            hints[sf.name] = f"{f.name}.{sf.name}"
    _reject_unknown(raw, names, ctx, "", what="section", hints=hints)
    values = {f.name: validate_section(f.metadata["section"], raw[f.name], ctx, f.name)
              for f in secs if f.name in raw}
    return root(**extra, **values)


# ---------------------------------------------------------------------------------------------
# reference


def _first_paragraph(cls: type) -> str:
    doc = (cls.__doc__ or "").strip().split("\n\n")[0]
    return " ".join(doc.split()).replace("``", "`")


def _table_md(cls: type, title: str, intro: str) -> list[str]:
    lines = [f"### `{title}`", "", _first_paragraph(cls) + (f" {intro}" if intro else ""), "",
             "| key | type | default | allowed | description |",
             "|---|---|---|---|---|"]
    nested = []
    for f in spec_fields(cls):
        spec: Spec = f.metadata["spec"]
        if spec.required:
            default = "required"
        elif spec.default_doc:
            default = spec.default_doc
        elif spec.default is None:
            default = "none"
        else:
            default = f"`{toml_literal(spec.default)}`"
        allowed = spec.kind.range_text()
        if isinstance(spec.kind, Tables):
            sub = f"{title.strip('[]')}.{f.name}"
            allowed = f"see `[[{sub}]]`"
            nested.append((spec.kind.cls, f"[[{sub}]]"))
        lines.append(f"| `{f.name}` | {spec.kind.type_name} | {default} | {allowed} | "
                     f"{spec.doc} |")
    rules = [r.doc() for r in getattr(cls, "RULES", ())]
    if rules:
        lines += ["", "Also: " + "; ".join(rules) + "."]
    lines.append("")
    for sub_cls, sub_title in nested:
        lines += _table_md(sub_cls, sub_title, "")
    return lines


def markdown_reference(root: type, preamble: str = "") -> str:
    """The scene-file reference for ``root``: one table per section (and nested array of tables).

    Generated from the field metadata, so it always matches what the validator accepts.
    """
    lines = [preamble.strip(), ""] if preamble else []
    for f in section_fields(root):
        cls = f.metadata["section"]
        intro = ("Optional: when the table is present the pass is built, when absent it is not."
                 if f.metadata["is_pass"] else "Always present; defaults apply when absent.")
        lines += _table_md(cls, f"[{f.name}]", intro)
    return "\n".join(lines).rstrip() + "\n"
