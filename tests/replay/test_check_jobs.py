"""check_traces(jobs=N): traces checked in pool processes give the verdicts of checking them one by one, in order."""

from __future__ import annotations

import dataclasses
import gc

import pytest

import replay.check as check_module
from alpha_trace.errors import ConfigError
from alpha_trace.events import NodeSelected
from replay import check_traces, replay_trace
from tests.replay.conftest import rewrite


@pytest.fixture
def golden(sim_trace, wide_trace, tmp_path):
    """Two faithful traces, a replay of one, a tampered one (diverges at a NodeSelected) and a non-trace."""
    folder = tmp_path / "golden"
    folder.mkdir()
    (folder / "a.mcap").write_bytes(sim_trace.read_bytes())
    (folder / "b.mcap").write_bytes(wide_trace.read_bytes())
    replay_trace(sim_trace, output=folder / "c.mcap")

    def tamper(event):
        if isinstance(event, NodeSelected) and event.iteration == 1:
            return dataclasses.replace(event, path=event.path + ("9.9",))
        return event

    rewrite(wide_trace, folder / "d.mcap", tamper)
    (folder / "e.mcap").write_bytes(b"not a trace")
    return folder


def test_parallel_verdicts_equal_the_serial_ones_in_the_same_order(golden):
    serial = check_traces([golden])
    ended = []
    parallel = check_traces([golden], jobs=2, finished=lambda k, n, r: ended.append((k, n, r)))
    assert parallel == serial
    assert [r.identical for r in parallel] == [True, True, True, False, False]
    assert parallel[3].first_divergence.kind == "NodeSelected" and "not an MCAP file" in parallel[4].error
    assert [(k, n) for k, n, _ in ended] == [(i, 5) for i in range(1, 6)]
    assert sorted(r.path for _, _, r in ended) == sorted(r.path for r in serial)


def test_one_by_one_the_finished_hook_follows_the_order(golden):
    ended = []
    results = check_traces([golden], finished=lambda k, n, r: ended.append((k, r.path)))
    assert ended == [(i, r.path) for i, r in enumerate(results, 1)]


def test_more_jobs_than_traces_and_a_single_trace(golden):
    assert check_traces([golden / "a.mcap", golden / "d.mcap"], jobs=8) == check_traces(
        [golden / "a.mcap", golden / "d.mcap"])
    [alone] = check_traces([golden / "a.mcap"], jobs=4)  # one trace: checked in this process
    assert alone.identical


@pytest.mark.parametrize("jobs", [0, -1, True, "2", 1.5])
def test_a_bad_jobs_value_is_a_config_error(golden, jobs):
    with pytest.raises(ConfigError, match="--jobs"):
        check_traces([golden], jobs=jobs)


def test_a_worker_pauses_the_collector_only_when_the_caller_had(golden, monkeypatch):
    seen = []

    def fake_check(path, *, workers=1, sink=None):
        seen.append(gc.isenabled())
        return check_module.CheckResult(path=path, identical=True)

    monkeypatch.setattr(check_module, "check_trace", fake_check)
    assert gc.isenabled()
    check_module._check_job(check_module._CheckJob(str(golden / "a.mcap"), 1, paused=True))
    check_module._check_job(check_module._CheckJob(str(golden / "a.mcap"), 1, paused=False))
    assert seen == [False, True] and gc.isenabled()
    jobs = [check_module._CheckJob(str(golden / n), 1, False) for n in ("a.mcap", "e.mcap")]
    assert jobs[0].cost_hint() > jobs[1].cost_hint() > 0
    assert check_module._CheckJob(str(golden / "missing.mcap"), 1, False).cost_hint() == 0.0
