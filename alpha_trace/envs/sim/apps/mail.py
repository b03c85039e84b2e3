"""A Thunderbird-like mail client: folders, message list, preview, context menus, drag to folder."""

from __future__ import annotations

from alpha_trace.envs.sim.apps import mail_compose as compose
from alpha_trace.envs.sim.apps.base import App, Box
from alpha_trace.envs.sim.kit import Row, button, label, list_view, panel, slug, textfield
from alpha_trace.envs.sim.menus import SEP, MenuItem, context_menu, menubar, open_context
from alpha_trace.envs.sim.state import SimState
from alpha_trace.envs.sim.theme import C
from alpha_trace.envs.sim.widgets import Frame, Handler, Widget

__all__ = ["APP", "FOLDERS", "setup_mail", "message"]

FOLDERS = ("Inbox", "Drafts", "Sent", "Archive", "Receipts", "Junk", "Trash")
SEARCH = "tb.search"


def message(id: str, subject: str, sender: str, date: str, body: str, *, folder: str = "Inbox",
            unread: bool = False, to: str = "me@example.com") -> dict[str, object]:
    return {"id": id, "subject": subject, "sender": sender, "to": to, "date": date, "body": body,
            "folder": folder, "unread": unread}


def setup_mail(state: SimState, messages: list[dict[str, object]]) -> None:
    state.v.update({"tb.folder": "Inbox", "tb.messages": messages, "tb.sel": "", "tb.next": 1})


def _find(state: SimState, msg_id: str) -> dict[str, object] | None:
    return next((m for m in state.v["tb.messages"] if m["id"] == msg_id), None)


def _in_folder(state: SimState) -> list[dict[str, object]]:
    query = state.text.get(SEARCH, "").strip().lower()
    out = [m for m in state.v["tb.messages"] if m["folder"] == state.v["tb.folder"]]
    if query:
        out = [m for m in out if query in str(m["subject"]).lower() or query in str(m["sender"]).lower()]
    return out


def _select(state: SimState, msg_id: str) -> None:
    state.v["tb.sel"] = msg_id
    found = _find(state, msg_id)
    if found is not None:
        found["unread"] = False


def _move(folder: str) -> Handler:
    def handler(state: SimState) -> None:
        found = _find(state, state.v["tb.sel"])
        if found is not None and found["folder"] != folder:
            found["folder"] = folder
            state.v["tb.sel"] = ""
    return handler


def _copy(folder: str) -> Handler:
    def handler(state: SimState) -> None:
        found = _find(state, state.v["tb.sel"])
        if found is not None and found["folder"] != folder:
            twin = dict(found, id=f"{found['id']}-copy{state.v['tb.next']}", folder=folder)
            state.v["tb.next"] += 1
            state.v["tb.messages"] = list(state.v["tb.messages"]) + [twin]
    return handler


def _mark(unread: bool) -> Handler:
    def handler(state: SimState) -> None:
        found = _find(state, state.v["tb.sel"])
        if found is not None:
            found["unread"] = unread
    return handler


def _drop(state: SimState, msg_id: str, target: str) -> None:
    for folder in FOLDERS:
        if target == f"tb.folders:{slug(folder)}":
            state.v["tb.sel"] = msg_id
            _move(folder)(state)


def _message_items(s: SimState) -> tuple[MenuItem, ...]:
    here = s.v["tb.folder"]
    selected = bool(s.v["tb.sel"])
    others = tuple(MenuItem(label=f, action=_move(f)) for f in FOLDERS if f != here)
    copies = tuple(MenuItem(label=f, action=_copy(f)) for f in FOLDERS if f != here)
    return (
        MenuItem(label="Open Message", enabled=selected), MenuItem(label="Reply", enabled=selected),
        MenuItem(label="Forward", enabled=selected), SEP,
        MenuItem(label="Archive", action=_move("Archive"), enabled=selected),
        MenuItem(label="Move To", sub=others, enabled=selected),
        MenuItem(label="Copy To", sub=copies, enabled=selected), SEP,
        MenuItem(label="Mark", enabled=selected, sub=(MenuItem(label="As Read", action=_mark(False)),
                                                      MenuItem(label="As Unread", action=_mark(True)),
                                                      MenuItem(label="As Junk", action=_move("Junk")))),
        MenuItem(label="Delete Message", action=_move("Trash"), enabled=selected))


def _menus(s: SimState) -> list[tuple[str, tuple[MenuItem, ...]]]:
    no = MenuItem
    return [
        ("File", (MenuItem(label="New", sub=(MenuItem(label="Message", action=compose.open_compose),
                                             no(label="Folder\u2026"), no(label="Address Book Contact\u2026"))),
                  no(label="Open Saved Message\u2026"), SEP, no(label="Get New Messages"),
                  no(label="Print\u2026", shortcut="Ctrl+P"), SEP, no(label="Quit", shortcut="Ctrl+Q"))),
        ("Edit", (no(label="Undo", shortcut="Ctrl+Z"), no(label="Copy"), no(label="Select All"), SEP,
                  no(label="Find", sub=(no(label="Search Messages\u2026"),)), no(label="Settings"))),
        ("View", (no(label="Toolbars", sub=(no(label="Menu Bar", checked=True),)), no(label="Layout"),
                  no(label="Sort by"), no(label="Message Body As"))),
        ("Go", tuple(MenuItem(label=f, action=_open_folder(f)) for f in FOLDERS)),
        ("Message", (MenuItem(label="New Message", shortcut="Ctrl+N", action=compose.open_compose), SEP)
         + _message_items(s)),
        ("Tools", (no(label="Address Book", shortcut="Ctrl+Shift+B"), no(label="Activity Manager"),
                   no(label="Message Filters"), SEP, no(label="Account Settings"))),
        ("Help", (no(label="Thunderbird Help"), no(label="About Thunderbird"))),
    ]


