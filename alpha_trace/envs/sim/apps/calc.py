"""A LibreOffice-Calc-like spreadsheet: Name Box, input line, scrolling grid, sheet tabs, freezing."""

from __future__ import annotations

import re

from alpha_trace.envs.sim.apps.base import App, Box
from alpha_trace.envs.sim.kit import button, label, panel, scrollbar, states, textfield
from alpha_trace.envs.sim.menus import SEP, MenuItem, menubar
from alpha_trace.envs.sim.state import SimState
from alpha_trace.envs.sim.theme import C
from alpha_trace.envs.sim.widgets import Frame, Handler, Pane, Widget

__all__ = ["APP", "setup_calc", "COLUMNS", "ROWS"]

COLUMNS = "ABCDEFGHIJKL"
ROWS = 60
NAMEBOX, INPUT, GRID = "ca.namebox", "ca.input", "ca.grid"
_PLAIN, _SELECTED = ("enabled",), ("enabled", "selected")
_REF = re.compile(r"^\s*\$?([A-La-l])\$?([1-9][0-9]?)\s*$")


def setup_calc(state: SimState, months: list[str]) -> None:
    sales = {"A1": "Month", "B1": "Region", "C1": "Units", "D1": "Revenue"}
    regions = ("North", "South", "East", "West")
    for i in range(2, 50):
        month, region = months[(i - 2) // 4 % len(months)], regions[(i - 2) % 4]
        units = 40 + (i * 37) % 90
        sales.update({f"A{i}": month, f"B{i}": region, f"C{i}": str(units), f"D{i}": str(units * 12)})
    summary = {"A1": "Measure", "B1": "Value", "A2": "Label", "A3": "Units sold", "B3": "3084"}
    state.v.update({"ca.sheet": "Sales", "ca.cells": {"Sales": sales, "Summary": summary}, "ca.sel": "A1",
                    "ca.edit": None, "ca.freeze": (0, 0), "ca.split": False, "ca.name": "quarterly.ods"})
    state.set_text(NAMEBOX, "A1")
    state.set_text(INPUT, "Month")
    state.focus = GRID


def _cell(state: SimState, ref: str) -> str:
    return str(state.v["ca.cells"][state.v["ca.sheet"]].get(ref, ""))


def _select(state: SimState, ref: str) -> None:
    state.v["ca.sel"] = ref
    state.set_text(NAMEBOX, ref)
    state.set_text(INPUT, _cell(state, ref))


def _commit(state: SimState) -> None:
    buffer = state.v["ca.edit"]
    if buffer is None:
        return
    sheet = state.v["ca.cells"][state.v["ca.sheet"]]
    ref = state.v["ca.sel"]
    if buffer:
        sheet[ref] = buffer
    else:
        sheet.pop(ref, None)
    state.v["ca.edit"] = None
    state.set_text(INPUT, buffer)


def _move(state: SimState, dcol: int, drow: int) -> None:
    ref = state.v["ca.sel"]
    col = min(max(COLUMNS.index(ref[0]) + dcol, 0), len(COLUMNS) - 1)
    row = min(max(int(ref[1:]) + drow, 1), ROWS)
    _select(state, f"{COLUMNS[col]}{row}")


def _grid_text(state: SimState, chars: str) -> None:
    state.v["ca.edit"] = (state.v["ca.edit"] or "") + chars
    state.set_text(INPUT, state.v["ca.edit"])


def _grid_key(state: SimState, key: str) -> bool:
    editing = state.v["ca.edit"] is not None
    moves = {"enter": (0, 1), "tab": (1, 0), "shift+tab": (-1, 0), "down": (0, 1), "up": (0, -1),
             "left": (-1, 0), "right": (1, 0)}
    if key in moves:
        _commit(state)
        _move(state, *moves[key])
    elif key == "escape" and editing:
        state.v["ca.edit"] = None
        state.set_text(INPUT, _cell(state, state.v["ca.sel"]))
    elif key == "backspace" and editing:
        state.v["ca.edit"] = state.v["ca.edit"][:-1]
        state.set_text(INPUT, state.v["ca.edit"])
    elif key in ("delete", "backspace"):
        state.v["ca.cells"][state.v["ca.sheet"]].pop(state.v["ca.sel"], None)
        state.set_text(INPUT, "")
    else:
        return False
    return True


def _click_cell(ref: str) -> Handler:
    def handler(state: SimState) -> None:
        _commit(state)
        _select(state, ref)
        state.focus = GRID
    return handler


def _edit_cell(ref: str) -> Handler:
    def handler(state: SimState) -> None:
        state.v["ca.edit"] = _cell(state, ref)
        state.focus = GRID
    return handler


def _go_namebox(state: SimState) -> None:
    match = _REF.match(state.text.get(NAMEBOX, ""))
    if match is None:
        return
    ref = f"{match.group(1).upper()}{match.group(2)}"
    if int(ref[1:]) > ROWS:
        return
    _commit(state)
    _select(state, ref)
    state.focus = GRID
    row = int(ref[1:])
    offset = state.scroll.get(GRID, 0)
    if row - 1 < offset or row > offset + 18:
        state.scroll[GRID] = max(0, row - 2)


def _input_enter(state: SimState) -> None:
    state.v["ca.edit"] = state.text.get(INPUT, "")
    _commit(state)
    _move(state, 0, 1)
    state.focus = GRID


def _freeze(rows: int, cols: int) -> Handler:
    def handler(state: SimState) -> None:
        state.v["ca.freeze"] = (0, 0) if state.v["ca.freeze"] == (rows, cols) else (rows, cols)
    return handler


def _freeze_at_selection(state: SimState) -> None:
    ref = state.v["ca.sel"]
    at = (int(ref[1:]) - 1, COLUMNS.index(ref[0]))
    state.v["ca.freeze"] = (0, 0) if state.v["ca.freeze"] != (0, 0) else at


def _switch_sheet(name: str) -> Handler:
    def handler(state: SimState) -> None:
        _commit(state)
        state.v["ca.sheet"] = name
        state.scroll[GRID] = 0
        _select(state, "A1")
    return handler


def _menus(s: SimState) -> list[tuple[str, tuple[MenuItem, ...]]]:
    no = MenuItem
    frozen = s.v["ca.freeze"]
    return [
        ("File", (MenuItem(label="New", sub=(no(label="Spreadsheet"), no(label="Text Document"))),
                  no(label="Open\u2026", shortcut="Ctrl+O"), no(label="Save", shortcut="Ctrl+S"),
                  no(label="Save As\u2026", shortcut="Ctrl+Shift+S"), no(label="Export as PDF\u2026"),
                  no(label="Print\u2026", shortcut="Ctrl+P"), SEP, no(label="Exit LibreOffice"))),
        ("Edit", (no(label="Undo", shortcut="Ctrl+Z"), no(label="Redo", enabled=False), SEP, no(label="Cut"),
                  no(label="Copy"), no(label="Paste"), SEP, no(label="Select All", shortcut="Ctrl+A"),
                  no(label="Find & Replace\u2026", shortcut="Ctrl+H"))),
        ("View", (no(label="Normal"), no(label="Page Break"), SEP, no(label="Formula Bar", checked=True),
                  no(label="View Headers", checked=True), SEP,
                  MenuItem(label="Freeze Cells", sub=(
                      MenuItem(label="Freeze Rows and Columns", checked=frozen not in ((0, 0), (1, 0), (0, 1)),
                               action=_freeze_at_selection),
                      MenuItem(label="Freeze First Row", checked=frozen == (1, 0), action=_freeze(1, 0)),
                      MenuItem(label="Freeze First Column", checked=frozen == (0, 1), action=_freeze(0, 1)))),
                  MenuItem(label="Split Window", checked=bool(s.v["ca.split"]),
                           action=lambda st: st.v.__setitem__("ca.split", not st.v["ca.split"])),
                  MenuItem(label="Zoom", sub=(no(label="100%"), no(label="Page Width"))))),
        ("Insert", (MenuItem(label="Rows", sub=(no(label="Rows Above"), no(label="Rows Below"))),
                    MenuItem(label="Columns", sub=(no(label="Columns Before"), no(label="Columns After"))),
                    no(label="Chart\u2026"), no(label="Function\u2026", shortcut="Ctrl+F2"))),
        ("Format", (no(label="Cells\u2026", shortcut="Ctrl+1"),
                    MenuItem(label="Rows", sub=(no(label="Height\u2026"), no(label="Optimal Height\u2026"))),
                    MenuItem(label="Columns", sub=(no(label="Width\u2026"), no(label="Optimal Width\u2026"))),
                    MenuItem(label="Conditional", sub=(no(label="Condition\u2026"), no(label="Color Scale\u2026"))))),
        ("Sheet", (no(label="Insert Sheet\u2026"), no(label="Delete Sheet\u2026"), no(label="Rename Sheet\u2026"))),
        ("Data", (no(label="Sort\u2026"), no(label="Sort Ascending"), no(label="Sort Descending"),
                  no(label="AutoFilter", shortcut="Ctrl+Shift+L"),
                  MenuItem(label="More Filters", sub=(no(label="Standard Filter\u2026"),
                                                      no(label="Advanced Filter\u2026"))))),
        ("Tools", (no(label="Spelling\u2026"), no(label="Goal Seek\u2026"), SEP, no(label="Options\u2026"))),
        ("Help", (no(label="LibreOffice Help", shortcut="F1"), no(label="About LibreOffice"))),
    ]


def _build(f: Frame, box: Box) -> None:
    s = f.state
    x, y, w, h = box
    bar = menubar(f, "ca.menubar", x, y, w, _menus(s))
    fy = y + bar + 4
    textfield(f, NAMEBOX, "Name Box", x + 6, fy, 90, select_on_focus=True, on_enter=_go_namebox)
    button(f, "ca.wizard", "Function Wizard", x + 102, fy, w=30, h=28, icon="fx", look="icon", on=lambda st: None)
    button(f, "ca.sum", "Select Function", x + 134, fy, w=30, h=28, icon="sum", look="icon", on=lambda st: None)
    textfield(f, INPUT, "Input line", x + 170, fy, w - 176, on_enter=_input_enter)
    gy = fy + 34
    tabs_h, status_h, head_h, row_h, col_w, head_w = 30, 24, 22, 22, 110, 44
    cols = min(len(COLUMNS), (w - head_w - 14) // col_w)
    visible = (h - (gy - y) - tabs_h - status_h - head_h) // row_h
    frozen_rows, frozen_cols = s.v["ca.freeze"]
    scroll_rows = visible - frozen_rows
    pane = f.pane(Pane(id=GRID, x=x, y=gy, w=w, h=visible * row_h + head_h, rows=ROWS - frozen_rows,
                       visible=scroll_rows))
    offset = min(max(0, s.scroll.get(GRID, 0)), pane.max_offset)
    f.add(Widget(id=GRID, role="table", name=s.v["ca.sheet"], x=x, y=gy, w=head_w + cols * col_w,
                 h=head_h + visible * row_h, look="grid", extra=(head_w, head_h, col_w, row_h), on_text=_grid_text,
                 on_key=_grid_key))
    f.add(Widget(id="ca.corner", role="panel", x=x, y=gy, w=head_w, h=head_h, look="colheader", a11y=False))
    for ci in range(cols):
        f.add(Widget(id=f"ca.col.{ci}", role="column-header", name=COLUMNS[ci], x=x + head_w + ci * col_w, y=gy,
                     w=col_w, h=head_h, look="colheader"))
    first = frozen_rows + 1 + offset  # frozen rows stay on top; the rest scroll under them
    shown_rows = list(range(1, frozen_rows + 1)) + list(range(first, first + scroll_rows))
    sheet = s.v["ca.cells"][s.v["ca.sheet"]]
    sel, editing = s.v["ca.sel"], s.v["ca.edit"]
    for ri, row in enumerate(shown_rows):
        ry = gy + head_h + ri * row_h
        f.add(Widget(id=f"ca.row.{row}", role="row-header", name=str(row), x=x, y=ry, w=head_w, h=row_h,
                     look="colheader"))
        for ci in range(cols):
            ref = f"{COLUMNS[ci]}{row}"
            value = editing if (ref == sel and editing is not None) else str(sheet.get(ref, ""))
            numeric = value.replace(".", "", 1).isdigit()
            f.add(Widget(id=f"ca.cell.{ref}", role="table-cell", name=ref, value=value,
                         x=x + head_w + ci * col_w, y=ry, w=col_w, h=row_h,
                         look="cell" if value or ref == sel else "blank",
                         extra=("num" if numeric else "",), states=_SELECTED if ref == sel else _PLAIN,
                         on_click=_click_cell(ref), on_double=_edit_cell(ref)))
    scrollbar(f, GRID, x + head_w + cols * col_w + 2, gy + head_h, 12, visible * row_h, offset, scroll_rows,
              ROWS - frozen_rows)
    if frozen_rows:
        line_y = gy + head_h + frozen_rows * row_h
        panel(f, "ca.freeze.line", x, line_y - 1, head_w + cols * col_w, 2, colour=C.BORDER_DARK)
    ty = y + h - tabs_h - status_h
    panel(f, "ca.tabbar", x, ty, w, tabs_h, colour=C.TITLE)
    tx = x + 40
    for name in ("Sales", "Summary"):
        tw = 90
        f.add(Widget(id=f"ca.sheet.{name}", role="tab", name=name, x=tx, y=ty + 2, w=tw, h=tabs_h - 4, look="tab",
                     states=states(True, "selected" if s.v["ca.sheet"] == name else None),
                     on_click=_switch_sheet(name)))
        tx += tw + 2
    button(f, "ca.addsheet", "Insert sheet", x + 6, ty + 3, w=28, h=24, icon="plus", look="icon", on=lambda st: None)
    panel(f, "ca.status", x, y + h - status_h, w, status_h, colour=C.TITLE)
    index = ("Sales", "Summary").index(s.v["ca.sheet"]) + 1
    label(f, "ca.status.sheet", f"Sheet {index} of 2", x + 10, y + h - status_h + 1)
    label(f, "ca.status.style", "Default", x + 160, y + h - status_h + 1)
    f.key("ctrl+home", _click_cell("A1"))


def _title(state: SimState) -> str:
    return f"{state.v['ca.name']} - LibreOffice Calc"


APP = App(name="LibreOffice Calc", title=_title, build=_build)
