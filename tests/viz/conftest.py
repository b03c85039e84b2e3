"""Fixtures for the viz tests: one small real trace of the simulator (recorded once per session) and its .rrd."""

from __future__ import annotations

from pathlib import Path

import pytest

from alpha_trace.config import RunOptions, SearchConfig
from alpha_trace.llm.scripted import ScriptedModel
from alpha_trace.runner import run_search
from recorder import McapRecorder

TASK = "sim/chrome/bing-default-search"
CONFIG = SearchConfig(iterations=3, expansion=3)


def record(path: Path, task: str = TASK, config: SearchConfig = CONFIG) -> Path:
    with McapRecorder(path) as rec:
        run_search(task, config, ScriptedModel(), rec, options=RunOptions(output=str(path)))
    return path


@pytest.fixture(scope="session")
def small_trace(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A real three-iteration search on the simulator (about 40 nodes, screenshots and all)."""
    return record(tmp_path_factory.mktemp("viz") / "small.mcap")


@pytest.fixture(scope="session")
def small_rrd(small_trace: Path, tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict]:
    from viz import export_rrd

    out = tmp_path_factory.mktemp("viz-rrd") / "small.rrd"
    return out, export_rrd(small_trace, out)
