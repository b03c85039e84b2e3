"""The simulated applications, keyed by the name a task opens."""

from __future__ import annotations

from alpha_trace.envs.sim.apps import browser, calc, files, mail, player, settings, writer
from alpha_trace.envs.sim.apps.base import App, Box

__all__ = ["App", "APPS", "Box"]

APPS: dict[str, App] = {"browser": browser.APP, "writer": writer.APP, "calc": calc.APP, "mail": mail.APP,
                        "files": files.APP, "settings": settings.APP, "player": player.APP}
