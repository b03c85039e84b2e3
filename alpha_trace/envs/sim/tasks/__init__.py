"""The registry of simulated tasks, one module per domain."""

from __future__ import annotations

from alpha_trace.env import TaskSpec
from alpha_trace.envs.sim.tasks import calc, chrome, files, os_settings, thunderbird, vlc, writer
from alpha_trace.envs.sim.tasks.base import SimTask
from alpha_trace.errors import UnknownTaskError

__all__ = ["sim_tasks", "get_sim_task", "sim_task_definition", "SimTask"]

_MODULES = (chrome, writer, calc, thunderbird, files, os_settings, vlc)
_TASKS: dict[str, SimTask] = {task.spec.id: task for module in _MODULES for task in module.TASKS}


def sim_tasks() -> dict[str, TaskSpec]:
    """Every simulated task's spec, keyed by id, in a fixed order."""
    return {task_id: task.spec for task_id, task in _TASKS.items()}


def get_sim_task(task_id: str) -> TaskSpec:
    """The spec of one simulated task; raises UnknownTaskError for an id no sim task has."""
    return sim_task_definition(task_id).spec


def sim_task_definition(task_id: str) -> SimTask:
    """The full definition (setup and checker) behind a task id."""
    try:
        return _TASKS[task_id]
    except KeyError:
        raise UnknownTaskError(task_id) from None
