"""The panel's widgets, generated from the scene schema (no ImGui here: pure data).

For every key of every built pass's section (:func:`widget_tree`) one :class:`Widget`, chosen by
the key's kind (:mod:`noisefx.schema.kinds`) and range, with its doc string as the tooltip (but
the keys an entry's shape does not use: ``UsedBy`` rules, :func:`noisefx.schema.fields.
unused_keys`):

=====================  ===================================================================
kind                   control
=====================  ===================================================================
Bool                   ``checkbox``
Choice                 ``combo``
Int                    ``slider_int`` (at most :data:`INT_SLIDER_SPAN` steps), else ``drag_int``
Float                  ``slider_log`` where the range spans decades (max/min >= 100, min > 0;
                       an open bound at 0 starts at :data:`OPEN_FRACTION` of the range),
                       ``slider`` for other closed ranges up to :data:`SLIDER_SPAN` wide,
                       ``drag`` (speed scaled to the value) for wider, half-open or open ones
Vec                    ``color`` for a colour (3 floats in 0..1, labelled RGB or named
                       colour/color), else ``drag_vec``
List                   ``list`` (one drag per element; add/remove within its lengths)
Asset                  ``asset`` (the path as text)
Tables                 ``entries`` (add/remove, within ``most``), then each entry's widgets
Table                  no widget of its own: a group holding its keys' widgets
=====================  ===================================================================

:func:`clamp` keeps what a control produced inside the kind's range, and :mod:`noisefx.demo.edits`
validates every change through the schema before it is applied. A new effect gets its widgets
for free: nothing here names a pass or a key.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from noisefx.paths import ASSETS_ROOT
from noisefx.scene.config import SceneConfig
from noisefx.schema.fields import Spec, items_kind, spec_fields, unused_keys
from noisefx.schema.kinds import Asset, Bool, Choice, Float, Int, List, Table, Tables, Vec

# a TOML key path: ("fire", "units", 0, "size"), ("occluders", 1, "center")
Key = tuple[str | int, ...]

INT_SLIDER_SPAN = 1000        # an Int range with more steps than this is a drag
SLIDER_SPAN = 100.0           # a closed Float range wider than this (and not log) is a drag
LOG_RATIO = 100.0             # max/min at which a positive range gets a log slider
OPEN_FRACTION = 1e-9          # an open lower bound starts this share of the range above it
INT32 = (-(2**31), 2**31 - 1)  # ImGui's int widgets hold 32-bit ints
COLOUR_WORDS = ("color", "colour")


@dataclass(frozen=True)
class Widget:
    """One control of the panel: the key it edits, how, within which range, and its tooltip.

    ``lo``/``hi``: the control's range (None: unbounded on that side); ``value``: the key's
    value now (None: unset, its default applies: ``optional`` keys only); ``choices``: a combo's
    values; ``count``: a ``list``'s / an ``entries``' length limits.
    """

    key: Key
    control: str
    kind: Any
    doc: str
    value: Any
    lo: float | None = None
    hi: float | None = None
    optional: bool = False
    default_doc: str = ""
    choices: tuple[str, ...] = ()
    count: tuple[int, int | None] = (0, None)

    @property
    def name(self) -> str:
        """The key's last name (``size``), or ``units[0]``-style for an entry."""
        return str(self.key[-1])

    @property
    def text(self) -> str:
        """The dotted key as messages write it: ``fire.units[0].size``."""
        return key_text(self.key)


@dataclass
class Group:
    """A section, a nested table or one entry of an array of tables (its key ends in the
    entry's index), holding its items in field order: widgets and groups."""

    key: Key
    title: str
    doc: str = ""
    items: list[Widget | Group] = field(default_factory=list)


def key_text(key: Sequence[str | int]) -> str:
    """``("fire", "units", 0, "size")`` -> ``"fire.units[0].size"``."""
    text = ""
    for part in key:
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else part)
    return text


