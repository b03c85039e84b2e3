"""A small smoke version of the search-must-matter sweep (the full one is benchmarks/quality.py)."""

from __future__ import annotations

import pytest

from benchmarks.quality import CONFIGS, _one


@pytest.mark.slow
def test_sweep_rows_for_two_tasks_one_seed():
    """The sweep's machinery on 2 tasks x 1 seed: rows complete, greedy is one trajectory, full search
    explores a tree. (Whether full solves more than greedy is the bar the full sweep measures.)"""
    tasks = ["sim/chrome/bing-default-search", "sim/files/open-missing-budget"]
    rows = {(r["task"], r["config"]): r for r in (_one((t, name, 0)) for t in tasks for name in CONFIGS)}
    for row in rows.values():
        assert row["outcome"] in ("success", "failure")
        assert row["stop_reason"] in ("accepted", "exhausted", "depth_limit", "budget")
    for t in tasks:
        greedy, full = rows[(t, "greedy")], rows[(t, "full")]
        assert greedy["nodes"] >= 2  # a reactive agent, not a single click
        assert full["nodes"] > greedy["nodes"] and full["calls"] > greedy["calls"]
