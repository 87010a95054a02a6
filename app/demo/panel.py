"""The artist panel: one ImGui window with the scene switcher, the frame statistics and a
widget for every key of every built pass (generated from the schema, :mod:`noisefx.demo.widgets`).

Each frame :meth:`Panel.draw` draws the window for the config shown and returns a
:class:`Change` (a new, validated config) when the user changed something, else None. Values
being dragged or typed stay *pending* (shown in their control, not applied) until no item is
active any more; then each is validated through the schema (:mod:`noisefx.demo.edits`) and
applied, or rejected: the one-line SceneError is shown in the panel and the old value stays.
The panel never touches GL or the scene host; the viewer rebuilds the host on a change.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from types import ModuleType
from typing import Any

import numpy as np

from noisefx.demo import edits
from noisefx.demo.panel_controls import draw_control
from noisefx.demo.widgets import Group, Key, Widget, start_value, widget_tree
from noisefx.scene.config import SceneConfig
from noisefx.scene.stats import FrameStats
from noisefx.schema.kinds import SceneError

WIDTH = 380.0                 # the window's first width, display units
MARGIN = 8.0
HISTORY = 120                 # frames in the frame-time plot
ERROR_COLOUR = (1.0, 0.45, 0.4, 1.0)


@dataclass(frozen=True)
class FrameInfo:
    """What the viewer tells the panel about the frame on screen."""

    index: int                       # the frame index shown
    fps: float                       # frames per second drawn (wall clock)
    frame_ms: float                  # wall time of the last frame, ms
    stats: FrameStats | None = None  # the host's last measured frame (host.collect_stats)
    scene: str = ""                  # the scene's name (a bundled one, or the file's stem)


@dataclass(frozen=True)
class Change:
    """A new validated config to show; ``scene`` is set when the user switched scenes;
    ``sets`` are the edits in it as the ``--set`` lines that replay them."""

    config: SceneConfig
    scene: str | None = None
    sets: tuple[str, ...] = ()


class Panel:
    """Draws the panel window and turns the user's edits into validated configs.

    ``scenes``: the bundled scene names offered; ``load``: name -> SceneConfig (a SceneError
    is shown like a rejected value); ``expand``: nested tables and entries start open (they
    start closed; the passes' sections always start open).
    """

    def __init__(self, imgui: ModuleType, scenes: Sequence[str],
                 load: Callable[[str], SceneConfig], expand: bool = False) -> None:
        self.imgui, self.scenes, self.load = imgui, list(scenes), load
        self.expand = expand
        self.error = ""
        self.pending: dict[Key, Any] = {}
        self.edit_log: list[str] = []      # the values edited, as replayable --set lines
        self.history: deque[float] = deque(maxlen=HISTORY)
        self.item_rects: dict[Key, tuple[float, float, float, float]] = {}
        self.window_rect = (0.0, 0.0, 0.0, 0.0)
        self._tree: tuple[SceneConfig | None, list[Group]] = (None, [])
        self._choices: dict[Key, tuple[str, ...]] = {}
        # drawn after the statistics (the viewer's time and camera controls); returns thunks
        # the viewer runs after the frame, collected in :attr:`commands`
        self.controls: Callable[[ModuleType], list[Callable[[], Any]]] | None = None
        self.commands: list[Callable[[], Any]] = []

    # -- the window ------------------------------------------------------------------------------

    def draw(self, config: SceneConfig, info: FrameInfo) -> Change | None:
        """Draw the window (inside an ImGui frame); the change the user made, if any."""
        imgui = self.imgui
        self.history.append(info.frame_ms)
        display = imgui.get_io().display_size
        imgui.set_next_window_pos((MARGIN, MARGIN), imgui.Cond_.first_use_ever)
        imgui.set_next_window_size((min(WIDTH, display.x - 2 * MARGIN),
                                    max(display.y - 2 * MARGIN, 50.0)),
                                   imgui.Cond_.first_use_ever)
        expanded, _ = imgui.begin("noisefx")
        change, requests = None, []
        if expanded:
            change = self._scene_combo(info)
            self._stats(info)
            if self.controls is not None:
                self.commands += self.controls(imgui)
            if self.error:
                imgui.push_text_wrap_pos(0.0)
                imgui.text_colored(ERROR_COLOUR, self.error)
                imgui.pop_text_wrap_pos()
            self._last_edit()
            imgui.push_item_width(-imgui.get_content_region_avail().x * 0.42)
            for group in self._groups(config):
                if imgui.collapsing_header(f"{group.title}##section",
                                           imgui.TreeNodeFlags_.default_open):
                    _tooltip(imgui, group.doc)
                    self._items(config, group.items, requests)
            imgui.pop_item_width()
        pos, size = imgui.get_window_pos(), imgui.get_window_size()
        self.window_rect = (pos.x, pos.y, size.x, size.y)
        imgui.end()
        if change is not None:
            self.pending.clear()
            return change
        return self._apply(config, requests)

    def _groups(self, config: SceneConfig) -> list[Group]:
        if self._tree[0] is not config:
            self._tree = (config, widget_tree(config))
            self._choices.clear()
        return self._tree[1]

    def _scene_combo(self, info: FrameInfo) -> Change | None:
        imgui = self.imgui
        names = self.scenes if info.scene in self.scenes else [info.scene, *self.scenes]
        picked = None
        opened = imgui.begin_combo("scene", info.scene, imgui.ComboFlags_.height_largest)
        if opened:
            for name in names:
                clicked, _ = imgui.selectable(name, name == info.scene)
                self._remember_item(("scene", name))
                if name == info.scene:
                    imgui.set_item_default_focus()
                if clicked:
                    picked = name
            imgui.end_combo()
        self._remember_item(("scene",))           # the combo itself (End restored it)
        _tooltip(imgui, "switch to a bundled scene (assets/scenes/)")
        if picked is None or picked == info.scene:
            return None
        try:
            config = self.load(picked)
        except SceneError as err:
            self.error = str(err)
            return None
        self.error = ""
        return Change(config, picked)

    def _stats(self, info: FrameInfo) -> None:
        imgui = self.imgui
        imgui.text_unformatted(f"{info.fps:5.1f} fps  {info.frame_ms:6.1f} ms  "
                               f"frame {info.index}")
        values = np.asarray(self.history, dtype=np.float32)
        imgui.plot_lines("##frame_ms", values, overlay_text=f"frame ms, last {len(values)}",
                         scale_min=0.0, graph_size=(-1.0, 40.0))
        stats = info.stats
        if stats is None:
            return
        total = max(stats.ms, 1e-9)
        if stats.steps:
            imgui.progress_bar(min(stats.step_ms / total, 1.0), (-1.0, 0.0),
                               f"{stats.steps} step(s) {stats.step_ms:.1f} ms")
        for p in stats.passes:
            imgui.progress_bar(min(p.ms / total, 1.0), (-1.0, 0.0),
                               f"{p.name} {p.ms:.1f} ms, {p.primitives} prims")
        _tooltip(imgui, f"measured frame {stats.index}: {stats.ms:.1f} ms in all "
                 "(each pass timed around ctx.finish())")

    # -- the schema's widgets --------------------------------------------------------------------

    def _items(self, config: SceneConfig, items: Sequence[Widget | Group],
               requests: list[Callable[[SceneConfig], SceneConfig]]) -> None:
        imgui = self.imgui
        for item in items:
            if isinstance(item, Group):
                self._open_next()
                if item.key and isinstance(item.key[-1], int):
                    self._entry(config, item, requests)
                elif imgui.tree_node(f"{item.title}##{_id(item.key)}"):
                    _tooltip(imgui, item.doc)
                    self._items(config, item.items, requests)
                    imgui.tree_pop()
                continue
            if item.control == "entries":
                self._entries(item, requests)
            else:
                self._widget(config, item)

    def _widget(self, config: SceneConfig, widget: Widget) -> None:
        imgui = self.imgui
        value = self.pending.get(widget.key, widget.value)
        if value is None and widget.optional and widget.control != "asset":
            # unset: its default applies (shown as the schema describes it)
            imgui.text_disabled(f"{widget.name}: {widget.default_doc or 'default'}")
            self._remember(widget)
            _tooltip(imgui, _doc(widget))
            imgui.same_line()
            if imgui.small_button(f"set##{widget.text}"):
                self.pending[widget.key] = start_value(widget)
            return
        choices = ()
        if widget.control == "combo":
            if widget.key not in self._choices:
                self._choices[widget.key] = edits.allowed_choices(config, widget.key,
                                                                  widget.choices)
            choices = self._choices[widget.key]
        changed, out = draw_control(imgui, widget, value, choices)
        self._remember(widget)
        _tooltip(imgui, _doc(widget))
        if changed:
            self.pending[widget.key] = out
        if widget.optional:
            imgui.same_line()
            if imgui.small_button(f"x##{widget.text}"):
                self.pending[widget.key] = None
            _tooltip(imgui, "unset: back to the default")

    def _entries(self, widget: Widget,
                 requests: list[Callable[[SceneConfig], SceneConfig]]) -> None:
        imgui = self.imgui
        imgui.text_unformatted(f"{widget.name}: {widget.value}")
        self._remember(widget)
        _tooltip(imgui, _doc(widget))
        imgui.same_line()
        most = widget.count[1]
        imgui.begin_disabled(most is not None and widget.value >= most)
        if imgui.small_button(f"add##{widget.text}"):
            requests.append(lambda c, key=widget.key: edits.add_entry(c, key))
        imgui.end_disabled()
        _tooltip(imgui, "add an entry with the default values")

    def _entry(self, config: SceneConfig, group: Group,
               requests: list[Callable[[SceneConfig], SceneConfig]]) -> None:
        imgui = self.imgui
        opened = imgui.tree_node(f"{group.title}##{_id(group.key)}")
        _tooltip(imgui, group.doc)
        imgui.same_line()
        if imgui.small_button(f"remove##{_id(group.key)}"):
            requests.append(lambda c, key=group.key: edits.remove_entry(c, key[:-1], key[-1]))
        if opened:
            self._items(config, group.items, requests)
            imgui.tree_pop()

    def _open_next(self) -> None:
        if self.expand:
            self.imgui.set_next_item_open(True, self.imgui.Cond_.once)

    def _remember(self, widget: Widget) -> None:
        self._remember_item(widget.key)

    def _remember_item(self, key: Key) -> None:
        """Where the last item was drawn (display coordinates), for tests driving the mouse."""
        lo, hi = self.imgui.get_item_rect_min(), self.imgui.get_item_rect_max()
        self.item_rects[key] = (lo.x, lo.y, hi.x, hi.y)

    # -- applying --------------------------------------------------------------------------------

    def _apply(self, config: SceneConfig,
               requests: list[Callable[[SceneConfig], SceneConfig]]) -> Change | None:
        """Validate the requests and, once no item is active, the pending values."""
        steps = list(requests)
        sets: tuple[str, ...] = ()
        if self.pending and not self.imgui.is_any_item_active():
            steps += [lambda c, k=k, v=v: edits.edit(c, k, v) for k, v in self.pending.items()]
            sets = tuple(edits.set_line(k, v) for k, v in self.pending.items())
            self.pending.clear()
        if not steps:
            return None
        new = config
        try:
            for step in steps:
                new = step(new)
        except SceneError as err:
            self.error = str(err)
            return None
        self.error = ""
        if new == config:
            return None
        self.edit_log += sets
        return Change(new, sets=sets)

    def _last_edit(self) -> None:
        """The last value edited, as the ``--set`` that replays it (the log's tooltip: all)."""
        if self.edit_log:
            self.imgui.text_disabled(f"--set {self.edit_log[-1]}")
            _tooltip(self.imgui, "the edits so far, replayable as --set:\n"
                     + "\n".join(self.edit_log[-20:]))


def _doc(widget: Widget) -> str:
    allowed = widget.kind.allowed() if hasattr(widget.kind, "allowed") else ""
    return f"{widget.text}: {widget.doc}" + (f"\nallowed: {allowed}" if allowed else "")


def _id(key: Key) -> str:
    return ".".join(str(p) for p in key)


def _tooltip(imgui: ModuleType, text: str) -> None:
    if text:
        imgui.set_item_tooltip(text)    # imgui_bundle passes it as "%s": no escaping
