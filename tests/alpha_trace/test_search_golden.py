"""The built-in search records exactly what it recorded before: each golden scenario (parallel workers,
chunks, both judges, dives, abandoned expansions, judge retries, a dead or refusing endpoint, Ctrl-C, a
failed reset) hands its sink the same events, images and flushes, in the same order, as the golden file
(tests/alpha_trace/search_golden.py says how it was made and how to re-write it)."""

from __future__ import annotations

import pytest

from tests.alpha_trace.search_golden import SCENARIOS, load, record

GOLDEN = load()


def _first_difference(got: list, want: list) -> str:
    for i, (a, b) in enumerate(zip(got, want)):
        if a != b:
            return f"item {i}: got {str(a)[:300]}\n  want {str(b)[:300]}"
    return f"lengths differ: got {len(got)}, want {len(want)}"


def test_every_scenario_has_its_golden_stream():
    assert sorted(GOLDEN) == sorted(SCENARIOS)


@pytest.mark.parametrize("name", sorted(SCENARIOS))
def test_the_search_records_its_golden_stream(name):
    got = record(name)
    assert got == GOLDEN[name], _first_difference(got, GOLDEN[name])
