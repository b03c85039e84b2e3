"""A GNOME-Files-like file manager: places sidebar, long scrolling listing, search, rename dialog."""

from __future__ import annotations

from alpha_trace.envs.sim.apps.base import App, Box
from alpha_trace.envs.sim.kit import Row, button, label, list_view, panel, text_width, textfield
from alpha_trace.envs.sim.menus import SEP, MenuItem, context_menu, dialog, menu_button, open_context
from alpha_trace.envs.sim.state import SimState
from alpha_trace.envs.sim.theme import C
from alpha_trace.envs.sim.widgets import Frame, Handler

__all__ = ["APP", "PLACES", "setup_files", "entry"]

PLACES = ("Recent", "Starred", "Home", "Documents", "Downloads", "Music", "Pictures", "Videos", "Trash")
SEARCH, NEW_NAME = "fm.search", "fm.rn.name"
_ICONS = {"xlsx": "sheet", "ods": "sheet", "odt": "doc", "docx": "doc", "txt": "file", "pdf": "file",
          "jpg": "image", "png": "image", "zip": "zip", "odp": "doc"}


def entry(name: str, size: str, modified: str, *, folder: bool = False) -> dict[str, object]:
    return {"name": name, "size": size, "modified": modified, "folder": folder}


def setup_files(state: SimState, tree: dict[str, list[dict[str, object]]]) -> None:
    state.v.update({"fm.folder": "Documents", "fm.tree": tree, "fm.sel": "", "fm.back": (), "fm.opened": (),
                    "fm.searching": False, "fm.hidden": False, "fm.sort": "Name", "fm.starred": ()})


def _entries(state: SimState) -> list[dict[str, object]]:
    items = list(state.v["fm.tree"].get(state.v["fm.folder"], []))
    if not state.v["fm.hidden"]:
        items = [e for e in items if not str(e["name"]).startswith(".")]
    query = state.text.get(SEARCH, "").strip().lower() if state.v["fm.searching"] else ""
    if query:
        items = [e for e in items if query in str(e["name"]).lower()]
    if state.v["fm.sort"] == "Modified":
        items.sort(key=lambda e: (not e["folder"], str(e["modified"])), reverse=False)
    else:
        items.sort(key=lambda e: (not e["folder"], str(e["name"]).lower()))
    return items


def _go(state: SimState, folder: str) -> None:
    if folder == state.v["fm.folder"]:
        return
    state.v["fm.back"] = tuple(state.v["fm.back"]) + (state.v["fm.folder"],)
    state.v["fm.folder"], state.v["fm.sel"] = folder, ""
    state.scroll["fm.list"] = 0


def _back(state: SimState) -> None:
    if state.v["fm.back"]:
        state.v["fm.folder"] = state.v["fm.back"][-1]
        state.v["fm.back"] = state.v["fm.back"][:-1]
        state.v["fm.sel"] = ""


def _find(state: SimState, name: str) -> dict[str, object] | None:
    return next((e for e in state.v["fm.tree"].get(state.v["fm.folder"], []) if e["name"] == name), None)


def _open(state: SimState, name: str) -> None:
    found = _find(state, name)
    if found is None:
        return
    if found["folder"]:
        _go(state, f"{state.v['fm.folder']}/{name}" if state.v["fm.folder"] != "Home" else name)
    else:
        state.v["fm.opened"] = tuple(state.v["fm.opened"]) + (f"{state.v['fm.folder']}/{name}",)


def _open_selected(state: SimState) -> None:
    if state.v["fm.sel"]:
        _open(state, state.v["fm.sel"])


def _trash(state: SimState) -> None:
    found = _find(state, state.v["fm.sel"])
    if found is not None:
        state.v["fm.tree"][state.v["fm.folder"]].remove(found)
        state.v["fm.tree"].setdefault("Trash", []).append(found)
        state.v["fm.sel"] = ""


