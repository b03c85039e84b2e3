"""What an application is: a launcher name, a window title, and a builder of its widgets."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from alpha_trace.envs.sim.state import SimState
from alpha_trace.envs.sim.widgets import Frame

__all__ = ["App", "Box"]

Box = tuple[int, int, int, int]  # x, y, w, h of the window's content area


@dataclass(frozen=True, slots=True, kw_only=True)
class App:
    """An application: a pure builder from state to widgets inside its window."""

    name: str
    title: Callable[[SimState], str]
    build: Callable[[Frame, Box], None]
