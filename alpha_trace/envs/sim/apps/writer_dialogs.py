"""The editor's dialogs: Save As / Save a Copy (a file chooser) and Page Style (tabs, radios, OK)."""

from __future__ import annotations

from alpha_trace.envs.sim.kit import Row, button, checkbox, combo, label, list_view, radio, tabs, textfield
from alpha_trace.envs.sim.menus import dialog
from alpha_trace.envs.sim.state import SimState
from alpha_trace.envs.sim.widgets import Frame

__all__ = ["open_save_as", "open_save_copy", "open_page_style", "build_dialogs"]

NAME = "wr.sa.name"
_TYPES = {"ODF Text Document (.odt)": ".odt", "Word 2007-365 (.docx)": ".docx", "Rich Text (.rtf)": ".rtf",
          "Text (.txt)": ".txt"}
_PLACES = ("Home", "Desktop", "Documents", "Downloads")
_TABS = ("Organizer", "Page", "Area", "Transparency", "Header", "Footer", "Borders", "Columns")
_SIZES = {"A4": ("21.00 cm", "29.70 cm"), "A5": ("14.80 cm", "21.00 cm"), "Letter": ("8.50\"", "11.00\""),
          "Legal": ("8.50\"", "14.00\"")}


def _open_file_dialog(state: SimState, mode: str) -> None:
    state.v.update({"wr.sa.mode": mode, "wr.sa.folder": state.v["wr.folder"],
                    "wr.sa.type": "ODF Text Document (.odt)", "wr.sa.password": False, "wr.sa.auto": True})
    state.set_text(NAME, state.v["wr.name"])
    state.open_dialog("wr.saveas")
    state.focus_field(NAME, select=True)  # the name is preselected, as in a real file chooser


def open_save_as(state: SimState) -> None:
    _open_file_dialog(state, "as")


def open_save_copy(state: SimState) -> None:
    _open_file_dialog(state, "copy")


def _commit_save(state: SimState) -> None:
    name = state.text.get(NAME, "").strip()
    if not name or "/" in name:
        return
    if state.v["wr.sa.auto"] and "." not in name:
        name += _TYPES[state.v["wr.sa.type"]]
    folder = state.v["wr.sa.folder"]
    path = f"{folder}/{name}"
    if path not in state.v["wr.files"]:
        state.v["wr.files"] = tuple(state.v["wr.files"]) + (path,)
    if state.v["wr.sa.mode"] == "as":
        state.v["wr.name"], state.v["wr.folder"] = name, folder
        state.v["wr.dirty"] = False
    state.v["wr.saves"] += 1
    state.close_dialog()


def _files_in(state: SimState, folder: str) -> list[Row]:
    names = sorted(p.split("/", 1)[1] for p in state.v["wr.files"] if p.split("/", 1)[0] == folder)
    return [Row(key=n, name=n, value="ODF Text Document", icon="file") for n in names]


def _save_dialog(f: Frame) -> None:
    s = f.state
    title = "Save As" if s.v["wr.sa.mode"] == "as" else "Save a Copy"
    with dialog(f, "wr.saveas", title, 680, 440) as (x, y, w, h):
        label(f, "wr.sa.places:label", "Places", x, y)

        def pick_folder(state: SimState, folder: str) -> None:
            state.v["wr.sa.folder"] = folder

        def pick_file(state: SimState, name: str) -> None:
            state.set_text(NAME, name)

        list_view(f, "wr.sa.places", "Places", x, y + 24, 150, 4 * 30 + 2,
                  [Row(key=p, name=p, icon="folder") for p in _PLACES], row_h=30,
                  selected=s.v["wr.sa.folder"], on_select=pick_folder)
        label(f, "wr.sa.folder:label", s.v["wr.sa.folder"], x + 166, y, look="caption")
        list_view(f, "wr.sa.files", "Files", x + 166, y + 24, w - 166, 190,
                  _files_in(s, s.v["wr.sa.folder"]), row_h=28, on_select=pick_file)
        fy = y + 230
        label(f, "wr.sa.name:label", "Name:", x, fy + 4)
        textfield(f, NAME, "File name", x + 90, fy, w - 90, on_enter=_commit_save)
        label(f, "wr.sa.type:label", "File type:", x, fy + 42)
        combo(f, "wr.sa.type", "File type", x + 90, fy + 38, 260, "wr.sa.type", tuple(_TYPES))
        checkbox(f, "wr.sa.auto", "Automatic file name extension", x + 370, fy + 40, "wr.sa.auto")
        checkbox(f, "wr.sa.password", "Save with password", x + 90, fy + 76, "wr.sa.password")
        button(f, "wr.sa.cancel", "Cancel", x + w - 230, y + h - 34, w=100, h=32, on=lambda st: st.close_dialog())
        button(f, "wr.sa.save", "Save", x + w - 120, y + h - 34, w=120, h=32, look="primary", on=_commit_save)