def _start_rename(state: SimState) -> None:
    if _find(state, state.v["fm.sel"]) is None:
        return
    state.v["fm.rn.target"] = state.v["fm.sel"]
    state.set_text(NEW_NAME, state.v["fm.sel"])
    state.open_dialog("fm.rename")
    state.focus_field(NEW_NAME, select=True)


def _rename_problem(state: SimState) -> str:
    new = state.text.get(NEW_NAME, "").strip()
    if not new:
        return "empty"
    if "/" in new:
        return "File names cannot contain \u201c/\u201d."
    if new != state.v["fm.rn.target"] and _find(state, new) is not None:
        return "A file with that name already exists."
    return ""


def _do_rename(state: SimState) -> None:
    if _rename_problem(state):
        return
    found = _find(state, state.v["fm.rn.target"])
    if found is not None:
        found["name"] = state.text.get(NEW_NAME, "").strip()
        state.v["fm.sel"] = found["name"]
    state.close_dialog()


def _toggle(key: str) -> Handler:
    def handler(state: SimState) -> None:
        state.v[key] = not state.v[key]
        if key == "fm.searching":
            state.set_text(SEARCH, "")
            state.focus = SEARCH if state.v[key] else ""
    return handler


def _star(state: SimState) -> None:
    if state.v["fm.sel"]:
        state.v["fm.starred"] = tuple(state.v["fm.starred"]) + (state.v["fm.sel"],)


def _item_menu(s: SimState) -> tuple[MenuItem, ...]:
    no = MenuItem
    return (MenuItem(label="Open", shortcut="Return", action=_open_selected),
            MenuItem(label="Open With", sub=(MenuItem(label="Text Editor", action=_open_selected),
                                             MenuItem(label="LibreOffice Writer", action=_open_selected),
                                             no(label="Other Application\u2026"))),
            SEP, no(label="Cut", shortcut="Ctrl+X"), no(label="Copy", shortcut="Ctrl+C"), no(label="Move to\u2026"),
            no(label="Copy to\u2026"), MenuItem(label="Move to Trash", shortcut="Delete", action=_trash),
            MenuItem(label="Rename\u2026", shortcut="F2", action=_start_rename), no(label="Compress\u2026"), SEP,
            MenuItem(label="Star", action=_star), no(label="Properties", shortcut="Ctrl+I"))