def widget_tree(config: SceneConfig) -> list[Group]:
    """One group per built pass (draw order), holding the widgets of all its keys."""
    groups = []
    for name, section in config.pass_sections().items():
        cls = type(section)
        group = Group((name,), name, (cls.__doc__ or "").strip())
        items = items_kind(cls)
        if items is not None:           # [[occluders]]: the section is the array
            field_name = cls.ITEMS
            spec = next(f.metadata["spec"] for f in spec_fields(cls) if f.name == field_name)
            group.items.extend(_tables((name,), spec, getattr(section, field_name)))
        else:
            group.items.extend(_fields((name,), section))
        groups.append(group)
    return groups


def panel_widgets(config: SceneConfig) -> list[Widget]:
    """Every widget the panel makes for ``config``, in drawing order (flattened groups)."""

    def walk(items: Sequence[Widget | Group]) -> Iterator[Widget]:
        for item in items:
            if isinstance(item, Group):
                yield from walk(item.items)
            else:
                yield item

    return list(walk(widget_tree(config)))


def _fields(prefix: Key, obj: Any) -> Iterator[Widget | Group]:
    fields = spec_fields(type(obj))
    hidden = unused_keys(type(obj), {f.name: getattr(obj, f.name) for f in fields})
    for f in fields:
        if f.name in hidden:            # a key its shape does not use: no control
            continue
        spec: Spec = f.metadata["spec"]
        value = getattr(obj, f.name)
        key = (*prefix, f.name)
        if isinstance(spec.kind, Table):
            yield Group(key, f.name, spec.doc, list(_fields(key, value)))
        elif isinstance(spec.kind, Tables):
            yield from _tables(key, spec, value)
        else:
            yield make_widget(key, spec, value)


def _tables(key: Key, spec: Spec, entries: Sequence[Any]) -> Iterator[Widget | Group]:
    kind: Tables = spec.kind
    yield Widget(key, "entries", kind, spec.doc, len(entries), count=(0, kind.most))
    for i, entry in enumerate(entries):
        entry_key = (*key, i)
        yield Group(entry_key, f"{key_text(key[-1:])}[{i}]", (type(entry).__doc__ or "").strip(),
                    list(_fields(entry_key, entry)))


def make_widget(key: Key, spec: Spec, value: Any) -> Widget:
    """The widget of one leaf key (any kind but Table and Tables)."""
    kind = spec.kind
    common = {"key": key, "kind": kind, "doc": spec.doc, "value": value,
              "optional": spec.default is None, "default_doc": spec.default_doc}
    if isinstance(kind, Bool):
        return Widget(control="checkbox", **common)
    if isinstance(kind, Choice):
        return Widget(control="combo", choices=tuple(kind.values), **common)
    if isinstance(kind, Int):
        lo, hi = max(kind.lo, INT32[0]), min(kind.hi, INT32[1])
        control = "slider_int" if hi - lo <= INT_SLIDER_SPAN else "drag_int"
        return Widget(control=control, lo=lo, hi=hi, **common)
    if isinstance(kind, Float):
        control, lo, hi = float_control(kind)
        return Widget(control=control, lo=lo, hi=hi, **common)
    if isinstance(kind, Vec):
        lo, hi = _element_range(kind.elem)
        colour = is_colour(str(key[-1]), kind)
        return Widget(control="color" if colour else "drag_vec", lo=lo, hi=hi, **common)
    if isinstance(kind, List):
        lo, hi = _element_range(kind.elem)
        return Widget(control="list", lo=lo, hi=hi, count=(kind.lo, kind.hi), **common)
    if isinstance(kind, Asset):
        return Widget(control="asset", **common)
    raise TypeError(f"{key_text(key)}: no widget for kind {type(kind).__name__}")


