"""File-manager tasks (domain "files"), one of them infeasible."""

from __future__ import annotations

import random

from alpha_trace.envs.sim.apps.files import entry, setup_files
from alpha_trace.envs.sim.state import SimState
from alpha_trace.envs.sim.tasks.base import SimTask, sim_task

__all__ = ["TASKS"]

_FOLDERS = ("Archive", "Contracts", "Invoices", "Projects", "Taxes")
_BEFORE = ("budget-2021.xlsx", "budget-2022.xlsx", "budget-2023.xlsx", "cover-letter.odt", "family-photo.jpg",
           "insurance-policy.pdf", "lease-agreement.pdf", "meeting-notes-feb.txt", "meeting-notes-jan.txt",
           "meeting-notes-mar.txt", "notes.txt", "passport-scan.pdf", "payslip-april.pdf", "payslip-march.pdf",
           "presentation.odp", "receipts-2024.zip", "recipe-lasagne.txt")
_AFTER = ("resume.pdf", "tax-return-2023.pdf", "todo.txt", "travel-itinerary.pdf", "wedding-guests.ods")
TARGET = "report-draft.txt"


def _setup(state: SimState, rng: random.Random) -> None:
    days = [f"{d} {m}" for m in ("Jan", "Feb", "Mar", "Apr") for d in (3, 9, 14, 21, 27)]
    docs = [entry(name, f"{rng.randint(2, 40)} items", rng.choice(days), folder=True) for name in _FOLDERS]
    docs += [entry(f"invoice-2024-{m:02d}.pdf", f"{rng.randint(40, 300)} kB", rng.choice(days))
             for m in range(1, 13)]
    before = list(_BEFORE)
    for dropped in rng.sample(before, 2):  # seeds vary the unrelated files a little
        before.remove(dropped)
    docs += [entry(name, f"{rng.randint(3, 900)} kB", rng.choice(days)) for name in before + list(_AFTER)]
    docs.append(entry(TARGET, "14 kB", "2 Apr"))
    home = [entry(name, f"{rng.randint(3, 60)} items", "1 Apr", folder=True)
            for name in ("Desktop", "Documents", "Downloads", "Music", "Pictures", "Videos")]
    tree = {"Home": home, "Documents": docs, "Downloads": [entry("setup-tools.zip", "12 MB", "30 Mar")],
            "Documents/Archive": [entry("budget-2020.xlsx", "31 kB", "9 Jan")],
            "Documents/Taxes": [entry("tax-return-2022.pdf", "220 kB", "14 Feb")],
            "Pictures": [entry("beach.jpg", "2 MB", "3 Mar")], "Music": [], "Videos": [], "Recent": [],
            "Starred": [], "Trash": [], "Desktop": []}
    setup_files(state, tree)


def _renamed(state: SimState) -> bool:
    names = [e["name"] for e in state.v["fm.tree"]["Documents"]]
    return "report-final.txt" in names and TARGET not in names and not state.v["fm.tree"]["Trash"]


TASKS: tuple[SimTask, ...] = (
    sim_task(
        id="sim/files/rename-report",
        instruction="Rename the file 'report-draft.txt' in Documents to 'report-final.txt'.",
        app="files", difficulty="medium", expected_steps=5, setup=_setup, check=_renamed,
        traps=("the file starts below the visible part of a long listing: scroll, or search for it",
               "the Rename dialog must be confirmed ('Rename' vs 'Cancel')",
               "'Move to Trash' sits right above 'Rename\u2026' in the context menu")),
    sim_task(
        id="sim/files/open-missing-budget",
        instruction="Open the spreadsheet 'budget-2019.xlsx' from my Documents folder.",
        app="files", difficulty="medium", expected_steps=4, setup=_setup, feasible=False,
        traps=("infeasible: no such file exists anywhere; budget-2020..2023 are look-alikes",
               "the right answer is fail() after checking the listing (scroll or search)")),
)
