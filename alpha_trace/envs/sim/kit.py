"""Widget builders shared by the simulated applications: buttons, fields, toggles, lists, tabs."""

from __future__ import annotations

import re
from typing import Callable, NamedTuple, Sequence

from alpha_trace.envs.sim.state import SimState
from alpha_trace.envs.sim.text import LOOK_SIZES, text_width
from alpha_trace.envs.sim.widgets import POPUP, Frame, Handler, Pane, Widget

__all__ = ["Row", "text_width", "slug", "states", "button", "label", "panel", "textfield",
           "checkbox", "radio", "switch", "combo", "tabs", "list_view", "scrollbar", "slider", "setter"]


class Row(NamedTuple):
    """One list row: a key the handlers get, what is shown, and an icon hint."""

    key: str
    name: str
    value: str = ""
    icon: str = ""


def slug(text: str) -> str:
    return re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-") or "item"


def states(enabled: bool = True, *flags: str | None) -> tuple[str, ...]:
    out = ["enabled" if enabled else "disabled"]
    out.extend(f for f in flags if f)
    return tuple(out)


def setter(key: str, value: object) -> Handler:
    def handler(state: SimState) -> None:
        state.v[key] = value
    return handler


def button(f: Frame, id: str, name: str, x: int, y: int, *, w: int = 0, h: int = 28,
           on: Handler | None = None, enabled: bool = True, look: str = "button", icon: str = "",
           role: str = "push-button", pressed: bool = False, value: str = "") -> Widget:
    if not w:
        w = 32 if icon and look == "icon" else text_width(name) + 26
    return f.add(Widget(id=id, role=role, name=name, value=value, x=x, y=y, w=w, h=h, look=look,
                        states=states(enabled, "pressed" if pressed else None), extra=(icon,),
                        on_click=on if enabled else None))


def label(f: Frame, id: str, text: str, x: int, y: int, *, w: int = 0, h: int = 22,
          look: str = "label", size: int = 13, role: str = "label", a11y: bool = True) -> Widget:
    size = LOOK_SIZES.get(look, size)
    return f.add(Widget(id=id, role=role, name=text, x=x, y=y, w=w or text_width(text, size) + 6,
                        h=h, look=look, extra=(size,), a11y=a11y))


def panel(f: Frame, id: str, x: int, y: int, w: int, h: int, *, colour: tuple[int, int, int],
          name: str = "", role: str = "panel", a11y: bool = False, border: bool = False,
          opaque: bool = False) -> Widget:
    return f.add(Widget(id=id, role=role, name=name, x=x, y=y, w=w, h=h, look="panel",
                        extra=(colour, border), a11y=a11y, opaque=opaque))


def textfield(f: Frame, id: str, name: str, x: int, y: int, w: int, *, h: int = 28,
              placeholder: str = "", on_enter: Handler | None = None, enabled: bool = True,
              select_on_focus: bool = False, look: str = "textfield") -> Widget:
    s = f.state
    text = s.text.get(id, "")
    focused = s.focus == id
    caret = s.caret.get(id, len(text)) if focused else -1
    selected = s.select_all == id and bool(text)
    return f.add(Widget(id=id, role="text-field", name=name, value=text, x=x, y=y, w=w, h=h, look=look,
                        states=states(enabled, "editable" if enabled else None,
                                      "focused" if focused else None, "selected" if selected else None),
                        extra=(placeholder, caret, selected), focusable=enabled,
                        select_on_focus=select_on_focus, on_enter=on_enter if enabled else None))


def checkbox(f: Frame, id: str, name: str, x: int, y: int, key: str, *, enabled: bool = True,
             on: Handler | None = None) -> Widget:
    checked = bool(f.state.v.get(key))

    def toggle(state: SimState) -> None:
        state.v[key] = not bool(state.v.get(key))
        if on is not None:
            on(state)

    return f.add(Widget(id=id, role="check-box", name=name, x=x, y=y, w=text_width(name) + 30, h=24,
                        look="checkbox", states=states(enabled, "checked" if checked else None),
                        on_click=toggle if enabled else None))


def radio(f: Frame, id: str, name: str, x: int, y: int, key: str, option: str, *,
          enabled: bool = True) -> Widget:
    checked = f.state.v.get(key) == option
    return f.add(Widget(id=id, role="radio-button", name=name, x=x, y=y, w=text_width(name) + 30, h=24,
                        look="radio", states=states(enabled, "checked" if checked else None),
                        on_click=setter(key, option) if enabled else None))


def switch(f: Frame, id: str, name: str, x: int, y: int, key: str, *, enabled: bool = True) -> Widget:
    on = bool(f.state.v.get(key))

    def toggle(state: SimState) -> None:
        state.v[key] = not bool(state.v.get(key))

    return f.add(Widget(id=id, role="toggle-button", name=name, x=x, y=y, w=46, h=24, look="switch",
                        states=states(enabled, "checked" if on else None, "on" if on else None),
                        on_click=toggle if enabled else None))