def _build(f: Frame, box: Box) -> None:
    s = f.state
    x, y, w, h = box
    panel(f, "fm.header", x, y, w, 46, colour=C.TITLE)
    button(f, "fm.back", "Back", x + 8, y + 8, w=30, h=30, icon="back", look="icon", on=_back,
           enabled=bool(s.v["fm.back"]))
    button(f, "fm.forward", "Forward", x + 40, y + 8, w=30, h=30, icon="forward", look="icon", enabled=False)
    px = x + 84
    parts = ["Home"] + ([p for p in s.v["fm.folder"].split("/")] if s.v["fm.folder"] != "Home" else [])
    for i, part in enumerate(parts):
        target = "/".join(parts[1:i + 1]) or "Home"
        pw = text_width(part) + 24
        button(f, f"fm.path.{i}", part, px, y + 8, w=pw, h=30, pressed=i == len(parts) - 1,
               on=lambda st, t=target: _go(st, t))
        px += pw + 4
    button(f, "fm.searchbtn", "Search", x + w - 114, y + 8, w=30, h=30, icon="search", look="icon",
           pressed=bool(s.v["fm.searching"]), on=_toggle("fm.searching"))
    view_items = (MenuItem(label="Sort by Name", checked=s.v["fm.sort"] == "Name",
                           action=lambda st: st.v.__setitem__("fm.sort", "Name")),
                  MenuItem(label="Sort by Modified", checked=s.v["fm.sort"] == "Modified",
                           action=lambda st: st.v.__setitem__("fm.sort", "Modified")), SEP,
                  MenuItem(label="Show Hidden Files", checked=bool(s.v["fm.hidden"]), action=_toggle("fm.hidden")))
    menu_button(f, "fm.view", "View options", x + w - 80, y + 8, view_items, icon="arrowdown", h=30)
    main_items = (MenuItem(label="New Folder\u2026", shortcut="Shift+Ctrl+N"), MenuItem(label="New Window"),
                  SEP, MenuItem(label="Paste", enabled=False), MenuItem(label="Select All", shortcut="Ctrl+A"),
                  SEP, MenuItem(label="Keyboard Shortcuts"), MenuItem(label="About Files"))
    menu_button(f, "fm.main", "Main menu", x + w - 44, y + 8, main_items, icon="hamburger", h=30)
    side_w = 190
    cy = y + 46
    panel(f, "fm.side", x, cy, side_w, h - 46, colour=C.SIDEBAR)
    list_view(f, "fm.places", "Places", x + 6, cy + 8, side_w - 12, len(PLACES) * 32 + 2,
              [Row(key=p, name=p, icon="folder") for p in PLACES], row_h=32, selected=s.v["fm.folder"],
              on_select=_go, look="sideitem")
    lx, lw = x + side_w + 10, w - side_w - 20
    ly = cy + 8
    if s.v["fm.searching"]:
        textfield(f, SEARCH, "Search current folder", lx, ly, lw, h=30, placeholder="Search current folder")
        ly += 38
    label(f, "fm.col.name", "Name", lx + 40, ly, look="caption")
    label(f, "fm.col.size", "Size", lx + lw - 150, ly, look="caption")
    label(f, "fm.col.modified", "Modified", lx + lw - 80, ly, look="caption")
    items = _entries(s)
    rows = [Row(key=str(e["name"]), name=str(e["name"]), value=f"{e['size']}   {e['modified']}",
                icon="folder" if e["folder"] else _ICONS.get(str(e["name"]).rsplit(".", 1)[-1], "file"))
            for e in items]
    list_h = (y + h - ly - 40) // 32 * 32 + 2
    list_view(f, "fm.list", s.v["fm.folder"].split("/")[-1], lx, ly + 26, lw, list_h, rows, row_h=32,
              selected=s.v["fm.sel"], on_select=lambda st, k: st.v.__setitem__("fm.sel", k), on_open=_open,
              on_context=lambda st, k: open_context("fm.ctx")(st))
    if not rows:
        label(f, "fm.empty", "Folder is empty" if not s.v["fm.searching"] else "No results found",
              lx + lw // 2 - 60, ly + 80, look="muted")
    context_menu(f, "fm.ctx", _item_menu(s))
    f.key("f2", _start_rename)
    f.key("delete", _trash)
    f.key("enter", _open_selected)
    f.key("ctrl+f", _toggle("fm.searching"))
    f.key("alt+left", _back)
    if "fm.rename" in s.dialogs:
        _rename_dialog(f)


def _rename_dialog(f: Frame) -> None:
    s = f.state
    problem = _rename_problem(s)
    with dialog(f, "fm.rename", f"Rename \u201c{s.v['fm.rn.target']}\u201d", 460, 190) as (x, y, w, h):
        label(f, "fm.rn.label", "File name", x, y)
        textfield(f, NEW_NAME, "File name", x, y + 26, w, on_enter=_do_rename)
        if problem and problem != "empty":
            label(f, "fm.rn.problem", problem, x, y + 60, look="muted")
        button(f, "fm.rn.cancel", "Cancel", x + w - 220, y + h - 34, w=100, h=32, on=lambda st: st.close_dialog())
        button(f, "fm.rn.ok", "Rename", x + w - 110, y + h - 34, w=110, h=32, look="primary", on=_do_rename,
               enabled=not problem)


def _title(state: SimState) -> str:
    return state.v["fm.folder"].split("/")[-1]


APP = App(name="Files", title=_title, build=_build)
