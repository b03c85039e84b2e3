"""Menus (menu bars, menu buttons, context menus, nested submenus) and modal dialogs."""

from __future__ import annotations

from contextlib import contextmanager
from dataclasses import dataclass
from typing import Iterator, Sequence

from alpha_trace.envs.sim.kit import button, slug, states, text_width
from alpha_trace.envs.sim.state import SimState
from alpha_trace.envs.sim.widgets import DIALOG, POPUP, Frame, Handler, Widget

__all__ = ["MenuItem", "SEP", "menubar", "menu_button", "context_menu", "open_context", "popup_menu",
           "dialog", "close_dialog"]

ITEM_H, SEP_H = 26, 9


@dataclass(frozen=True, slots=True, kw_only=True)
class MenuItem:
    """One entry of a menu: an action, a submenu, or a separator."""

    label: str
    action: Handler | None = None
    sub: tuple[MenuItem, ...] = ()
    enabled: bool = True
    checked: bool | None = None
    shortcut: str = ""
    separator: bool = False


SEP = MenuItem(label="", separator=True)


def _toggle_menu(menu_id: str) -> Handler:
    def handler(state: SimState) -> None:
        state.dropdown = ""
        state.menu = () if state.menu[:1] == (menu_id,) else (menu_id,)
    return handler


def menubar(f: Frame, id: str, x: int, y: int, w: int,
            menus: Sequence[tuple[str, Sequence[MenuItem]]]) -> int:
    """A window's menu bar; returns its height."""
    h = 26
    f.add(Widget(id=id, role="menu-bar", name="", x=x, y=y, w=w, h=h, look="menubar"))
    cx = x + 6
    for title, items in menus:
        menu_id = f"{id}/{slug(title)}"
        tw = text_width(title) + 18
        opened = f.state.menu[:1] == (menu_id,)
        f.add(Widget(id=menu_id, role="menu", name=title, x=cx, y=y + 1, w=tw, h=h - 2, look="menubar-item",
                     states=states(True, "expanded" if opened else None), extra=("menubar",),
                     on_click=_toggle_menu(menu_id)))
        if opened:
            popup_menu(f, menu_id, items, cx, y + h, level=0)
        cx += tw
    return h


def menu_button(f: Frame, id: str, name: str, x: int, y: int, items: Sequence[MenuItem], *,
                icon: str = "kebab", w: int = 32, h: int = 28, look: str = "icon") -> Widget:
    """A button that opens a popup menu below it, right-aligned to it when near the screen edge."""
    opened = f.state.menu[:1] == (id,)
    widget = button(f, id, name, x, y, w=w, h=h, icon=icon, look=look, pressed=opened,
                    on=_toggle_menu(id))
    if opened:
        width = _menu_width(items)
        left = x + w - width if x + width > f.width - 4 else x
        popup_menu(f, id, items, left, y + h + 2, level=0)
    return widget


def open_context(menu_id: str) -> Handler:
    """A right-click handler that opens the context menu ``menu_id`` at the pointer."""
    def handler(state: SimState) -> None:
        state.dropdown = ""
        state.menu = (menu_id,)
        state.menu_at = state.pointer
    return handler


def context_menu(f: Frame, id: str, items: Sequence[MenuItem]) -> None:
    if f.state.menu[:1] == (id,):
        x, y = f.state.menu_at
        popup_menu(f, id, items, x + 2, y + 2, level=0)


def _menu_width(items: Sequence[MenuItem]) -> int:
    widest = max((text_width(i.label) + (text_width(i.shortcut) + 24 if i.shortcut else 0) for i in items),
                 default=60)
    return max(150, widest + 76)


def popup_menu(f: Frame, menu_id: str, items: Sequence[MenuItem], x: int, y: int, *, level: int) -> None:
    """Draw an open menu and, when one of its submenus is open, that submenu beside it."""
    s = f.state
    width = _menu_width(items)
    height = sum(SEP_H if i.separator else ITEM_H for i in items) + 8
    x = max(2, min(x, f.width - width - 2))
    y = max(2, min(y, f.height - height - 2))
    open_sub = s.menu[level + 1] if len(s.menu) > level + 1 else ""
    submenu: tuple[str, tuple[MenuItem, ...], int] | None = None
    with f.on_layer(POPUP):
        f.add(Widget(id=menu_id + ":popup", role="panel", x=x, y=y, w=width, h=height, look="popup",
                     a11y=False, opaque=True))
        cy = y + 4
        for item in items:
            if item.separator:
                f.add(Widget(id=f"{menu_id}:sep{cy}", role="separator", x=x + 6, y=cy, w=width - 12, h=SEP_H,
                             look="separator", a11y=False))
                cy += SEP_H
                continue
            item_id = f"{menu_id}/{slug(item.label)}"
            expanded = item_id == open_sub
            flags = ("expanded" if expanded else None, "checked" if item.checked else None)
            f.add(Widget(id=item_id, role="menu" if item.sub else "menu-item", name=item.label,
                         x=x + 3, y=cy, w=width - 6, h=ITEM_H, look="menuitem",
                         states=states(item.enabled, *flags),
                         extra=(item.shortcut, bool(item.sub), item.checked),
                         on_click=_item_handler(item, item_id, level) if item.enabled else None))
            if expanded and item.sub:
                submenu = (item_id, item.sub, cy - 4)
            cy += ITEM_H
    if submenu is not None:
        sub_id, sub_items, sub_y = submenu
        sub_x = x + width - 4
        if sub_x + _menu_width(sub_items) > f.width - 2:
            sub_x = x - _menu_width(sub_items) + 4
        popup_menu(f, sub_id, sub_items, sub_x, sub_y, level=level + 1)


def _item_handler(item: MenuItem, item_id: str, level: int) -> Handler:
    def handler(state: SimState) -> None:
        if item.sub:
            state.menu = state.menu[:level + 1] + (item_id,)
            return
        state.close_popups()
        if item.action is not None:
            item.action(state)
    return handler


def close_dialog(state: SimState) -> None:
    state.close_dialog()


@contextmanager
def dialog(f: Frame, id: str, title: str, w: int, h: int, *,
           on_cancel: Handler = close_dialog) -> Iterator[tuple[int, int, int, int]]:
    """A modal dialog centred on the screen; yields its content box (x, y, w, h).

    Dialogs stack: the n-th open dialog sits on layer DIALOG + n, and only the top one takes
    input (clicks elsewhere do nothing). Escape and the title bar's Close button cancel it.
    """
    s = f.state
    depth = s.dialogs.index(id) if id in s.dialogs else len(s.dialogs)
    x = (f.width - w) // 2 + 12 * depth
    y = max(8, (f.height - 40 - h) // 2 + 12 * depth)
    with f.on_layer(DIALOG + depth):
        f.add(Widget(id=id, role="dialog", name=title, x=x, y=y, w=w, h=h, look="dialog", opaque=True))
        button(f, id + ":close", "Close", x + w - 34, y + 4, w=28, h=24, icon="close", look="icon",
               on=on_cancel)
        f.key("escape", on_cancel)
        yield x + 16, y + 40, w - 32, h - 52
