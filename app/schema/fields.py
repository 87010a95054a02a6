"""Section fields, rules and validation of the scene file (TOML -> frozen dataclasses).

A section is a frozen dataclass whose fields are made by :func:`setting`; each field carries a
:class:`Spec` (a value *kind* from :mod:`noisefx.schema.kinds`, a one-line doc, the TOML default) in
its metadata. Constraints between fields of one section are :class:`Rule` objects in the class
attribute ``RULES``; constraints that span sections (a key that needs another section present)
are :class:`SceneRule` objects in ``SCENE_RULES``. The validator (:func:`validate_section`,
:func:`validate_document`) only walks those fields, kinds and rules; it knows no key by name.
The scene-file reference (:mod:`noisefx.schema.reference`) is generated from the same metadata, so
the documentation cannot drift from the checks.

A document is a list of :class:`SectionDecl`: the fixed sections (render, camera, light) and
one optional section per registered pass (``noisefx.scene.registry``). A section whose class names
one of its :class:`~noisefx.schema.kinds.Tables` fields in the class attribute ``ITEMS`` is written
as a top-level array of tables (``[[occluders]]``, one table per item): the array given for the
section becomes that field, and its entries' keys are ``occluders[i].key``.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from noisefx.schema.kinds import (
    MISSING,
    REQUIRED,
    Context,
    KindError,
    SceneError,
    Table,
    Tables,
    show,
    suggest,
    type_label,
)

# ---------------------------------------------------------------------------------------------
# fields, rules


@dataclass(frozen=True)
class Spec:
    """What a section field carries in its metadata (under ``"spec"``)."""

    kind: Any  # a Kind
    doc: str
    default: object  # the default as written in TOML (REQUIRED when there is none)
    default_doc: str = ""  # shown instead of the default (e.g. "camera.fov" for an inherited one)
    live: str | None = None  # how a change applies in a running scene (LIVE), None: the default

    @property
    def required(self) -> bool:
        return self.default is REQUIRED


# How a changed key applies to a running scene (the demo's panel, hot reload):
# "uniform": the pass reads it while drawing (``update(settings)``), the next frame shows it;
# "rebuild": its pass is built again (defines, buffers, textures);
# "resimulate": its pass is built again and the simulations replay to the frame shown.
# A key says nothing (None) to take its section's default: "rebuild", or "resimulate" for a pass
# with a simulation. "uniform" is a promise the pass keeps; tests/test_live.py checks every one.
LIVE = ("uniform", "rebuild", "resimulate")


def setting(default: object, kind: Any, doc: str, *, default_doc: str = "",
            live: str | None = None) -> Any:
    """A section field: ``default`` is the TOML value (checked by ``kind`` here, at import).

    ``REQUIRED`` makes the key mandatory; ``None`` makes it optional with no value (the code
    using it supplies one, described by ``default_doc``). A :class:`Table` field's default is
    always its kind's ``default`` instance (pass ``None``). ``live`` is one of :data:`LIVE`.
    """
    if live is not None and live not in LIVE:
        raise ValueError(f"live must be one of {LIVE}, got {live!r}")
    if isinstance(kind, Table):
        default = kind.default
    spec = Spec(kind, doc, default, default_doc, live)
    if default is REQUIRED:
        return dataclasses.field(metadata={"spec": spec})
    nested = isinstance(kind, (Tables, Table))
    stored = default if default is None or nested else kind.coerce(default, None)
    return dataclasses.field(default=stored, metadata={"spec": spec})


class Rule:
    """A constraint between fields of one section; ``check`` yields (key, value, allowed).

    The validator calls :meth:`check_written`, which also gets the keys the table wrote (a
    rule about keys written rather than values overrides it: :class:`UsedBy`)."""

    def check(self, obj: Any, prefix: str) -> Iterator[tuple[str, object, str]]:
        raise NotImplementedError

    def check_written(self, obj: Any, written: frozenset[str], prefix: str
                      ) -> Iterator[tuple[str, object, str]]:
        """:meth:`check`, given also the keys written in the table (``obj`` has every key)."""
        return self.check(obj, prefix)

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


@dataclass(frozen=True)
class UsedBy(Rule):
    """Keys only some values of the Choice key ``selector`` use: ``uses`` pairs each such key
    with the values that use it. Written in the table for another value, the key would be
    silently ignored: an error naming that value (``occluders[0].length = 1.0: not used by
    shape "sphere"``). Left out, its default is fine (nothing reads it)."""

    selector: str
    uses: tuple[tuple[str, tuple[str, ...]], ...]

    def unused(self, choice: object) -> frozenset[str]:
        """The keys a table whose ``selector`` is ``choice`` does not use."""
        return frozenset(key for key, users in self.uses if choice not in users)

    def check(self, obj: Any, prefix: str) -> Iterator[tuple[str, object, str]]:
        return iter(())      # a default cannot be told from a written value: check_written

    def check_written(self, obj: Any, written: frozenset[str], prefix: str
                      ) -> Iterator[tuple[str, object, str]]:
        choice = getattr(obj, self.selector)
        for key, _ in self.uses:
            if key in written and key in self.unused(choice):
                yield key, getattr(obj, key), f'not used by {self.selector} "{choice}"'

    def doc(self) -> str:
        return "; ".join(f"`{key}` only with {self.selector} " + " or ".join(
            f'"{u}"' for u in users) for key, users in self.uses)


def unused_keys(cls: type, values: Mapping[str, Any]) -> frozenset[str]:
    """The keys of a ``cls`` table with ``values`` (by name; a missing selector takes its
    default) that its :class:`UsedBy` rules say it does not use: what the panel neither
    shows nor writes."""
    defaults = {f.name: f.default for f in dataclasses.fields(cls)}
    out: set[str] = set()
    for rule in getattr(cls, "RULES", ()):
        if isinstance(rule, UsedBy):
            out |= rule.unused(values.get(rule.selector, defaults.get(rule.selector)))
    return frozenset(out)


class SceneRule:
    """A constraint between sections of one scene; ``check`` gets every present section by
    name (absent pass sections are missing from the mapping) and yields (key, value, allowed),
    the key relative to the section that declares the rule."""

    def check(self, section: Any, sections: Mapping[str, Any]) -> Iterator[tuple[str, object, str]]:
        raise NotImplementedError

    def doc(self) -> str:
        raise NotImplementedError


@dataclass(frozen=True)
class Needs(SceneRule):
    """When the boolean ``key`` is true, the section ``other`` must be in the scene."""

    key: str
    other: str

    def check(self, section: Any, sections: Mapping[str, Any]) -> Iterator[tuple[str, object, str]]:
        value = getattr(section, self.key)
        if value and sections.get(self.other) is None:
            yield self.key, value, f"needs a [{self.other}] section in the scene"

    def doc(self) -> str:
        return f"`{self.key}` = true needs a `[{self.other}]` section"


# ---------------------------------------------------------------------------------------------
# validation


def spec_fields(cls: type) -> list[dataclasses.Field[Any]]:
    """The fields of a section that are settings (carry a Spec)."""
    return [f for f in dataclasses.fields(cls) if "spec" in f.metadata]


def items_kind(cls: type) -> Tables | None:
    """The :class:`Tables` kind of the field a section names in ``ITEMS`` (a section written
    as a top-level array of tables), or None for an ordinary section."""
    name = getattr(cls, "ITEMS", None)
    if name is None:
        return None
    kind = next(f.metadata["spec"].kind for f in spec_fields(cls) if f.name == name)
    if not isinstance(kind, Tables):
        raise TypeError(f"{cls.__name__}.ITEMS names {name!r}, which is not a Tables field")
    return kind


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
    items = getattr(cls, "ITEMS", None)
    if not isinstance(raw, dict):
        raise SceneError(ctx.file, prefix, raw,
                         f"a table with keys {', '.join(names)} (got {type_label(raw)})")
    _reject_unknown(raw, names, ctx, prefix)
    values: dict[str, Any] = {}
    for f in fields:
        spec: Spec = f.metadata["spec"]
        key = prefix if f.name == items else f"{prefix}.{f.name}"
        if f.name not in raw:
            if spec.required and base is None:
                raise SceneError(ctx.file, key, MISSING, f"required: {spec.kind.allowed()}")
            continue
        value = raw[f.name]
        if isinstance(spec.kind, Tables):
            if not isinstance(value, (list, tuple)):
                raise SceneError(ctx.file, key, value,
                                 f"an array of tables [[{key}]] (got {type_label(value)})")
            if spec.kind.most is not None and len(value) > spec.kind.most:
                raise SceneError(ctx.file, key, value,
                                 f"at most {spec.kind.most} [[{key}]] tables "
                                 f"(got {len(value)})")
            values[f.name] = tuple(validate_section(spec.kind.cls, item, ctx, f"{key}[{i}]")
                                   for i, item in enumerate(value))
            continue
        if isinstance(spec.kind, Table):
            start = getattr(base, f.name) if base is not None else spec.kind.default
            obj = validate_section(spec.kind.cls, value, ctx, key, base=start)
            for rel, bad, allowed in spec.kind.check(obj) if spec.kind.check else ():
                raise SceneError(ctx.file, f"{key}.{rel}", bad, allowed)
            values[f.name] = obj
            continue
        try:
            values[f.name] = spec.kind.coerce(value, ctx)
        except KindError as exc:
            raise SceneError(ctx.file, key, value, str(exc)) from None
    obj = dataclasses.replace(base, **values) if base is not None else cls(**values)
    written = frozenset(raw)
    for rule in getattr(cls, "RULES", ()):
        for rel, value, allowed in rule.check_written(obj, written, prefix):
            raise SceneError(ctx.file, f"{prefix}.{rel}", value, allowed)
    return obj


@dataclass(frozen=True)
class SectionDecl:
    """One top-level table of a scene document.

    ``optional`` sections (passes) are None when their table is absent, and then nothing of
    them is built; the others are always present (defaults apply). ``intro`` is the sentence
    the reference adds after the section's docstring.
    """

    name: str
    cls: type
    optional: bool = False
    intro: str = ""


def validate_document(decls: Sequence[SectionDecl], raw: dict[str, Any], ctx: Context
                      ) -> dict[str, Any]:
    """Every declared section of a parsed TOML document, by name (None: absent optional one).

    Unknown top-level names are rejected (with a hint when the name is a key of some section,
    e.g. ``fps`` -> ``render.fps``). After every section validated on its own, the sections'
    ``SCENE_RULES`` are checked against the whole document.
    """
    names = [d.name for d in decls]
    hints = {}
    for d in reversed(decls):
        if items_kind(d.cls) is not None:
            continue            # its only field is the array itself
        for sf in spec_fields(d.cls):
            hints[sf.name] = f"{d.name}.{sf.name}"
    _reject_unknown(raw, names, ctx, "", what="section", hints=hints)
    values: dict[str, Any] = {}
    for d in decls:
        if d.name in raw:
            values[d.name] = validate_section(d.cls, _section_table(d, raw[d.name], ctx), ctx,
                                              d.name)
        else:
            values[d.name] = None if d.optional else d.cls()
    present = {k: v for k, v in values.items() if v is not None}
    for d in decls:
        section = values[d.name]
        if section is None:
            continue
        for rule in getattr(d.cls, "SCENE_RULES", ()):
            for rel, value, allowed in rule.check(section, present):
                key = f"{d.name}{rel}" if rel.startswith("[") else f"{d.name}.{rel}"
                raise SceneError(ctx.file, key, value, allowed)
    return values


def plain_document(value: Any) -> Any:
    """``value`` (a validated scene's document, ``SceneConfig.raw``: read-only mappings) as
    plain dicts and lists, a copy to edit and validate again."""
    if isinstance(value, Mapping):
        return {k: plain_document(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [plain_document(v) for v in value]
    return value


def _section_table(decl: SectionDecl, value: object, ctx: Context) -> object:
    """A section's TOML value as the table its class validates: an array-of-tables section
    (``ITEMS``) takes the array (``[[name]]`` tables, or ``name = []`` for none) as that
    field; an ordinary section is the table itself."""
    if items_kind(decl.cls) is None:
        return value
    if not isinstance(value, (list, tuple)):
        raise SceneError(ctx.file, decl.name, value,
                         f"an array of tables: one [[{decl.name}]] table per entry, or "
                         f"{decl.name} = [] for none (got {type_label(value)})")
    return {decl.cls.ITEMS: value}
