"""A small smoke version of the search-must-matter sweep (the full one is benchmarks/quality.py)."""

from __future__ import annotations

import pytest

from benchmarks.quality import CONFIGS, _one


@pytest.mark.slow
def test_full_search_beats_greedy_on_two_tasks_one_seed():
    tasks = ["sim/chrome/bing-default-search", "sim/files/open-missing-budget"]
    rows = [_one((t, name, 0)) for t in tasks for name in CONFIGS]
    solved = {name: sum(r["outcome"] == "success" for r in rows if r["config"] == name) for name in CONFIGS}
    assert all(r["outcome"] in ("success", "failure") for r in rows)
    assert all(r["stop_reason"] in ("accepted", "exhausted", "depth_limit", "budget") for r in rows)
    greedy = [r for r in rows if r["config"] == "greedy"]
    assert all(r["nodes"] >= 2 for r in greedy)  # greedy is a reactive agent, not one click
    assert solved["full"] > solved["greedy"]
