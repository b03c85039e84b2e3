"""The mail client's compose window (a modal window here) and its "save before closing?" prompt."""

from __future__ import annotations

from alpha_trace.envs.sim.kit import button, combo, label, states, textfield
from alpha_trace.envs.sim.menus import dialog
from alpha_trace.envs.sim.state import SimState
from alpha_trace.envs.sim.widgets import Frame, Widget

__all__ = ["open_compose", "build_compose"]

TO, SUBJECT, BODY = "tb.c.to", "tb.c.subject", "tb.c.body"


def open_compose(state: SimState) -> None:
    if "tb.compose" in state.dialogs:
        return
    for field in (TO, SUBJECT, BODY):
        state.set_text(field, "")
    state.v.update({"tb.c.from": "Sam Rivera <me@example.com>", "tb.c.draft": ""})
    state.open_dialog("tb.compose")
    state.focus_field(TO)  # a new message starts in the To field


def _fields(state: SimState) -> dict[str, object]:
    return {"to": state.text.get(TO, "").strip(), "subject": state.text.get(SUBJECT, "").strip(),
            "body": state.text.get(BODY, ""), "sender": "Sam Rivera", "date": "Today 10:24", "unread": False}


def _save_draft(state: SimState) -> None:
    fields = _fields(state)
    draft_id = state.v["tb.c.draft"]
    for m in state.v["tb.messages"]:
        if m["id"] == draft_id:
            m.update(fields)
            return
    draft_id = f"draft-{state.v['tb.next']}"
    state.v["tb.next"] += 1
    state.v["tb.c.draft"] = draft_id
    state.v["tb.messages"] = list(state.v["tb.messages"]) + [dict(fields, id=draft_id, folder="Drafts")]


def _send(state: SimState) -> None:
    fields = _fields(state)
    if "@" not in str(fields["to"]):
        state.open_dialog("tb.noto")
        return
    draft_id = state.v["tb.c.draft"]
    kept = [m for m in state.v["tb.messages"] if m["id"] != draft_id]
    sent_id = f"sent-{state.v['tb.next']}"
    state.v["tb.next"] += 1
    state.v["tb.messages"] = kept + [dict(fields, id=sent_id, folder="Sent")]
    state.close_dialog()


def _close(state: SimState) -> None:
    if any(state.text.get(f, "") for f in (TO, SUBJECT, BODY)):
        state.open_dialog("tb.closeprompt")
    else:
        state.close_dialog()


def _prompt_save(state: SimState) -> None:
    state.close_dialog()
    _save_draft(state)
    state.close_dialog()


def _prompt_discard(state: SimState) -> None:
    state.close_dialog()
    state.close_dialog()


def build_compose(f: Frame) -> None:
    s = f.state
    if "tb.compose" not in s.dialogs:
        return
    subject = s.text.get(SUBJECT, "").strip() or "(no subject)"
    with dialog(f, "tb.compose", f"Write: {subject} - Thunderbird", 800, 540, on_cancel=_close) as (x, y, w, h):
        button(f, "tb.c.send", "Send", x, y, w=80, h=30, look="primary", on=_send)
        button(f, "tb.c.spell", "Spelling", x + 88, y, w=90, h=30, on=lambda st: None)
        button(f, "tb.c.attach", "Attach", x + 186, y, w=80, h=30, on=lambda st: None)
        button(f, "tb.c.security", "Security", x + 274, y, w=90, h=30, on=lambda st: None)
        button(f, "tb.c.save", "Save", x + 372, y, w=70, h=30, on=_save_draft)
        fy = y + 44
        label(f, "tb.c.from:label", "From", x, fy + 4)
        combo(f, "tb.c.from", "From", x + 70, fy, 360, "tb.c.from",
              ("Sam Rivera <me@example.com>", "Sam Rivera <sam.rivera@work.example.com>"))
        label(f, "tb.c.to:label", "To", x, fy + 42)
        textfield(f, TO, "To", x + 70, fy + 38, w - 70)
        label(f, "tb.c.subject:label", "Subject", x, fy + 80)
        textfield(f, SUBJECT, "Subject", x + 70, fy + 76, w - 70)
        focused = s.focus == BODY
        f.add(Widget(id=BODY, role="document", name="Message body", value=s.text.get(BODY, ""), x=x,
                     y=fy + 116, w=w, h=h - (fy + 116 - y), look="mailbody", focusable=True,
                     states=states(True, "editable", "focused" if focused else None),
                     on_enter=lambda st: st.insert(BODY, "\n")))
    if "tb.closeprompt" in s.dialogs:
        with dialog(f, "tb.closeprompt", "Save Message", 480, 180) as (x, y, w, h):
            label(f, "tb.cp.text", "Save this message to your Drafts folder before closing?", x, y + 6)
            button(f, "tb.cp.discard", "Don't Save", x, y + h - 34, w=110, h=32, on=_prompt_discard)
            button(f, "tb.cp.cancel", "Cancel", x + w - 210, y + h - 34, w=100, h=32,
                   on=lambda st: st.close_dialog())
            button(f, "tb.cp.save", "Save", x + w - 100, y + h - 34, w=100, h=32, look="primary", on=_prompt_save)
    if "tb.noto" in s.dialogs:
        with dialog(f, "tb.noto", "Thunderbird", 420, 160) as (x, y, w, h):
            label(f, "tb.noto.text", "Please specify at least one recipient.", x, y + 6)
            button(f, "tb.noto.ok", "OK", x + w - 100, y + h - 34, w=100, h=32, look="primary",
                   on=lambda st: st.close_dialog())
