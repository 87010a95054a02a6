"""One ImGui control per :class:`~noisefx.demo.widgets.Widget` (the drawing half of the panel).

:func:`draw_control` draws the widget's control for a value and returns ``(changed, value)``;
the value is already :func:`~noisefx.demo.widgets.clamp`-ed into the kind's range (ImGui's
``AlwaysClamp`` also clamps Ctrl+click typing, but in float32: 1.95 becomes 1.9500000477, out of
a 1..1.95 range, so the clamp that counts is ours, in float64). Sliders and drags keep ImGui's
own precision (``NoRoundToFormat``); drags move by 1 % of the value per pixel.
"""

from __future__ import annotations

from types import ModuleType
from typing import Any

from noisefx.demo.widgets import Widget, clamp, shown_path
from noisefx.scene.sections import MIN_SCALE, UPSCALERS

FLT_MAX = 3.4028234663852886e38
FORMAT = "%.5g"
DRAG_SHARE = 0.01            # a drag moves this share of the value per pixel
DRAG_FLOOR = 1e-4            # ... and at least this much


def draw_control(imgui: ModuleType, widget: Widget, value: Any,
                 choices: tuple[str, ...] = ()) -> tuple[bool, Any]:
    """Draw ``widget``'s control showing ``value``; ``(changed, new clamped value)``."""
    label = f"{widget.name}##{widget.text}"
    flags = imgui.SliderFlags_.always_clamp | imgui.SliderFlags_.no_round_to_format
    c = widget.control
    lo, hi = widget.lo, widget.hi
    if c == "checkbox":
        changed, out = imgui.checkbox(label, bool(value))
    elif c == "combo":
        items = list(choices or widget.choices)
        if value not in items:
            items = [value, *items]
        changed, index = imgui.combo(label, items.index(value), items)
        out = items[index]
    elif c == "slider_int":
        changed, out = imgui.slider_int(label, int(value), int(lo), int(hi), "%d", flags)
    elif c == "drag_int":
        speed = max(1.0, abs(int(value)) * DRAG_SHARE)
        changed, out = imgui.drag_int(label, int(value), speed, int(lo), int(hi), "%d", flags)
    elif c in ("slider", "slider_log"):
        if c == "slider_log":
            flags |= imgui.SliderFlags_.logarithmic
        changed, out = imgui.slider_float(label, float(value), lo, hi, FORMAT, flags)
    elif c == "drag":
        changed, out = imgui.drag_float(label, float(value), _speed([value]), *_bounds(lo, hi),
                                        FORMAT, flags)
    elif c == "color":
        changed, out = imgui.color_edit3(label, [float(v) for v in value],
                                         imgui.ColorEditFlags_.float)
    elif c == "drag_vec":
        changed, out = _drag_vec(imgui, label, widget, list(value), flags)
    elif c == "list":
        changed, out = _list(imgui, widget, list(value), flags)
    elif c == "asset":
        imgui.text_unformatted(f"{widget.name}: {shown_path(value, widget.default_doc)}")
        return False, value
    else:
        raise ValueError(f"unknown control {c!r}")
    return changed, clamp(widget, out) if changed else value


def draw_render_scale(imgui: ModuleType, scale: float, upscaler: str
                      ) -> tuple[bool, float, str]:
    """The render scale's slider (``render.scale``, MIN_SCALE..1, clamped in float64) and the
    upscaler's combo; ``(changed, scale, upscaler)``."""
    flags = imgui.SliderFlags_.always_clamp | imgui.SliderFlags_.no_round_to_format
    moved, new_scale = imgui.slider_float("render scale", float(scale), MIN_SCALE, 1.0, "%.3g",
                                          flags)
    imgui.set_item_tooltip("render.scale: the passes draw at this share of the window's size "
                           "per side and the output step upscales (1: no upscale)")
    items = list(UPSCALERS)
    picked, index = imgui.combo("upscaler", items.index(upscaler) if upscaler in items else 0,
                                items)
    imgui.set_item_tooltip("render.upscaler below scale 1: edge-adaptive + sharpen, "
                           "edge-adaptive, or plain bilinear")
    new_scale = min(max(float(new_scale), MIN_SCALE), 1.0)
    return moved or picked, new_scale, items[index]


def _speed(values: list[Any]) -> float:
    return max(max((abs(float(v)) for v in values), default=0.0) * DRAG_SHARE, DRAG_FLOOR)


def _bounds(lo: float | None, hi: float | None) -> tuple[float, float]:
    return (-FLT_MAX if lo is None else lo), (FLT_MAX if hi is None else hi)


def _drag_vec(imgui: ModuleType, label: str, widget: Widget, values: list[Any],
              flags: int) -> tuple[bool, list[Any]]:
    n = len(values)
    ints = all(isinstance(v, int) and not isinstance(v, bool) for v in values)
    if n in (2, 3, 4):
        if ints:
            fn = getattr(imgui, f"drag_int{n}")
            speed = max(1.0, _speed(values))
            return fn(label, [int(v) for v in values], speed, int(widget.lo), int(widget.hi),
                      "%d", flags)
        fn = getattr(imgui, f"drag_float{n}")
        return fn(label, [float(v) for v in values], _speed(values),
                  *_bounds(widget.lo, widget.hi), FORMAT, flags)
    changed, out = False, list(values)             # any other length: one drag each
    for i, v in enumerate(values):
        step, out[i] = imgui.drag_float(f"{label}[{i}]", float(v), _speed([v]),
                                        *_bounds(widget.lo, widget.hi), FORMAT, flags)
        changed |= step
    return changed, out


def _list(imgui: ModuleType, widget: Widget, values: list[Any], flags: int
          ) -> tuple[bool, list[Any]]:
    """A variable-length array: one drag per element, then - / + within its lengths."""
    changed, out = False, list(values)
    imgui.text_unformatted(f"{widget.name} ({len(values)})")
    for i, v in enumerate(values):
        step, out[i] = imgui.drag_float(f"[{i}]##{widget.text}", float(v), _speed([v]),
                                        *_bounds(widget.lo, widget.hi), FORMAT, flags)
        changed |= step
    least, most = widget.count
    imgui.begin_disabled(len(out) <= least)
    if imgui.small_button(f"-##{widget.text}"):
        out, changed = out[:-1], True
    imgui.end_disabled()
    imgui.same_line()
    imgui.begin_disabled(most is not None and len(out) >= most)
    if imgui.small_button(f"+##{widget.text}"):
        out, changed = [*out, out[-1] if out else 0.0], True
    imgui.end_disabled()
    return changed, out
