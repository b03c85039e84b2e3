"""A LibreOffice-Writer-like editor: menu bar with nested menus, toolbar, page, status bar."""

from __future__ import annotations

from alpha_trace.envs.sim.apps import writer_dialogs as dialogs
from alpha_trace.envs.sim.apps.base import App, Box
from alpha_trace.envs.sim.kit import button, combo, label, panel, states
from alpha_trace.envs.sim.menus import SEP, MenuItem, menubar
from alpha_trace.envs.sim.state import SimState
from alpha_trace.envs.sim.theme import C
from alpha_trace.envs.sim.widgets import Frame, Handler, Widget

__all__ = ["APP", "setup_writer", "BODY"]

BODY = "wr.body"
_TEXT = ("Team meeting minutes - 12 March\n"
         "Attendees: Ana, Ben, Chloe, Dev\n"
         "1. Budget: the Q2 budget was approved without changes.\n"
         "2. Hiring: two support roles are open; interviews start next week.\n"
         "3. Next meeting: 26 March in room 4B.")


def setup_writer(state: SimState) -> None:
    state.v.update({"wr.name": "minutes.odt", "wr.folder": "Documents", "wr.dirty": False,
                    "wr.files": ("Documents/agenda.odt", "Documents/budget-notes.odt", "Documents/minutes.odt"),
                    "wr.saves": 0, "wr.orientation": "Portrait", "wr.format": "A4", "wr.header": False,
                    "wr.spell": True, "wr.bold": False, "wr.italic": False, "wr.underline": False,
                    "wr.track": False, "wr.statusbar": True, "wr.style": "Default Paragraph Style",
                    "wr.font": "Liberation Serif", "wr.size": "12 pt", "wr.exports": ()})
    state.set_text(BODY, _TEXT)


def _save(state: SimState) -> None:
    path = f"{state.v['wr.folder']}/{state.v['wr.name']}"
    if path not in state.v["wr.files"]:
        state.v["wr.files"] = tuple(state.v["wr.files"]) + (path,)
    state.v["wr.saves"] += 1
    state.v["wr.dirty"] = False


def _export_pdf(state: SimState) -> None:
    stem = state.v["wr.name"].rsplit(".", 1)[0]
    state.v["wr.exports"] = tuple(state.v["wr.exports"]) + (f"{state.v['wr.folder']}/{stem}.pdf",)


def _toggle(key: str) -> Handler:
    def handler(state: SimState) -> None:
        state.v[key] = not state.v[key]
    return handler


def _hide(state: SimState) -> None:
    state.window["minimized"] = 1


def _menus(s: SimState) -> list[tuple[str, tuple[MenuItem, ...]]]:
    no = MenuItem
    return [
        ("File", (
            MenuItem(label="New", sub=(no(label="Text Document"), no(label="Spreadsheet"),
                                       no(label="Presentation"), no(label="Drawing"))),
            no(label="Open\u2026", shortcut="Ctrl+O"),
            MenuItem(label="Recent Documents", sub=(no(label="agenda.odt"), no(label="budget-notes.odt"),
                                                    SEP, no(label="Clear List"))),
            no(label="Close"), SEP,
            MenuItem(label="Save", shortcut="Ctrl+S", action=_save),
            MenuItem(label="Save As\u2026", shortcut="Ctrl+Shift+S", action=dialogs.open_save_as),
            MenuItem(label="Save a Copy\u2026", action=dialogs.open_save_copy),
            no(label="Save Remote\u2026", enabled=False), SEP,
            MenuItem(label="Export As", sub=(MenuItem(label="Export as PDF\u2026", action=_export_pdf),
                                             MenuItem(label="Export Directly as PDF", action=_export_pdf),
                                             no(label="Export as EPUB\u2026"))),
            no(label="Print\u2026", shortcut="Ctrl+P"), no(label="Properties\u2026"), SEP,
            MenuItem(label="Exit LibreOffice", shortcut="Ctrl+Q", action=_hide))),
        ("Edit", (
            no(label="Undo", shortcut="Ctrl+Z"), no(label="Redo", shortcut="Ctrl+Y", enabled=False), SEP,
            no(label="Cut", shortcut="Ctrl+X"), no(label="Copy", shortcut="Ctrl+C"),
            no(label="Paste", shortcut="Ctrl+V"), SEP,
            no(label="Find & Replace\u2026", shortcut="Ctrl+H"),
            MenuItem(label="Track Changes", sub=(
                MenuItem(label="Record Changes", checked=bool(s.v["wr.track"]), action=_toggle("wr.track")),
                no(label="Show Track Changes"))))),
        ("View", (
            no(label="Normal"), no(label="Web"), SEP,
            MenuItem(label="Toolbars", sub=(no(label="Standard", checked=True), no(label="Formatting", checked=True))),
            MenuItem(label="Status Bar", checked=bool(s.v["wr.statusbar"]), action=_toggle("wr.statusbar")),
            no(label="Rulers", checked=True), SEP,
            MenuItem(label="Zoom", sub=(no(label="Page Width"), no(label="Optimal View"), no(label="100%"))))),
        ("Insert", (no(label="Page Break", shortcut="Ctrl+Enter"), no(label="Image\u2026"), no(label="Chart\u2026"),
                    no(label="Table\u2026", shortcut="Ctrl+F12"), no(label="Special Character\u2026"),
                    no(label="Comment", shortcut="Ctrl+Alt+C"))),
        ("Format", (
            MenuItem(label="Text", sub=(MenuItem(label="Bold", action=_toggle("wr.bold")),
                                        MenuItem(label="Italic", action=_toggle("wr.italic")),
                                        no(label="UPPERCASE"), no(label="lowercase"))),
            MenuItem(label="Spacing", sub=(no(label="Line Spacing: 1"), no(label="Line Spacing: 1.5"),
                                           no(label="Line Spacing: 2"))),
            MenuItem(label="Align Text", sub=(no(label="Left"), no(label="Centered"), no(label="Right"),
                                              no(label="Justified"))),
            SEP, no(label="Character\u2026"), no(label="Paragraph\u2026"), no(label="Bullets and Numbering\u2026"),
            SEP, MenuItem(label="Page Style\u2026", action=dialogs.open_page_style), no(label="Columns\u2026"))),
        ("Styles", (no(label="Default Paragraph Style"), no(label="Heading 1"), no(label="Heading 2"),
                    no(label="Text Body"), no(label="Quotations"))),
        ("Table", (no(label="Insert Table\u2026", shortcut="Ctrl+F12"), no(label="Delete", enabled=False))),
        ("Tools", (no(label="Spelling\u2026", shortcut="F7"),
                   MenuItem(label="Automatic Spell Checking", shortcut="Shift+F7", checked=bool(s.v["wr.spell"]),
                            action=_toggle("wr.spell")),
                   no(label="Word Count\u2026"), SEP, no(label="Options\u2026", shortcut="Alt+F12"))),
        ("Window", (no(label="New Window"), no(label=s.v["wr.name"], checked=True))),
        ("Help", (no(label="LibreOffice Help", shortcut="F1"), no(label="About LibreOffice"))),
    ]


