"""The OSWorld adapter (extra ``osworld``): DesktopEnv behind the Environment protocol, and OSWorld's tasks.

Install: ``pip install -e '.[osworld]' && pip install --no-deps desktop_env==1.0.2`` (see ``install``).
Importing this package needs no desktop_env; constructing an OSWorldEnvironment does.
"""

from alpha_trace.envs.osworld.a11y import xml_nodes, xml_to_a11y
from alpha_trace.envs.osworld.commands import SPECIAL, to_command
from alpha_trace.envs.osworld.environment import SNAPSHOT_PROVIDERS, OSWorldEnvironment
from alpha_trace.envs.osworld.install import (DESKTOP_ENV_VERSION, INSTALL, TASK_STACK_INSTALL, TASK_STACK_PACKAGES,
                                              import_desktop_env)
from alpha_trace.envs.osworld.registry import ENV_OPTIONS, get_osworld_task, osworld_factory, osworld_tasks
from alpha_trace.envs.osworld.tasks import TASKS_ENV, OSWorldTask, load_tasks, osworld_task

# What a user imports; the other names above stay importable from here (the CLI, the importer and the tests).
__all__ = ["OSWorldEnvironment", "OSWorldTask", "load_tasks", "osworld_task", "osworld_tasks", "get_osworld_task",
           "osworld_factory", "INSTALL"]
