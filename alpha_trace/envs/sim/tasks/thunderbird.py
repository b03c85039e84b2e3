"""Mail-client tasks (domain "thunderbird")."""

from __future__ import annotations

import random

from alpha_trace.envs.sim.apps.mail import message, setup_mail
from alpha_trace.envs.sim.state import SimState
from alpha_trace.envs.sim.tasks.base import SimTask, sim_task

__all__ = ["TASKS"]

_INBOX = (
    ("Weekly team sync notes", "Priya Shah", "Mon 09:12"),
    ("Your parcel is on its way", "ShipFast", "Mon 08:40"),
    ("Re: Budget review schedule", "Alex Moreno", "Sun 17:03"),
    ("Invoice #4471 from Cloudly", "Cloudly Billing", "Sun 11:20"),
    ("Lunch on Thursday?", "Jordan Lee", "Sat 13:45"),
    ("Security alert for your account", "Accounts Team", "Fri 22:10"),
    ("Q3 roadmap draft", "Priya Shah", "Fri 16:32"),
    ("Newsletter: May edition", "Community Digest", "Fri 07:00"),
    ("Re: Office move", "Facilities", "Thu 15:18"),
    ("Photos from the offsite", "Jordan Lee", "Thu 10:02"),
    ("Password reset requested", "IT Helpdesk", "Wed 18:44"),
    ("Welcome to the beta", "Product Team", "Wed 09:30"),
)
_TARGET = ("Conference travel receipts", "Dana Whitfield", "Mon 10:05")


def _setup(state: SimState, rng: random.Random) -> None:
    others = list(_INBOX)
    rng.shuffle(others)
    msgs = [message(f"m{i}", s, who, when, f"Hi Sam,\n\nThis is the message about: {s}.\n\nBest,\n{who}",
                    unread=i % 3 == 0) for i, (s, who, when) in enumerate(others)]
    subject, who, when = _TARGET
    target = message("m-receipts", subject, who, when,
                     "Hi Sam,\n\nAttached are the hotel and train receipts from the Lisbon conference.\n\nDana",
                     unread=True)
    msgs.insert(rng.randint(1, 5), target)
    msgs.append(message("d-old", "Notes for Monday", "Sam Rivera", "Fri 18:00", "- agenda\n- budget",
                        folder="Drafts", to="priya.shah@example.com"))
    setup_mail(state, msgs)


def _draft_saved(state: SimState) -> bool:
    def match(m: dict[str, object]) -> bool:
        return m["to"] == "alex.moreno@example.com" and str(m["subject"]).strip() == "Budget review"
    drafts = [m for m in state.v["tb.messages"] if m["folder"] == "Drafts" and match(m)]
    sent = [m for m in state.v["tb.messages"] if m["folder"] == "Sent" and match(m)]
    return bool(drafts) and not sent


def _moved(state: SimState) -> bool:
    folders = [m["folder"] for m in state.v["tb.messages"] if str(m["id"]).startswith("m-receipts")]
    return folders == ["Receipts"]


TASKS: tuple[SimTask, ...] = (
    sim_task(
        id="sim/thunderbird/draft-budget-review",
        instruction="Write a new email to 'alex.moreno@example.com' with the subject 'Budget review' "
                    "and save it as a draft without sending it.",
        app="mail", difficulty="medium", expected_steps=6, setup=_setup, check=_draft_saved,
        traps=("the compose window's 'Send' button sits next to 'Save'",
               "closing the compose window asks 'Save' / 'Don't Save' / 'Cancel'",
               "an existing draft and a 'Re: Budget review schedule' mail share words with the instruction")),
    sim_task(
        id="sim/thunderbird/move-to-receipts",
        instruction="Move the email about 'Conference travel receipts' into my 'Receipts' folder.",
        app="mail", difficulty="medium", expected_steps=4, setup=_setup, check=_moved,
        traps=("nested menus: right-click (or Message) -> Move To -> Receipts",
               "'Copy To' and 'Archive' are look-alikes that leave the mail in the wrong place",
               "second way: drag the message onto the Receipts folder")),
)