def float_control(kind: Float) -> tuple[str, float | None, float | None]:
    """(control, lo, hi) of a Float: the control's range keeps an open bound out."""
    lo, hi = kind.lo, kind.hi
    if lo is not None and kind.lo_open:
        # one significant digit: an open 0..1e3 starts at 1e-6, not 1.0000000000000002e-06
        lo = (lo + float(f"{(hi - lo) * OPEN_FRACTION:.1g}") if hi is not None
              else math.nextafter(lo, math.inf))
    if lo is None or hi is None:
        return "drag", lo, hi
    if lo > 0 and hi / lo >= LOG_RATIO:
        return "slider_log", lo, hi
    if hi - lo <= SLIDER_SPAN:
        return "slider", lo, hi
    return "drag", lo, hi


def _element_range(elem: Float | Int) -> tuple[float | None, float | None]:
    if isinstance(elem, Int):
        return max(elem.lo, INT32[0]), min(elem.hi, INT32[1])
    _, lo, hi = float_control(elem)
    return lo, hi


def is_colour(name: str, kind: Vec) -> bool:
    """A colour: 3 floats in 0..1 that the schema labels RGB or names colour/color."""
    elem = kind.elem
    in_unit = (isinstance(elem, Float) and elem.lo is not None and elem.hi is not None
               and elem.lo >= 0.0 and elem.hi <= 1.0)
    named = kind.label == "RGB" or any(w in name.lower() for w in COLOUR_WORDS)
    return kind.n == 3 and in_unit and named


# -- values ------------------------------------------------------------------------------------

def clamp(widget: Widget, value: Any) -> Any:
    """``value`` from a control, brought inside the widget's kind (numbers clamped to the range,
    ints rounded, vectors per element, float32 noise rounded to 7 digits); the schema still
    checks it (rules, non-zero vectors, ...) before it is applied."""
    kind = widget.kind
    if isinstance(kind, Bool):
        return bool(value)
    if isinstance(kind, Choice):
        return value if value in kind.values else widget.value
    if isinstance(kind, (Int, Float)):
        return _clamp_number(kind, widget.lo, widget.hi, value)
    if isinstance(kind, Vec):
        return [_clamp_number(kind.elem, widget.lo, widget.hi, v) for v in list(value)[:kind.n]]
    if isinstance(kind, List):
        items = list(value)[: kind.hi]
        return [_clamp_number(kind.elem, widget.lo, widget.hi, v) for v in items]
    return value


def _clamp_number(kind: Float | Int, lo: float | None, hi: float | None, value: Any) -> Any:
    if isinstance(kind, Int):
        x = round(float(value)) if math.isfinite(float(value)) else (lo or 0)
        return int(min(max(x, lo if lo is not None else x), hi if hi is not None else x))
    x = float(value)
    if not math.isfinite(x):
        x = lo if lo is not None else (hi if hi is not None else 0.0)
    x = float(f"{x:.7g}")                     # ImGui's float32: 0.35 stays 0.35
    if lo is not None and x < lo:
        x = lo
    if hi is not None and x > hi:
        x = hi
    return x


def start_value(widget: Widget) -> Any:
    """A valid first value for an optional key that is unset now (the control's range
    clamped around 1, one element for a list)."""
    kind = widget.kind
    if isinstance(kind, List):
        return clamp(widget, [1.0] * max(kind.lo, 1))
    if isinstance(kind, Vec):
        return clamp(widget, [1.0] * kind.n)
    if isinstance(kind, (Int, Float)):
        return clamp(widget, 1 if isinstance(kind, Int) else 1.0)
    if isinstance(kind, Choice):
        return kind.values[0]
    if isinstance(kind, Bool):
        return False
    return ""


def shown_path(path: Path | None, default_doc: str = "") -> str:
    """An asset path as the panel shows it: relative to the bundled assets when inside them."""
    if path is None:
        return default_doc.replace("`", "") or "none"
    try:
        return str(Path(path).resolve().relative_to(ASSETS_ROOT.resolve()))
    except ValueError:
        return str(path)
