"""A benchmark's typed options: a frozen dataclass whose fields are declared with
:func:`option`; the command line maps them to argparse (:func:`add_arguments`) and hands the
benchmark an instance (:func:`options_from`), so nothing below the CLI sees an
``argparse.Namespace``.

Each field's metadata says how it is spelled on the command line: its flags (``--count``;
none for a positional), the converter from text (``type``, raising ``ValueError`` or
``argparse.ArgumentTypeError`` with one line), an ``action`` (``store_true``,
``store_false``, ``append``), ``nargs``, ``metavar`` and the help. The field's default is the
option's. Converters shared by benchmarks and the CLI are here too.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from noisefx.schema.kinds import SceneError
from noisefx.schema.override import Override, parse_override

__all__ = ["OldSpelling", "OptionSpec", "add_arguments", "non_negative_int", "option",
           "options_from", "override_arg", "positive_int", "size_arg"]


@dataclass(frozen=True)
class OptionSpec:
    """How one field of an options dataclass is spelled on the command line."""

    help: str
    flags: tuple[str, ...] = ()           # empty: the field's name as --name (dashes)
    type: Callable[[str], Any] | None = None
    action: str | None = None             # "store_true", "store_false", "append"
    nargs: str | None = None              # "+" for a positional list
    metavar: str | None = None
    positional: bool = False
    old_flags: tuple[str, ...] = ()       # spellings kept for one release (OldSpelling)


class OldSpelling(argparse.Action):
    """An option's old spelling, kept for one release: hidden from the help, it stores like
    the new one (``new``) and says so in one line on stderr."""

    def __init__(self, option_strings: list[str], dest: str, new: str = "",
                 **kwargs: Any) -> None:
        super().__init__(option_strings, dest, **{**kwargs, "help": argparse.SUPPRESS})
        self.new = new

    def __call__(self, parser: argparse.ArgumentParser, namespace: object,
                 values: Any, option_string: str | None = None) -> None:
        print(f"{parser.prog}: note: {option_string} is now {self.new} (the old spelling "
              "goes in the next release)", file=sys.stderr)
        setattr(namespace, self.dest, values)


def option(default: Any, help: str, *, flags: tuple[str, ...] = (),
           type: Callable[[str], Any] | None = None, action: str | None = None,
           nargs: str | None = None, metavar: str | None = None,
           positional: bool = False, old_flags: tuple[str, ...] = ()) -> Any:
    """A field of an options dataclass with its command-line spelling (see the module)."""
    spec = OptionSpec(help, flags, type, action, nargs, metavar, positional, old_flags)
    if isinstance(default, list):    # an appended option's default: a fresh list each time
        return field(default_factory=lambda: list(default), metadata={"option": spec})
    return field(default=default, metadata={"option": spec})


def _default(f: dataclasses.Field) -> Any:
    if f.default is not dataclasses.MISSING:
        return f.default
    if f.default_factory is not dataclasses.MISSING:
        return f.default_factory()
    return None


def add_arguments(parser: argparse.ArgumentParser, cls: type) -> None:
    """One argparse argument per field of the options dataclass ``cls``."""
    for f in dataclasses.fields(cls):
        spec: OptionSpec = f.metadata["option"]
        kwargs: dict[str, Any] = {"help": spec.help}
        if spec.action in ("store_true", "store_false"):
            kwargs["action"] = spec.action
        else:
            kwargs.update(type=spec.type, metavar=spec.metavar, default=_default(f))
            if spec.action:
                kwargs["action"] = spec.action
            if spec.nargs:
                kwargs["nargs"] = spec.nargs
        if spec.positional:
            parser.add_argument(f.name, **kwargs)
            continue
        flags = spec.flags or (f"--{f.name.replace('_', '-')}",)
        parser.add_argument(*flags, dest=f.name, **kwargs)
        for old in spec.old_flags:
            parser.add_argument(old, dest=f.name, type=spec.type, action=OldSpelling,
                                new=flags[0], default=argparse.SUPPRESS)


def options_from(cls: type, values: Mapping[str, Any]) -> Any:
    """An instance of the options dataclass ``cls`` from parsed values (argparse's ``vars``):
    lists become tuples, so the options are frozen all through."""
    return cls(**{f.name: _frozen(values.get(f.name, _default(f)))
                  for f in dataclasses.fields(cls)})


def _frozen(value: Any) -> Any:
    return tuple(value) if isinstance(value, list) else value


# -- converters (argparse ``type=``; the CLI uses the same) -----------------------------------

def non_negative_int(text: str) -> int:
    """An integer >= 0."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {value}")
    return value


def positive_int(text: str) -> int:
    """An integer >= 1."""
    value = non_negative_int(text)
    if value == 0:
        raise argparse.ArgumentTypeError("must be >= 1")
    return value


def size_arg(text: str) -> tuple[int, int]:
    """``WIDTHxHEIGHT``."""
    parts = text.lower().split("x")
    if len(parts) != 2 or not all(p.strip().isdigit() for p in parts):
        raise argparse.ArgumentTypeError(f"size must be WIDTHxHEIGHT like 256x144, got {text!r}")
    return int(parts[0]), int(parts[1])


def override_arg(text: str) -> Override:
    """``section.key=value`` as an :class:`~noisefx.schema.override.Override` (the string
    stays at the command line)."""
    try:
        return parse_override(text)
    except SceneError as exc:
        raise argparse.ArgumentTypeError(exc.allowed) from None
