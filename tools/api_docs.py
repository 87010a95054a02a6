"""docs/api.md from the public docstrings: every name in ``__all__`` of the public modules.

The public API is :data:`PUBLIC` (``noisefx``, ``noisefx.noise``, ``noisefx.testing``): what
their ``__all__`` lists, and for a class its public methods and properties. A function, class,
method or module documents itself (its docstring); a constant documents itself with the string
literal right after its assignment in its module (the attribute-docstring convention of
Sphinx and PEP 257), found with :mod:`ast`. :func:`undocumented` lists every public name
without one (``tests/test_api.py`` fails on any); :func:`api_markdown` is the page.
"""

from __future__ import annotations

import ast
import importlib
import inspect
import itertools
import re
import sys
import types
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

PUBLIC = ("noisefx", "noisefx.noise", "noisefx.testing")


@dataclass(frozen=True)
class Entry:
    """One public name: where it is exported, what it is, its signature and its doc."""

    module: str             # the public module that exports it
    name: str               # dotted below the module for members (``Renderer.frame``)
    kind: str               # module, class, function, method, property, constant
    signature: str          # "(...)" for callables, " = value" for constants, "" otherwise
    doc: str                # "" when undocumented


def attribute_docs(module: types.ModuleType) -> dict[str, str]:
    """Names assigned at the top of ``module`` followed by a string literal: name -> doc."""
    try:
        tree = ast.parse(inspect.getsource(module))
    except (OSError, TypeError):
        return {}
    docs: dict[str, str] = {}
    body = tree.body
    for node, after in itertools.pairwise(body):
        if not (isinstance(after, ast.Expr) and isinstance(after.value, ast.Constant)
                and isinstance(after.value.value, str)):
            continue
        targets = node.targets if isinstance(node, ast.Assign) else \
            [node.target] if isinstance(node, ast.AnnAssign) else []
        for target in targets:
            if isinstance(target, ast.Name):
                docs[target.id] = inspect.cleandoc(after.value.value)
    return docs


def signature(obj: Any) -> str:
    """``obj``'s signature as source would write it (annotations unquoted, defaults as
    ``repr``; a class without its ``-> None``), or ""."""
    try:
        sig = inspect.signature(obj)
    except (TypeError, ValueError):
        return ""
    params = [p.replace(annotation=_unquoted(p.annotation)) for p in sig.parameters.values()]
    ret = inspect.Signature.empty if inspect.isclass(obj) else _unquoted(sig.return_annotation)
    return str(sig.replace(parameters=params, return_annotation=ret))


class _Source(str):
    """An annotation shown as written (``repr`` without quotes)."""

    def __repr__(self) -> str:
        return str(self)


def _unquoted(annotation: Any) -> Any:
    return _Source(annotation) if isinstance(annotation, str) else annotation


_ROLE = re.compile(r":(?:func|class|meth|mod|data|attr|exc):`~?([^`]+)`")


def markdown(doc: str) -> str:
    """A docstring's reST inline markup as Markdown: ``x`` and :role:`x` become `x`."""
    doc = _ROLE.sub(lambda m: f"`{m.group(1)}`", doc)
    return doc.replace("``", "`")


def _defined_in(value: Any) -> types.ModuleType | None:
    return sys.modules.get(getattr(value, "__module__", "") or "")


def _members(cls: type) -> Iterator[tuple[str, str, Any]]:
    for name, member in vars(cls).items():
        if name.startswith("_"):
            continue
        if isinstance(member, property):
            yield name, "property", member.fget
        elif inspect.isfunction(member):
            yield name, "method", member
        elif isinstance(member, classmethod | staticmethod):
            yield name, "method", member.__func__


def entries() -> list[Entry]:
    """Every public name of every module in :data:`PUBLIC`, in ``__all__`` order."""
    out: list[Entry] = []
    for module_name in PUBLIC:
        module = importlib.import_module(module_name)
        out.append(Entry(module_name, "", "module", "", inspect.getdoc(module) or ""))
        consts = attribute_docs(module)
        for name in module.__all__:
            value = getattr(module, name)
            if isinstance(value, types.ModuleType):
                out.append(Entry(module_name, name, "module", "", inspect.getdoc(value) or ""))
            elif inspect.isclass(value):
                out.append(Entry(module_name, name, "class", signature(value),
                                 inspect.cleandoc(value.__doc__) if value.__doc__ else ""))
                for member, kind, fn in _members(value):
                    sig = signature(fn) if kind == "method" else ""
                    out.append(Entry(module_name, f"{name}.{member}", kind, sig,
                                     inspect.getdoc(fn) or ""))
            elif callable(value):
                out.append(Entry(module_name, name, "function", signature(value),
                                 inspect.getdoc(value) or ""))
            else:
                home = _defined_in(value)
                doc = consts.get(name) or (attribute_docs(home).get(name, "") if home else "")
                shown = repr(value) if len(repr(value)) <= 100 else type(value).__name__
                out.append(Entry(module_name, name, "constant", f" = {shown}", doc))
    return out


def undocumented() -> list[str]:
    """``module.name`` of every public name without a docstring."""
    return [f"{e.module}.{e.name}".rstrip(".") for e in entries() if not e.doc.strip()]


INTRO = """\
The public API of noisefx: every name below is typed, documented and kept stable within a
minor version; everything else (`noisefx.scene`, `noisefx.effects`, `noisefx.gl`, ...) is
internal and may change in any release. The command line is the other public face
([cli.md](cli.md)). Examples: [examples/](../examples) and the README's "Use it from Python".
"""


def api_markdown() -> str:
    """The whole page docs/api.md (without the generated-by comment)."""
    lines = ["# Python API", "", INTRO]
    for e in entries():
        if e.kind == "module" and not e.name:
            lines += [f"## `{e.module}`", "", markdown(e.doc), ""]
            continue
        full = f"{e.module}.{e.name}"
        lines += [f"### `{full}{e.signature}`" if e.kind != "module" else f"### `{full}`",
                  "", f"*{e.kind}*", "", markdown(e.doc), ""]
    return "\n".join(lines).rstrip() + "\n"
