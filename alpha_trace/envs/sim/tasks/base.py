"""What a simulated task is: its public spec, the app it opens, its initial state and its checker."""

from __future__ import annotations

import random
from dataclasses import dataclass
from typing import Callable

from alpha_trace.env import TaskSpec
from alpha_trace.envs.sim.state import SimState

__all__ = ["SimTask", "sim_task"]

Setup = Callable[[SimState, random.Random], None]
Check = Callable[[SimState], bool]


@dataclass(frozen=True, slots=True, kw_only=True)
class SimTask:
    """A task of the simulated desktop.

    ``setup`` fills the app's model values for a seed; ``check`` is the programmatic evaluator
    (ignored for infeasible tasks, whose only success is a final ``fail()``). ``traps`` documents
    the distractors the task was built around.
    """

    spec: TaskSpec
    app: str
    setup: Setup
    check: Check
    traps: tuple[str, ...] = ()


def _never(state: SimState) -> bool:
    return False


def sim_task(*, id: str, instruction: str, app: str, difficulty: str, expected_steps: int, setup: Setup,
             check: Check | None = None, feasible: bool = True, traps: tuple[str, ...] = ()) -> SimTask:
    """Build a task; the domain is the second part of its id (``sim/<domain>/<name>``)."""
    domain = id.split("/")[1]
    spec = TaskSpec(id=id, instruction=instruction, environment="sim", domain=domain, difficulty=difficulty,
                    expected_steps=expected_steps, feasible=feasible)
    return SimTask(spec=spec, app=app, setup=setup, check=check or _never, traps=traps)
