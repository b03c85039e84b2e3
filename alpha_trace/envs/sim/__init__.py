"""The built-in simulated desktop: a deterministic Pillow-rendered GUI and its task suite."""

from __future__ import annotations

from alpha_trace.envs.sim.environment import RESOLUTIONS, SimEnvironment
from alpha_trace.envs.sim.state import SimState
from alpha_trace.envs.sim.tasks import SimTask, get_sim_task, sim_task_definition, sim_tasks

__all__ = ["SimEnvironment", "RESOLUTIONS", "SimState", "SimTask", "sim_tasks", "get_sim_task",
           "sim_task_definition"]