def _open_folder(folder: str) -> Handler:
    def handler(state: SimState) -> None:
        state.v["tb.folder"] = folder
        state.v["tb.sel"] = ""
        state.scroll["tb.list"] = 0
    return handler


def _build(f: Frame, box: Box) -> None:
    s = f.state
    x, y, w, h = box
    bar = menubar(f, "tb.menubar", x, y, w, _menus(s))
    ty = y + bar
    panel(f, "tb.toolbar", x, ty, w, 42, colour=C.WINDOW)
    button(f, "tb.get", "Get Messages", x + 8, ty + 7, h=28, on=lambda st: None)
    button(f, "tb.write", "Write", x + 130, ty + 7, w=80, h=28, look="primary", on=compose.open_compose)
    button(f, "tb.chat", "Chat", x + 218, ty + 7, w=64, h=28, on=lambda st: None)
    button(f, "tb.abook", "Address Book", x + 290, ty + 7, h=28, on=lambda st: None)
    button(f, "tb.tag", "Tag", x + 410, ty + 7, w=56, h=28, enabled=bool(s.v["tb.sel"]), on=lambda st: None)
    textfield(f, SEARCH, "Search messages", x + w - 330, ty + 7, 320, placeholder="Search messages")
    cy = ty + 42
    side_w = 200
    panel(f, "tb.side", x, cy, side_w, h - (cy - y), colour=C.SIDEBAR)
    counts = {folder: sum(1 for m in s.v["tb.messages"] if m["folder"] == folder and m["unread"])
              for folder in FOLDERS}
    rows = [Row(key=folder, name=folder, value=str(counts[folder]) if counts[folder] else "", icon="folder")
            for folder in FOLDERS]
    list_view(f, "tb.folders", "Folders", x + 6, cy + 8, side_w - 12, len(FOLDERS) * 30 + 2, rows, row_h=30,
              selected=s.v["tb.folder"], on_select=lambda st, k: _open_folder(k)(st), look="sideitem")
    lx, lw = x + side_w + 8, w - side_w - 16
    list_h = 30 * max(7, int((h - (cy - y)) * 0.45) // 30) + 2
    label(f, "tb.list.head.subject", "Subject", lx + 34, cy + 6, look="caption")
    label(f, "tb.list.head.from", "Correspondents", lx + int(lw * 0.58), cy + 6, look="caption")
    msgs = _in_folder(s)
    rows = [Row(key=str(m["id"]), name=str(m["subject"]), value=f"{m['sender']}  {m['date']}",
                icon="mail-unread" if m["unread"] else "mail") for m in msgs]
    list_view(f, "tb.list", f"{s.v['tb.folder']} messages", lx, cy + 30, lw, list_h, rows, row_h=30,
              selected=s.v["tb.sel"], on_select=_select, on_context=lambda st, k: open_context("tb.ctx")(st),
              on_drop=_drop, look="mailitem")
    if not msgs:
        label(f, "tb.list.empty", "No messages in this folder", lx + 20, cy + 46, look="muted")
    context_menu(f, "tb.ctx", _message_items(s))
    _preview(f, lx, cy + 30 + list_h + 8, lw, h - (cy - y) - list_h - 46)
    f.key("ctrl+n", compose.open_compose)
    f.key("delete", _move("Trash"))
    compose.build_compose(f)


def _preview(f: Frame, x: int, y: int, w: int, h: int) -> None:
    s = f.state
    found = _find(s, s.v["tb.sel"])
    panel(f, "tb.preview", x, y, w, h, colour=C.WHITE, border=True)
    if found is None:
        label(f, "tb.preview.none", "No message selected", x + w // 2 - 70, y + h // 2 - 10, look="muted")
        return
    label(f, "tb.pv.from", f"From: {found['sender']}", x + 14, y + 10)
    label(f, "tb.pv.subject", f"Subject: {found['subject']}", x + 14, y + 32, look="caption")
    label(f, "tb.pv.date", str(found["date"]), x + 14, y + 54, look="muted")
    for i, (name, action) in enumerate((("Reply", None), ("Forward", None), ("Archive", _move("Archive")),
                                        ("Junk", _move("Junk")), ("Delete", _move("Trash")))):
        button(f, f"tb.pv.{name.lower()}", name, x + w - 420 + i * 82, y + 10, w=76, h=28,
               on=action or (lambda st: None))
    f.add(Widget(id="tb.pv.body", role="document", name="Message body", value=str(found["body"]), x=x + 1,
                 y=y + 80, w=w - 2, h=h - 81, look="mailbody"))


def _title(state: SimState) -> str:
    return f"{state.v['tb.folder']} - Mozilla Thunderbird"


APP = App(name="Thunderbird Mail", title=_title, build=_build)
