"""Browser-settings tasks (domain "chrome")."""

from __future__ import annotations

import random

from alpha_trace.envs.sim.apps.browser import setup_browser
from alpha_trace.envs.sim.state import SimState
from alpha_trace.envs.sim.tasks.base import SimTask, sim_task

__all__ = ["TASKS"]


def _setup(state: SimState, rng: random.Random) -> None:
    setup_browser(state)


def _bing_is_default(state: SimState) -> bool:
    return state.v["br.engine"] == "Bing"


def _cookies_gone_history_kept(state: SimState) -> bool:
    return state.v["br.cookies"] == 0 and state.v["br.history"] == 214


TASKS: tuple[SimTask, ...] = (
    sim_task(
        id="sim/chrome/bing-default-search",
        instruction="Can you make Bing the main search engine when I look stuff up on the internet?",
        app="browser", difficulty="medium", expected_steps=5, setup=_setup, check=_bing_is_default,
        traps=("the target sits behind the unnamed-looking 'Customize and control Google Chrome' menu button",
               "'Reset settings' sits right next to 'Search engine' in the sidebar and resets the engine",
               "the new-tab search box searches the web instead of changing the engine",
               "reachable two ways: the Settings dropdown, or chrome://settings/searchEngines -> 'Make default'")),
    sim_task(
        id="sim/chrome/clear-cookies-keep-history",
        instruction="Delete all of my cookies and other site data from all time, but keep my browsing history.",
        app="browser", difficulty="hard", expected_steps=7, setup=_setup, check=_cookies_gone_history_kept,
        traps=("the dialog starts with 'Browsing history' checked and the time range at 'Last hour'",
               "'Cancel' next to 'Delete data'; nothing changes until the dialog is confirmed",
               "the dialog is reachable from the app menu, History submenu, Settings and Ctrl+Shift+Del")),
)
