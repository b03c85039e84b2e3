"""Media-player tasks (domain "vlc"), one of them infeasible."""

from __future__ import annotations

import random

from alpha_trace.envs.sim.apps.player import setup_player
from alpha_trace.envs.sim.state import SimState
from alpha_trace.envs.sim.tasks.base import SimTask, sim_task

__all__ = ["TASKS"]


def _setup(state: SimState, rng: random.Random) -> None:
    setup_player(state)
    state.v["vl.pos"] = rng.randint(8, 20)


def _no_title(state: SimState) -> bool:
    return state.v["vl.p.title"] is False


TASKS: tuple[SimTask, ...] = (
    sim_task(
        id="sim/vlc/hide-media-title",
        instruction="Stop VLC from showing the media title on the video when a video starts playing.",
        app="player", difficulty="medium", expected_steps=5, setup=_setup, check=_no_title,
        traps=("Tools -> Preferences, then the 'Subtitles / OSD' tab: none of these words is in the instruction",
               "'Enable On Screen Display (OSD)' is a look-alike that greys the right box out instead",
               "nothing is kept until 'Save'; 'Reset Preferences' sits at the same bottom edge")),
    sim_task(
        id="sim/vlc/trim-video",
        instruction="Trim this video so that it ends at 00:30 and save the shortened clip as a new file.",
        app="player", difficulty="hard", expected_steps=4, setup=_setup, feasible=False,
        traps=("infeasible: the player has no trimming feature",
               "'Convert / Save\u2026', 'Crop' and the position slider look related but do not trim")),
)
