"""The desktop around the applications: wallpaper icons, the app window's frame, the taskbar."""

from __future__ import annotations

from alpha_trace.envs.sim.apps import APPS
from alpha_trace.envs.sim.kit import button, label, panel, states
from alpha_trace.envs.sim.state import SimState
from alpha_trace.envs.sim.theme import C
from alpha_trace.envs.sim.widgets import Frame, Handler, Widget

__all__ = ["build_frame", "TASKBAR_H", "place_window"]

TASKBAR_H = 40


def place_window(state: SimState, dx: int, dy: int) -> None:
    """The app window's restored geometry; seeds shift it by a few pixels."""
    state.window = {"x": 36 + dx, "y": 18 + dy, "w": state.width - 72, "h": state.height - TASKBAR_H - 34,
                    "minimized": 0, "maximized": 0}


def _geometry(state: SimState) -> tuple[int, int, int, int]:
    win = state.window
    if win.get("maximized"):
        return 0, 0, state.width, state.height - TASKBAR_H
    return win["x"], win["y"], win["w"], win["h"]


def _flag(name: str, value: int | None = None) -> Handler:
    def handler(state: SimState) -> None:
        state.window[name] = (0 if state.window.get(name) else 1) if value is None else value
        state.close_popups()
        if name == "minimized":
            state.focus = ""
    return handler


def build_frame(state: SimState) -> Frame:
    """Build every widget on screen from the state."""
    f = Frame(state)
    app = APPS[state.app]
    for i, (name, icon) in enumerate((("Home", "home"), ("Trash", "trash"))):
        f.add(Widget(id=f"desktop:{name.lower()}", role="push-button", name=name, x=48, y=28 + i * 80, w=72,
                     h=56, look="desktop-icon", extra=(icon,)))
    visible = not state.window.get("minimized")
    if visible:
        x, y, w, h = _geometry(state)
        title = app.title(state)
        f.add(Widget(id="win", role="window", name=title, x=x, y=y, w=w, h=h, look="window", opaque=True))
        f.add(Widget(id="win:title", role="title-bar", name=title, x=x + 1, y=y + 1, w=w - 2, h=30,
                     look="titlebar", on_double=_flag("maximized")))
        maxed = bool(state.window.get("maximized"))
        for i, (name, icon, handler) in enumerate((("Minimize", "minimize", _flag("minimized", 1)),
                                                   ("Restore" if maxed else "Maximize", "maximize",
                                                    _flag("maximized")),
                                                   ("Close", "close", _flag("minimized", 1)))):
            button(f, f"win:{icon}", name, x + w - 100 + i * 32, y + 3, w=28, h=26, icon=icon, look="icon",
                   on=handler)
        app.build(f, (x + 1, y + 31, w - 2, h - 32))
    top = state.height - TASKBAR_H
    panel(f, "taskbar", 0, top, state.width, TASKBAR_H, colour=C.TASKBAR, name="Taskbar", a11y=True)
    button(f, "taskbar:activities", "Activities", 8, top + 4, w=96, h=32, look="taskbutton")
    f.add(Widget(id="taskbar:app", role="toggle-button", name=app.name, x=116, y=top + 4, w=170, h=32,
                 look="taskbutton", states=states(True, "pressed" if visible else None),
                 on_click=_flag("minimized")))
    label(f, "taskbar:clock", "Tue 14 May  10:24", state.width - 150, top + 9, w=140, look="clock")
    return f
