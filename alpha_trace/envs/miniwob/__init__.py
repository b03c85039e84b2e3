"""MiniWoB++ in headless Chromium (extra `miniwob`): the task registry and the environment adapter.

Importing this package needs neither the extra nor a browser (so `alpha-trace tasks` lists the
tasks anywhere); creating an environment does, and says how to install what is missing.
"""

from __future__ import annotations

from alpha_trace.envs.miniwob.environment import (FingerprintBook, MiniWoBEnvironment, instantiate, instruction_of,
                                                  require_browser, score_of)
from alpha_trace.envs.miniwob.errors import (APT_INSTALL, EXTRA_INSTALL, BrowserMissingError, ExtraMissingError,
                                             RestoreMismatch)
from alpha_trace.envs.miniwob.registry import MiniWoBTask, get_miniwob_task, miniwob_task_definition, miniwob_tasks

# What a user imports; the other names above stay importable from here (the CLI and the tests use them).
__all__ = ["MiniWoBEnvironment", "MiniWoBTask", "miniwob_tasks", "get_miniwob_task", "require_browser",
           "BrowserMissingError", "ExtraMissingError"]
