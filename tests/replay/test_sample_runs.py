"""The golden sample runs: each replays identically (three times in all), and the folder passes `check`."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest
from typer.testing import CliRunner

from alpha_trace.cli import app
from recorder import TraceReader
from replay import replay_trace

SAMPLES = Path(__file__).resolve().parents[2] / "sample_runs"
TRACES = sorted(SAMPLES.glob("*.mcap"))
RERECORD = "re-record them with `.venv/bin/python sample_runs/record.py`"


def _recipe():
    spec = importlib.util.spec_from_file_location("sample_runs_record", SAMPLES / "record.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_sample_runs_cover_what_the_suite_promises():
    recipe = _recipe()
    assert sorted(p.stem for p in TRACES) == sorted(recipe.RUNS), f"sample_runs/ and record.py disagree: {RERECORD}"
    configs = [TraceReader(p).run_started for p in TRACES]
    assert len(TRACES) >= 6
    assert {c.config["chunk"] for c in configs} >= {1, 5}
    assert {c.config["judge"] for c in configs} == {"comparative", "independent"}
    assert {c.config["backup"] for c in configs} == {"max", "mean"}
    assert any(not c.task["feasible"] for c in configs)
    assert all(p.stat().st_size < 5 * 1024 * 1024 for p in TRACES)
    readme = (SAMPLES / "README.md").read_text(encoding="utf-8")
    for name in recipe.RUNS:  # the exact command of every trace is documented
        assert recipe.command(name) in readme


def test_alpha_trace_check_passes_on_sample_runs():
    res = CliRunner().invoke(app, ["check", str(SAMPLES)])
    assert res.exit_code == 0, f"{res.output}\nthe sample runs no longer replay: {RERECORD}"


@pytest.mark.parametrize("trace", TRACES, ids=lambda p: p.stem)
def test_each_sample_run_replays_identically_again_and_again(trace):
    # with the check above, three identical replays of every sample run
    for workers in (1, 2):
        result = replay_trace(trace, verify=True, workers=workers)
        assert result.identical, f"{trace.name}: {result.first_divergence and result.first_divergence.describe()}"
        assert result.coverage.live == result.coverage.skipped == 0
