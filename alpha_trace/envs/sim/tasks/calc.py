"""Spreadsheet tasks (domain "calc")."""

from __future__ import annotations

import random

from alpha_trace.envs.sim.apps.calc import setup_calc
from alpha_trace.envs.sim.state import SimState
from alpha_trace.envs.sim.tasks.base import SimTask, sim_task

__all__ = ["TASKS"]


def _setup(state: SimState, rng: random.Random) -> None:
    months = ["Jan", "Feb", "Mar", "Apr", "May", "Jun"]
    start = rng.randrange(len(months))
    setup_calc(state, months[start:] + months[:start])


def _summary_label(state: SimState) -> bool:
    return state.v["ca.cells"]["Summary"].get("B2", "").strip() == "Q3 total"


def _first_row_frozen(state: SimState) -> bool:
    return tuple(state.v["ca.freeze"]) == (1, 0)


TASKS: tuple[SimTask, ...] = (
    sim_task(
        id="sim/calc/summary-cell-text",
        instruction="In the 'Summary' sheet, enter the text 'Q3 total' in cell B2.",
        app="calc", difficulty="medium", expected_steps=4, setup=_setup, check=_summary_label,
        traps=("the workbook opens on the 'Sales' sheet, which has its own B2",
               "typed text stays an uncommitted edit until Enter, Tab or a click elsewhere",
               "reachable two ways: clicking the cell, or typing B2 into the Name Box")),
    sim_task(
        id="sim/calc/freeze-header-row",
        instruction="Keep the first row of the sheet visible while I scroll down through the data.",
        app="calc", difficulty="easy", expected_steps=3, setup=_setup, check=_first_row_frozen,
        traps=("nested menu: View -> Freeze Cells -> Freeze First Row",
               "'Freeze First Column' and 'Split Window' are look-alikes",
               "second way: select A2, then 'Freeze Rows and Columns'")),
)