def _newline(state: SimState) -> None:
    state.insert(BODY, "\n")
    state.v["wr.dirty"] = True


def _typed(state: SimState, key: str) -> bool:
    if key in ("backspace", "delete") or len(key) == 1:
        state.v["wr.dirty"] = True
    return False  # let the generic editor apply it


def _build(f: Frame, box: Box) -> None:
    s = f.state
    x, y, w, h = box
    bar = menubar(f, "wr.menubar", x, y, w, _menus(s))
    ty = y + bar
    panel(f, "wr.toolbar", x, ty, w, 40, colour=C.WINDOW)
    tools = (("New", "new", None), ("Open", "open", None), ("Save", "save", _save),
             ("Export Directly as PDF", "pdf", _export_pdf), ("Print", "print", None),
             ("Undo", "undo", None), ("Redo", "redo", False))
    for i, (name, icon, action) in enumerate(tools):
        button(f, f"wr.tool.{icon}", name, x + 6 + i * 34, ty + 6, w=30, h=28, icon=icon, look="icon",
               enabled=action is not False, on=action or (lambda st: None))
    cx = x + 6 + len(tools) * 34 + 12
    combo(f, "wr.style", "Paragraph Style", cx, ty + 6, 190, "wr.style",
          ("Default Paragraph Style", "Heading 1", "Heading 2", "Text Body", "Title"))
    combo(f, "wr.font", "Font Name", cx + 198, ty + 6, 170, "wr.font",
          ("Liberation Serif", "Liberation Sans", "DejaVu Sans", "Noto Serif"))
    combo(f, "wr.size", "Font Size", cx + 376, ty + 6, 80, "wr.size", ("10 pt", "11 pt", "12 pt", "14 pt", "18 pt"))
    for i, (name, key) in enumerate((("Bold", "wr.bold"), ("Italic", "wr.italic"), ("Underline", "wr.underline"))):
        f.add(Widget(id=f"wr.fmt.{key}", role="toggle-button", name=name, x=cx + 466 + i * 32, y=ty + 6, w=30,
                     h=28, look="icon", extra=(name[0],), states=states(True, "pressed" if s.v[key] else None),
                     on_click=_toggle(key)))
    doc_y = ty + 40
    status_h = 26 if s.v["wr.statusbar"] else 0
    focused = s.focus == BODY
    f.add(Widget(id=BODY, role="document", name=s.v["wr.name"], value=s.text.get(BODY, ""), x=x, y=doc_y, w=w,
                 h=h - (doc_y - y) - status_h, look="document", extra=(s.v["wr.orientation"],),
                 states=states(True, "editable", "focused" if focused else None), focusable=True,
                 on_enter=_newline, on_key=_typed))
    if status_h:
        sy = y + h - status_h
        panel(f, "wr.status", x, sy, w, status_h, colour=C.TITLE)
        text = s.text.get(BODY, "")
        label(f, "wr.status.page", "Page 1 of 1", x + 10, sy + 2)
        label(f, "wr.status.words", f"{len(text.split())} words, {len(text)} characters", x + 130, sy + 2)
        label(f, "wr.status.style", "Default Page Style", x + w // 2, sy + 2)
        label(f, "wr.status.lang", "English (USA)", x + w - 130, sy + 2)
    f.key("ctrl+s", _save)
    f.key("ctrl+shift+s", dialogs.open_save_as)
    dialogs.build_dialogs(f)


def _title(state: SimState) -> str:
    return f"{state.v['wr.name']} - LibreOffice Writer"


APP = App(name="LibreOffice Writer", title=_title, build=_build)
