"""The element model: widgets with geometry, roles and handlers, collected into a frame."""

from __future__ import annotations

# A frame is rebuilt from the state after every action (immediate mode). Widgets live on layers
# painted and hit-tested in order: the desktop and its windows, modal dialogs (one layer per open
# dialog), and popups (menus and open drop-down lists).

from contextlib import contextmanager
from dataclasses import dataclass, replace
from typing import Callable, Iterator, NamedTuple

from alpha_trace.a11y import A11yNode
from alpha_trace.envs.sim.state import SimState

__all__ = ["Handler", "KeyHandler", "TextHandler", "DragHandler", "Paint", "Widget", "Pane", "Frame",
           "BASE", "DIALOG", "POPUP"]

Handler = Callable[[SimState], None]
KeyHandler = Callable[[SimState, str], bool]  # returns True when it used the key
TextHandler = Callable[[SimState, str], None]
DragHandler = Callable[[SimState, int, int, int, int, str], None]  # from, to, id under the drop

BASE, DIALOG, POPUP = 0, 1, 100  # dialog n of a stack sits on layer DIALOG + n


class Paint(NamedTuple):
    """What the renderer needs of one widget: everything that changes pixels, nothing that does not."""

    look: str
    name: str
    value: str
    states: tuple[str, ...]
    x: int
    y: int
    w: int
    h: int
    extra: tuple[object, ...]


@dataclass(frozen=True, slots=True, kw_only=True)
class Widget:
    """One element on screen. ``look`` picks how it is drawn; ``role`` how it is announced."""

    id: str
    role: str
    name: str = ""
    value: str = ""
    x: int = 0
    y: int = 0
    w: int = 0
    h: int = 0
    states: tuple[str, ...] = ("enabled",)
    look: str = ""
    extra: tuple[object, ...] = ()  # drawing hints: icon name, colours, scroll geometry
    layer: int = BASE
    a11y: bool = True
    opaque: bool = False  # hides the lower-layer widgets it fully covers
    focusable: bool = False
    select_on_focus: bool = False
    on_click: Handler | None = None
    on_double: Handler | None = None
    on_context: Handler | None = None
    on_drag: DragHandler | None = None
    on_enter: Handler | None = None
    on_key: KeyHandler | None = None
    on_text: TextHandler | None = None

    @property
    def enabled(self) -> bool:
        return "disabled" not in self.states

    @property
    def editable(self) -> bool:
        return "editable" in self.states and self.enabled

    def contains(self, px: int, py: int) -> bool:
        return self.x <= px < self.x + self.w and self.y <= py < self.y + self.h

    def covers(self, other: Widget) -> bool:
        return (self.x <= other.x and self.y <= other.y and other.x + other.w <= self.x + self.w
                and other.y + other.h <= self.y + self.h)

    def node(self) -> A11yNode:
        return A11yNode(role=self.role, name=self.name, value=self.value, states=self.states,
                        x=self.x, y=self.y, w=self.w, h=self.h)

    def display(self) -> Paint:
        return Paint(self.look or self.role, self.name, self.value, self.states, self.x, self.y, self.w,
                     self.h, self.extra)


@dataclass(frozen=True, slots=True, kw_only=True)
class Pane:
    """A scrollable region whose content moves in whole rows."""

    id: str
    x: int
    y: int
    w: int
    h: int
    rows: int
    visible: int
    layer: int = BASE
    step: int = 3  # rows per wheel click

    def contains(self, px: int, py: int) -> bool:
        return self.x <= px < self.x + self.w and self.y <= py < self.y + self.h

    @property
    def max_offset(self) -> int:
        return max(0, self.rows - self.visible)


class Frame:
    """The widgets of one screen, built from a state; also its panes and keyboard shortcuts."""

    def __init__(self, state: SimState) -> None:
        self.state = state
        self.width, self.height = state.width, state.height
        self.widgets: list[Widget] = []
        self.panes: list[Pane] = []
        self.keys: dict[tuple[int, str], Handler] = {}
        self.layer = BASE

    @contextmanager
    def on_layer(self, layer: int) -> Iterator[None]:
        outer, self.layer = self.layer, max(self.layer, layer)
        try:
            yield
        finally:
            self.layer = outer

    def add(self, widget: Widget) -> Widget:
        if widget.layer != self.layer:
            widget = replace(widget, layer=self.layer)
        self.widgets.append(widget)
        return widget

    def pane(self, pane: Pane) -> Pane:
        if pane.layer != self.layer:
            pane = replace(pane, layer=self.layer)
        self.panes.append(pane)
        return pane

    def key(self, combo: str, handler: Handler) -> None:
        """A shortcut active while no higher layer is open."""
        self.keys[(self.layer, combo)] = handler

    # -- queries ---------------------------------------------------------------------------
    def ordered(self) -> list[Widget]:
        """Widgets in paint order: by layer, then in the order they were added."""
        return sorted(self.widgets, key=lambda w: w.layer)

    @property
    def top_layer(self) -> int:
        return max((w.layer for w in self.widgets), default=BASE)

    def find(self, widget_id: str) -> Widget | None:
        for widget in self.widgets:
            if widget.id == widget_id:
                return widget
        return None

    def hit(self, px: int, py: int, layer: int | None = None) -> Widget | None:
        """The topmost widget under a point, optionally only on one layer."""
        for widget in reversed(self.ordered()):
            if (layer is None or widget.layer == layer) and widget.contains(px, py):
                return widget
        return None

    def a11y_nodes(self) -> list[A11yNode]:
        """Visible widgets only: one fully hidden under an opaque widget painted later is left out."""
        ordered = self.ordered()
        covers = [(i, w) for i, w in enumerate(ordered) if w.opaque]
        nodes = []
        for i, widget in enumerate(ordered):
            if not widget.a11y:
                continue
            if any(j > i and c.covers(widget) for j, c in covers):
                continue
            nodes.append(widget.node())
        return nodes

    def display_list(self) -> tuple[Paint, ...]:
        return tuple(w.display() for w in self.ordered())

