"""Apply one action string to the state: hit-testing, focus, keys, typing, scrolling, dragging."""

from __future__ import annotations

# Bad input never raises: a malformed action returns {"invalid_action": reason}, a pointer
# action outside the screen returns {"noop": "off-screen"}, and both leave the state as it was.

from typing import Any, Callable

from alpha_trace.actions import off_screen, read_for_environment
from alpha_trace.envs.sim.state import SimState
from alpha_trace.envs.sim.widgets import POPUP, Frame, Widget

__all__ = ["apply_action", "normalise_keys"]

Builder = Callable[[SimState], Frame]

_ALIASES = {"return": "enter", "esc": "escape", "del": "delete", "control": "ctrl", "ctl": "ctrl",
            "pgdn": "pagedown", "pgup": "pageup", "page_down": "pagedown", "page_up": "pageup",
            "pagedn": "pagedown", "arrowdown": "down", "arrowup": "up", "arrowleft": "left",
            "arrowright": "right", "option": "alt", "cmd": "super", "command": "super", "win": "super",
            "meta": "super", "spacebar": "space", " ": "space", "\n": "enter", "\t": "tab", "bksp": "backspace"}
_MODIFIERS = ("ctrl", "alt", "shift", "super")


def normalise_keys(keys: tuple[str, ...]) -> str:
    """``('Shift', 'CTRL', 'Delete')`` -> ``'ctrl+shift+delete'``."""
    names = []
    for key in keys:
        parts = key.split("+") if len(key) > 1 and "+" in key.strip("+") else [key]  # press('ctrl+l')
        for part in parts:
            k = part if part in (" ", "\n", "\t") else part.strip().lower()
            names.append(_ALIASES.get(k, k))
    mods = [m for m in _MODIFIERS if m in names]
    rest = [k for k in names if k not in _MODIFIERS]
    return "+".join(mods + rest)


def apply_action(state: SimState, text: str, frame: Frame, build: Builder) -> dict[str, Any]:
    """Mutate the state by one action; ``frame`` must be the frame built from it."""
    action, refused = read_for_environment(text)
    if action is None:
        return refused
    name, args = action.name, action.args
    point = action.point
    if off_screen(point, state.width, state.height):
        return {"noop": "off-screen"}
    state.step += 1
    state.last_action = name
    if point is not None and name != "dragTo":
        state.pointer = point
    if name in ("click", "double_click"):
        hit = _click(state, frame)
        if name == "double_click":
            again = build(state)
            target = again.find(hit.id) if hit is not None else None
            if target is not None and target.on_double is not None and target.contains(*state.pointer):
                target.on_double(state)
            else:
                _click(state, again)
    elif name == "right_click":
        _right_click(state, frame, build)
    elif name == "dragTo" and point is not None:
        _drag(state, frame, point)
    elif name == "write":
        _write(state, frame, str(args[0]), build)
    elif name in ("press", "hotkey"):
        _key(state, frame, normalise_keys(tuple(str(a) for a in args)))
    elif name == "scroll":
        _scroll(state, frame, int(args[0]))
    return {}


def _active_layer(frame: Frame) -> int:
    return max((w.layer for w in frame.widgets if w.layer < POPUP), default=0)


def _activate(state: SimState, widget: Widget) -> None:
    if not widget.enabled:
        return
    if widget.focusable:
        if state.focus == widget.id:
            state.focus_field(widget.id)
        else:
            state.focus_field(widget.id, select=widget.select_on_focus)
    elif widget.on_click is not None:
        state.focus = ""  # a pressed button takes the keyboard focus away from a field
    if widget.on_click is not None:
        widget.on_click(state)


def _click(state: SimState, frame: Frame) -> Widget | None:
    x, y = state.pointer
    if state.menu or state.dropdown:
        popup = frame.hit(x, y, layer=POPUP)
        if popup is not None:
            _activate(state, popup)
            return popup
        was_open = state.menu[:1]
        state.close_popups()  # a click outside an open menu closes it and is used up
        under = frame.hit(x, y, layer=_active_layer(frame))
        if under is not None and under.extra == ("menubar",) and was_open and (under.id,) != was_open:
            _activate(state, under)
        return None
    hit = frame.hit(x, y, layer=_active_layer(frame))
    if hit is not None:
        _activate(state, hit)
    return hit


