"""The simulated desktop's whole mutable state, and the text-editing operations on it."""

from __future__ import annotations

# Everything the screen shows is a pure function of one SimState: the widget tree is rebuilt
# from it after every action, so a deep copy of the state is an exact snapshot.

import copy
from dataclasses import dataclass, field
from typing import Any

__all__ = ["SimState", "clone"]


@dataclass(slots=True, kw_only=True)
class SimState:
    """The one mutable object of a simulated run (see STYLE.md: the run owns it)."""

    task_id: str
    seed: int
    width: int
    height: int
    app: str
    pointer: tuple[int, int] = (0, 0)
    focus: str = ""  # id of the widget with keyboard focus
    menu: tuple[str, ...] = ()  # ids of the open menus, outermost first
    menu_at: tuple[int, int] = (0, 0)  # where a context menu was opened
    dropdown: str = ""  # id of the combo box whose list is open
    dialogs: tuple[str, ...] = ()  # modal dialogs, bottom first
    scroll: dict[str, int] = field(default_factory=dict)  # pane id -> first visible row
    text: dict[str, str] = field(default_factory=dict)  # text field id -> content
    caret: dict[str, int] = field(default_factory=dict)
    select_all: str = ""  # id of the text field whose whole content is selected
    v: dict[str, Any] = field(default_factory=dict)  # the applications' model values
    window: dict[str, int] = field(default_factory=dict)  # x, y, w, h, minimized, maximized
    step: int = 0
    last_action: str = ""  # name of the last well-formed action (done, fail, click, ...)

    # -- popups and dialogs -------------------------------------------------------------
    def close_popups(self) -> None:
        self.menu = ()
        self.dropdown = ""

    def open_dialog(self, dialog_id: str, focus: str = "") -> None:
        self.close_popups()
        self.dialogs = self.dialogs + (dialog_id,)
        self.focus = focus

    def close_dialog(self) -> None:
        self.dialogs = self.dialogs[:-1]
        self.focus = ""

    @property
    def top_dialog(self) -> str:
        return self.dialogs[-1] if self.dialogs else ""

    # -- text fields -----------------------------------------------------------------------
    def set_text(self, field_id: str, text: str, *, select: bool = False) -> None:
        self.text[field_id] = text
        self.caret[field_id] = len(text)
        if select:
            self.select_all = field_id
        elif self.select_all == field_id:
            self.select_all = ""

    def focus_field(self, field_id: str, *, select: bool = False) -> None:
        self.focus = field_id
        self.caret[field_id] = len(self.text.get(field_id, ""))
        self.select_all = field_id if select and self.text.get(field_id) else ""

    def insert(self, field_id: str, chars: str) -> None:
        text = self.text.get(field_id, "")
        if self.select_all == field_id:
            text, caret = "", 0
            self.select_all = ""
        else:
            caret = min(self.caret.get(field_id, len(text)), len(text))
        self.text[field_id] = text[:caret] + chars + text[caret:]
        self.caret[field_id] = caret + len(chars)

    def edit(self, field_id: str, key: str) -> bool:
        """Apply an editing key to a text field; False when the key is not an editing key."""
        text = self.text.get(field_id, "")
        caret = min(self.caret.get(field_id, len(text)), len(text))
        selected = self.select_all == field_id
        if key == "ctrl+a":
            self.select_all = field_id if text else ""
            return True
        if key in ("backspace", "delete") and selected:
            self.set_text(field_id, "")
            return True
        if key == "backspace":
            if caret:
                self.text[field_id] = text[: caret - 1] + text[caret:]
                self.caret[field_id] = caret - 1
            return True
        if key == "delete":
            self.text[field_id] = text[:caret] + text[caret + 1:]
            return True
        moves = {"left": max(0, caret - 1), "right": min(len(text), caret + 1), "home": 0, "end": len(text)}
        if key in moves:
            self.caret[field_id] = 0 if (selected and key == "left") else moves[key]
            self.select_all = ""
            return True
        return False


def clone(state: SimState) -> SimState:
    """An independent deep copy (a native snapshot)."""
    return copy.deepcopy(state)