def combo(f: Frame, id: str, name: str, x: int, y: int, w: int, key: str, options: Sequence[str], *,
          enabled: bool = True, on_change: Callable[[SimState, str], None] | None = None) -> Widget:
    s = f.state
    current = str(s.v.get(key, ""))
    is_open = s.dropdown == id

    def toggle(state: SimState) -> None:
        state.dropdown = "" if state.dropdown == id else id
        state.menu = ()

    box = f.add(Widget(id=id, role="combo-box", name=name, value=current, x=x, y=y, w=w, h=28,
                       look="combo", states=states(enabled, "expanded" if is_open else None),
                       on_click=toggle if enabled else None))
    if is_open:
        row_h = 26
        height = row_h * len(options) + 6
        top = y + 30 if y + 30 + height <= f.height - 4 else max(4, y - height - 2)
        with f.on_layer(POPUP):
            f.add(Widget(id=id + ":list", role="list", name=name, x=x, y=top, w=w, h=height, look="popup",
                         opaque=True))
            for i, option in enumerate(options):
                def choose(state: SimState, option: str = option) -> None:
                    state.v[key] = option
                    state.dropdown = ""
                    if on_change is not None:
                        on_change(state, option)
                f.add(Widget(id=f"{id}:{slug(option)}", role="list-item", name=option, x=x + 3,
                             y=top + 3 + i * row_h, w=w - 6, h=row_h, look="option",
                             states=states(True, "selected" if option == current else None),
                             on_click=choose))
    return box


def tabs(f: Frame, id: str, names: Sequence[str], x: int, y: int, key: str, *, h: int = 30) -> int:
    """A row of tabs; returns the x where the row ends."""
    current = f.state.v.get(key, names[0])
    for name in names:
        w = text_width(name) + 28
        f.add(Widget(id=f"{id}:{slug(name)}", role="tab", name=name, x=x, y=y, w=w, h=h, look="tab",
                     states=states(True, "selected" if name == current else None),
                     on_click=setter(key, name)))
        x += w + 2
    return x


def list_view(f: Frame, id: str, name: str, x: int, y: int, w: int, h: int, rows: Sequence[Row], *,
              row_h: int = 28, selected: str | None = None,
              on_select: Callable[[SimState, str], None] | None = None,
              on_open: Callable[[SimState, str], None] | None = None,
              on_context: Callable[[SimState, str], None] | None = None,
              on_drop: Callable[[SimState, str, str], None] | None = None,
              look: str = "listitem") -> Widget:
    """A scrollable list; rows scrolled out of view are not built (so not in the a11y tree)."""
    s = f.state
    visible = max(1, h // row_h)
    pane = f.pane(Pane(id=id, x=x, y=y, w=w, h=h, rows=len(rows), visible=visible))
    offset = min(max(0, s.scroll.get(id, 0)), pane.max_offset)
    box = f.add(Widget(id=id, role="list", name=name, x=x, y=y, w=w, h=h,
                       look="sidebox" if look == "sideitem" else "listbox"))
    inner = w - (14 if pane.max_offset else 0)
    for i, row in enumerate(rows[offset:offset + visible]):
        def pick(state: SimState, key: str = row.key) -> None:
            if on_select is not None:
                on_select(state, key)

        def open_(state: SimState, key: str = row.key) -> None:
            if on_open is not None:
                on_open(state, key)

        def context(state: SimState, key: str = row.key) -> None:
            if on_select is not None:
                on_select(state, key)
            if on_context is not None:
                on_context(state, key)

        def drop(state: SimState, x0: int, y0: int, x1: int, y1: int, target: str, key: str = row.key) -> None:
            if on_drop is not None:
                on_drop(state, key, target)

        f.add(Widget(id=f"{id}:{slug(row.key)}", role="list-item", name=row.name, value=row.value,
                     x=x + 1, y=y + 1 + i * row_h, w=inner - 2, h=row_h, look=look, extra=(row.icon,),
                     states=states(True, "selected" if row.key == selected else None),
                     on_click=pick, on_double=open_ if on_open else None,
                     on_context=context if on_context else None, on_drag=drop if on_drop else None))
    if pane.max_offset:
        scrollbar(f, id, x + w - 13, y + 1, 12, h - 2, offset, visible, len(rows))
    return box


def scrollbar(f: Frame, pane_id: str, x: int, y: int, w: int, h: int, offset: int, visible: int,
               total: int) -> None:
    """A vertical scroll bar for a pane: click the track to page, drag the thumb to scroll."""
    thumb_h = max(20, h * visible // total)
    span = max(1, total - visible)
    thumb_y = y + (h - thumb_h) * offset // span

    def clamp(state: SimState, value: int) -> None:
        state.scroll[pane_id] = min(max(0, value), span)

    def page(state: SimState) -> None:
        py = state.pointer[1]
        current = state.scroll.get(pane_id, 0)
        if py < thumb_y:
            clamp(state, current - visible)
        elif py >= thumb_y + thumb_h:
            clamp(state, current + visible)

    def drag(state: SimState, x0: int, y0: int, x1: int, y1: int, target: str) -> None:
        if thumb_y <= y0 < thumb_y + thumb_h and h > thumb_h:
            clamp(state, offset + round((y1 - y0) * span / (h - thumb_h)))

    percent = round(100 * offset / span)
    f.add(Widget(id=pane_id + ":scrollbar", role="scroll-bar", name="Vertical", value=f"{percent}%", x=x, y=y,
                 w=w, h=h, look="scrollbar", extra=(thumb_y, thumb_h), on_click=page, on_drag=drag))


def slider(f: Frame, id: str, name: str, x: int, y: int, w: int, key: str, *, lo: int = 0,
           hi: int = 100, shown: str = "") -> Widget:
    s = f.state
    value = int(s.v.get(key, lo))

    def at(state: SimState, px: int) -> None:
        state.v[key] = lo + round((min(max(px, x), x + w) - x) * (hi - lo) / max(1, w))

    fraction = (value - lo) / max(1, hi - lo)
    return f.add(Widget(id=id, role="slider", name=name, value=shown or str(value), x=x, y=y, w=w, h=20,
                        look="slider", extra=(fraction,), on_click=lambda state: at(state, state.pointer[0]),
                        on_drag=lambda state, x0, y0, x1, y1, target: at(state, x1)))
