"""benchmarks.check_jobs on the sample runs, one round: both ways give the same verdicts, and the figures add up."""

from __future__ import annotations

from pathlib import Path

import pytest

from benchmarks.check_jobs import measure_check_jobs

SAMPLES = sorted((Path(__file__).resolve().parents[1] / "sample_runs").glob("*.mcap"))


def test_one_round_on_the_sample_runs():
    r = measure_check_jobs(SAMPLES, rounds=1)
    assert r["traces"] == len(SAMPLES) == r["identical"]
    [row] = r["rounds"]
    assert row["speedup"] == pytest.approx(row["one_s"] / row["jobs_2_s"], rel=0.01)
    assert row["over_ceiling"] == pytest.approx(row["speedup"] / row["ceiling"], rel=0.01)
    assert r["speedup"] == row["speedup"] and row["ceiling"] > 0


def test_it_needs_two_traces_and_a_round():
    with pytest.raises(ValueError):
        measure_check_jobs(SAMPLES[:1])
    with pytest.raises(ValueError):
        measure_check_jobs(SAMPLES, rounds=0)