def open_page_style(state: SimState) -> None:
    state.v.update({"wr.ps.tab": "Organizer", "wr.ps.orient": state.v["wr.orientation"],
                    "wr.ps.format": state.v["wr.format"], "wr.ps.header": state.v["wr.header"],
                    "wr.ps.footer": False, "wr.ps.layout": "Right and left"})
    state.open_dialog("wr.pagestyle")


def _page_ok(state: SimState) -> None:
    state.v["wr.orientation"] = state.v["wr.ps.orient"]
    state.v["wr.format"] = state.v["wr.ps.format"]
    state.v["wr.header"] = state.v["wr.ps.header"]
    state.close_dialog()


def _page_reset(state: SimState) -> None:
    state.v["wr.ps.orient"] = state.v["wr.orientation"]
    state.v["wr.ps.format"] = state.v["wr.format"]
    state.v["wr.ps.header"] = state.v["wr.header"]


def _page_dialog(f: Frame) -> None:
    s = f.state
    with dialog(f, "wr.pagestyle", "Page Style: Default Page Style", 700, 430) as (x, y, w, h):
        tabs(f, "wr.ps.tabs", _TABS, x, y, "wr.ps.tab")
        tab = s.v["wr.ps.tab"]
        ty = y + 46
        if tab == "Page":
            label(f, "wr.ps.paper", "Paper Format", x, ty, look="caption")
            label(f, "wr.ps.format:label", "Format:", x + 10, ty + 32)
            combo(f, "wr.ps.format", "Format", x + 90, ty + 28, 160, "wr.ps.format", tuple(_SIZES))
            width, height = _SIZES[s.v["wr.ps.format"]]
            if s.v["wr.ps.orient"] == "Landscape":
                width, height = height, width
            label(f, "wr.ps.width", f"Width: {width}", x + 10, ty + 66)
            label(f, "wr.ps.height", f"Height: {height}", x + 10, ty + 92)
            label(f, "wr.ps.orient:label", "Orientation:", x + 10, ty + 124)
            radio(f, "wr.ps.portrait", "Portrait", x + 110, ty + 122, "wr.ps.orient", "Portrait")
            radio(f, "wr.ps.landscape", "Landscape", x + 110, ty + 150, "wr.ps.orient", "Landscape")
            label(f, "wr.ps.layout:label", "Layout Settings", x + 340, ty, look="caption")
            label(f, "wr.ps.layout:page", "Page layout:", x + 350, ty + 32)
            combo(f, "wr.ps.layout", "Page layout", x + 450, ty + 28, 180, "wr.ps.layout",
                  ("Right and left", "Mirrored", "Only right", "Only left"))
        elif tab == "Organizer":
            label(f, "wr.ps.org.name", "Name: Default Page Style", x + 10, ty)
            label(f, "wr.ps.org.next", "Next style: Default Page Style", x + 10, ty + 28)
            label(f, "wr.ps.org.cat", "Category: Custom Styles", x + 10, ty + 56)
        elif tab in ("Header", "Footer"):
            key = "wr.ps.header" if tab == "Header" else "wr.ps.footer"
            checkbox(f, f"wr.ps.{tab.lower()}.on", f"{tab} on", x + 10, ty, key)
        else:
            label(f, f"wr.ps.{tab.lower()}.none", f"No {tab.lower()} settings for this page style.", x + 10, ty,
                  look="muted")
        by = y + h - 34
        button(f, "wr.ps.help", "Help", x, by, w=90, h=32, on=lambda st: None)
        button(f, "wr.ps.reset", "Reset", x + w - 330, by, w=100, h=32, on=_page_reset)
        button(f, "wr.ps.ok", "OK", x + w - 220, by, w=100, h=32, look="primary", on=_page_ok)
        button(f, "wr.ps.cancel", "Cancel", x + w - 110, by, w=110, h=32, on=lambda st: st.close_dialog())


def build_dialogs(f: Frame) -> None:
    for dialog_id in f.state.dialogs:
        if dialog_id == "wr.saveas":
            _save_dialog(f)
        elif dialog_id == "wr.pagestyle":
            _page_dialog(f)
