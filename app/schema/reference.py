"""The scene-file reference (``docs/scene-reference.md``), generated from the section declarations.

One Markdown table per section (a section written as a top-level array of tables, ``ITEMS``
in :mod:`noisefx.schema.fields`, is documented as that table: ``[[occluders]]``), one per nested
array of tables (``[[camera.path]]``) and one per *shared* nested table (every pass's
``noise`` sub-table is documented once, under its ``doc_title``), so the documentation always
matches what the validator accepts.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from noisefx.schema.fields import SectionDecl, Spec, items_kind, spec_fields, unused_keys
from noisefx.schema.kinds import Table, Tables, toml_literal


def _first_paragraph(cls: type) -> str:
    doc = (cls.__doc__ or "").strip().split("\n\n")[0]
    return " ".join(doc.split()).replace("``", "`")


def _default_text(spec: Spec) -> str:
    if spec.required:
        return "required"
    if spec.default_doc:
        return spec.default_doc
    if spec.default is None:
        return "none"
    if isinstance(spec.kind, Table):
        return _inline_changes(spec.kind.cls, spec.kind.default)
    if isinstance(spec.kind, Tables):
        return f"`[{', '.join(_entry_literal(e) for e in spec.default)}]`"
    return f"`{toml_literal(spec.default)}`"


def _entry_literal(entry: Any) -> str:
    """One default entry of an array of tables, inline, without the keys its shape does not
    use (a scene may not write them: :func:`~noisefx.schema.fields.unused_keys`)."""
    fields = spec_fields(type(entry))
    skip = unused_keys(type(entry), {f.name: getattr(entry, f.name) for f in fields})
    keys = [f"{f.name} = {toml_literal(getattr(entry, f.name))}" for f in fields
            if getattr(entry, f.name) is not None and f.name not in skip]
    return "{" + ", ".join(keys) + "}"


def _inline_changes(cls: type, value: Any) -> str:
    """A nested table's default as the keys that differ from the table's own defaults."""
    plain = cls()
    changed = [f"{f.name} = {toml_literal(getattr(value, f.name))}" for f in spec_fields(cls)
               if getattr(value, f.name) != getattr(plain, f.name)]
    return f"`{{{', '.join(changed)}}}`" if changed else "the table's defaults"


def _table_md(cls: type, title: str, intro: str, shared: dict[str, type],
              about: type | None = None) -> list[str]:
    """``cls``'s keys as one Markdown table; the paragraph is ``about``'s docstring (default
    ``cls``'s) and ``intro``; rules of both are listed."""
    lines = [f"### `{title}`" if title.startswith("[") else f"### {title}", "",
             _first_paragraph(about or cls) + (f" {intro}" if intro else ""), "",
             "| key | type | default | allowed | description |",
             "|---|---|---|---|---|"]
    nested = []
    for f in spec_fields(cls):
        spec: Spec = f.metadata["spec"]
        allowed = spec.kind.range_text()
        if isinstance(spec.kind, Tables):
            sub = f"{title.strip('[]')}.{f.name}"
            allowed = f"see `[[{sub}]]`"
            nested.append((spec.kind.cls, f"[[{sub}]]"))
        elif isinstance(spec.kind, Table):
            if spec.kind.doc_title:
                shared.setdefault(spec.kind.doc_title, spec.kind.cls)
            else:
                sub = f"[{title.strip('[]')}.{f.name}]"
                allowed = f"see `{sub}`" + (f"; {spec.kind.note}" if spec.kind.note else "")
                nested.append((spec.kind.cls, sub))
        lines.append(f"| `{f.name}` | {spec.kind.type_name} | {_default_text(spec)} | "
                     f"{allowed} | {spec.doc} |")
    owners = (about, cls) if about is not None else (cls,)
    rules = [r.doc() for c in owners for r in getattr(c, "RULES", ())]
    rules += [r.doc() for c in owners for r in getattr(c, "SCENE_RULES", ())]
    if rules:
        lines += ["", "Also: " + "; ".join(rules) + "."]
    lines.append("")
    for sub_cls, sub_title in nested:
        lines += _table_md(sub_cls, sub_title, "", shared)
    return lines


def markdown_reference(decls: Sequence[SectionDecl], preamble: str = "",
                       shared_tables: Sequence[tuple[str, type]] = ()) -> str:
    """The scene-file reference: one table per section, nested and shared tables after.

    ``shared_tables`` (title, class) are documented even when no section uses them yet (the
    ``noise`` sub-table every effect will share).
    """
    lines = [preamble.strip(), ""] if preamble else []
    shared: dict[str, type] = dict(shared_tables)
    for d in decls:
        default_intro = ("Optional: when the table is present the pass is built, when absent "
                         "it is not." if d.optional
                         else "Always present; defaults apply when absent.")
        items = items_kind(d.cls)
        if items is not None:       # a top-level array of tables: its entries' keys
            limit = f" At most {items.most} tables." if items.most is not None else ""
            lines += _table_md(items.cls, f"[[{d.name}]]", (d.intro or default_intro) + limit,
                               shared, about=d.cls)
            continue
        lines += _table_md(d.cls, f"[{d.name}]", d.intro or default_intro, shared)
    for title, cls in shared.items():
        lines += _table_md(cls, title, "", {})
    return "\n".join(lines).rstrip() + "\n"
