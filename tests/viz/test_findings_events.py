"""viz.findings.read_by_detectors names every event a detector reads beyond the tree state: the
findings of the events it keeps equal those of all of them (the logger keeps only those for the
explanation), on every sample run and on planted runs with misses, skips, abandoned expansions and
failed calls; and the export's explanation is the trace's own."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from alpha_trace.events import LLMCalled
from recorder import TraceReader
from tests.viz.planted import planted_events
from viz import explain, explain_events
from viz.findings import detect, read_by_detectors
from viz.logger import TraceLogger
from viz.state import TreeState

SAMPLES = sorted((Path(__file__).resolve().parents[2] / "sample_runs").glob("*.mcap"))


def _failed_calls(events):
    """The planted run with every other call failed (llm_error names their nodes)."""
    out, n = [], 0
    for e in events:
        if isinstance(e, LLMCalled):
            n += 1
            if n % 2:
                e = dataclasses.replace(e, error="HTTP 500", response="")
        out.append(e)
    return out


CASES = {
    "replay with misses and skips": lambda: planted_events(options={"replay_of": "a.mcap"}, abandon=True),
    "abandoned expansion": lambda: planted_events(abandon=True),
    "failed calls": lambda: _failed_calls(planted_events()),
}


def _same_findings(events) -> set[str]:
    state = TreeState()
    for e in events:
        state.apply(e)
    kept = [e for e in events if read_by_detectors(e, state)]
    assert len(kept) < len(events) / 2
    assert detect(state, kept) == detect(state, events)
    return {f.kind for f in detect(state, events)}


@pytest.mark.parametrize("name", sorted(CASES))
def test_the_kept_events_give_the_same_findings_on_planted_runs(name):
    kinds = _same_findings(CASES[name]())
    expected = {"replay with misses and skips": {"cache_miss", "skipped_call", "abandoned"},
                "abandoned expansion": {"abandoned"}, "failed calls": {"llm_error"}}[name]
    assert expected <= kinds  # the events kept are the ones these findings come from


def test_the_kept_events_give_the_same_findings_on_every_sample_run():
    kinds = set()
    for trace in SAMPLES:
        kinds |= _same_findings(TraceReader(trace).events())
    assert len(SAMPLES) >= 10 and {"code_no_change", "ineffective_action"} & kinds


def test_the_logger_keeps_only_those_and_explains_as_explain_does(tmp_path):
    trace = next(t for t in SAMPLES if "code-agent" in t.name)
    events = TraceReader(trace).events()
    import rerun as rr

    rec = rr.RecordingStream("alpha-trace-test")
    rec.save(str(tmp_path / "x.rrd"))
    logger = TraceLogger(rec, lambda digest: None, batch=True)
    for e in events:
        logger.log(e)
    logger.finish()
    assert logger.findings_events == [e for e in events if read_by_detectors(e, logger.state)]
    assert not any(isinstance(e, LLMCalled) for e in logger.findings_events)  # a recording's calls, all live
    assert logger.last == events[-1]
    assert logger.explanation.findings == explain(trace).findings == explain_events(events).findings