def _right_click(state: SimState, frame: Frame, build: Builder) -> None:
    if state.menu or state.dropdown:
        state.close_popups()
        frame = build(state)
    hit = frame.hit(*state.pointer, layer=_active_layer(frame))
    if hit is not None and hit.enabled and hit.on_context is not None:
        hit.on_context(state)


def _drag(state: SimState, frame: Frame, end: tuple[int, int]) -> None:
    x0, y0 = state.pointer
    layer = POPUP if (state.menu or state.dropdown) else _active_layer(frame)
    start = frame.hit(x0, y0, layer=layer)
    state.pointer = end
    if start is None or not start.enabled or start.on_drag is None:
        return
    drop = frame.hit(end[0], end[1], layer=layer)
    start.on_drag(state, x0, y0, end[0], end[1], drop.id if drop is not None else "")


def _focused(state: SimState, frame: Frame) -> Widget | None:
    if not state.focus:
        return None
    widget = frame.find(state.focus)
    if widget is None or widget.layer != _active_layer(frame) or not widget.enabled:
        return None
    return widget


def _write(state: SimState, frame: Frame, text: str, build: Builder) -> None:
    if state.menu or state.dropdown:
        return
    for i, chunk in enumerate(text.split("\n")):
        if i:
            _key(state, frame, "enter")
            frame = build(state)
        widget = _focused(state, frame)
        if widget is None or not chunk:
            continue
        if widget.editable:
            state.insert(widget.id, chunk)
        elif widget.on_text is not None:
            widget.on_text(state, chunk)


def _key(state: SimState, frame: Frame, combo: str) -> None:
    if state.menu or state.dropdown:
        if combo == "escape":
            if len(state.menu) > 1:
                state.menu = state.menu[:-1]
            else:
                state.close_popups()
        return
    layer = _active_layer(frame)
    widget = _focused(state, frame)
    if widget is not None:
        if widget.on_key is not None and widget.on_key(state, combo):
            return
        if widget.editable:
            if combo == "enter" and widget.on_enter is not None:
                widget.on_enter(state)
                return
            if state.edit(widget.id, combo):
                return
            char = _printable(combo)
            if char:
                state.insert(widget.id, char)
                return
        elif widget.on_text is not None and _printable(combo):
            widget.on_text(state, _printable(combo))
            return
    handler = frame.keys.get((layer, combo))
    if handler is not None:
        handler(state)
        return
    if combo in ("tab", "shift+tab"):
        order = [w for w in frame.ordered() if w.layer == layer and w.focusable and w.enabled]
        if order:
            ids = [w.id for w in order]
            at = ids.index(state.focus) if state.focus in ids else -1
            step = -1 if combo == "shift+tab" else 1
            nxt = order[(at + step) % len(order)] if at >= 0 else order[0 if step > 0 else -1]
            state.focus_field(nxt.id, select=nxt.select_on_focus)


def _printable(combo: str) -> str:
    """The character a key types, or '' for keys that type nothing."""
    if combo == "space":
        return " "
    if len(combo) == 1:
        return combo
    if combo.startswith("shift+") and len(combo) == 7:
        return combo[-1].upper()
    return ""


def _scroll(state: SimState, frame: Frame, clicks: int) -> None:
    if state.menu or state.dropdown or clicks == 0:
        return
    layer = _active_layer(frame)
    panes = [p for p in frame.panes if p.layer == layer]
    target = next((p for p in reversed(panes) if p.contains(*state.pointer)), None)
    if target is None and state.focus:
        target = next((p for p in panes if state.focus == p.id or state.focus.startswith(p.id + ":")), None)
    if target is None and len(panes) == 1:
        target = panes[0]
    if target is None:
        return
    offset = state.scroll.get(target.id, 0) - clicks * target.step
    state.scroll[target.id] = min(max(0, offset), target.max_offset)
