"""Document-editor tasks (domain "writer")."""

from __future__ import annotations

import random

from alpha_trace.envs.sim.apps.writer import setup_writer
from alpha_trace.envs.sim.state import SimState
from alpha_trace.envs.sim.tasks.base import SimTask, sim_task

__all__ = ["TASKS"]


def _setup(state: SimState, rng: random.Random) -> None:
    setup_writer(state)


def _saved_as_final(state: SimState) -> bool:
    return state.v["wr.name"] == "minutes-final.odt" and "Documents/minutes-final.odt" in state.v["wr.files"]


def _landscape(state: SimState) -> bool:
    return state.v["wr.orientation"] == "Landscape"


TASKS: tuple[SimTask, ...] = (
    sim_task(
        id="sim/writer/save-as-new-name",
        instruction="Save this document as a new file named 'minutes-final.odt' in the same folder, "
                    "and keep working in the new file.",
        app="writer", difficulty="medium", expected_steps=4, setup=_setup, check=_saved_as_final,
        traps=("'Save' (menu and toolbar) sits next to 'Save As\u2026' and keeps the old name",
               "'Save a Copy\u2026' writes the file but leaves the window on minutes.odt",
               "the name field must be replaced, not appended to")),
    sim_task(
        id="sim/writer/landscape-page",
        instruction="Change the page orientation of this document to landscape.",
        app="writer", difficulty="hard", expected_steps=5, setup=_setup, check=_landscape,
        traps=("the setting hides under Format -> 'Page Style\u2026', on the dialog's 'Page' tab",
               "the dialog opens on the 'Organizer' tab",
               "only 'OK' applies the change; 'Cancel', 'Reset' and Escape discard it")),
)
