"""Operating-system settings tasks (domain "os")."""

from __future__ import annotations

import random

from alpha_trace.envs.sim.apps.settings import setup_settings
from alpha_trace.envs.sim.state import SimState
from alpha_trace.envs.sim.tasks.base import SimTask, sim_task

__all__ = ["TASKS"]


def _setup(state: SimState, rng: random.Random) -> None:
    setup_settings(state, rng.choice(("Wi-Fi", "Network", "Displays")))


def _never_blank(state: SimState) -> bool:
    return state.v["os.blank"] == "Never"


def _tokyo(state: SimState) -> bool:
    return state.v["os.tz"] == "Asia/Tokyo" and not state.v["os.auto_tz"]


TASKS: tuple[SimTask, ...] = (
    sim_task(
        id="sim/os/never-blank-screen",
        instruction="Stop the screen from turning off when I'm not using the computer.",
        app="settings", difficulty="easy", expected_steps=3, setup=_setup, check=_never_blank,
        traps=("the setting is called 'Screen Blank' on the 'Power' page, words the instruction does not use",
               "'Dim Screen', 'Automatic Suspend' and the Power Mode radios are look-alikes",
               "the choice is a drop-down that must be opened")),
    sim_task(
        id="sim/os/timezone-tokyo",
        instruction="Change my computer's time zone to Tokyo.",
        app="settings", difficulty="hard", expected_steps=7, setup=_setup, check=_tokyo,
        traps=("'System' is the last sidebar entry, below the visible part at 1280x800 (scroll or search)",
               "the 'Time Zone' button is disabled until 'Automatic Time Zone' is switched off",
               "'Automatic Date & Time' is a look-alike switch",
               "Tokyo starts below the visible part of the city list (scroll or type in the search field)")),
)
