"""The pytest plugin, run inside pytester: golden traces pass, a divergence fails with it, --alpha-trace-record."""

from __future__ import annotations

import dataclasses

from alpha_trace.events import NodeEvaluated
from replay import diff_traces
from tests.replay.conftest import rewrite

pytest_plugins = ["pytester"]

GOLDEN_TEST = '''
import pytest

@pytest.mark.alpha_trace("golden/run.mcap")
def test_golden(alpha_trace_replay):
    [result] = alpha_trace_replay()
    assert alpha_trace_replay.record or result.identical

def test_by_path(alpha_trace_replay):
    alpha_trace_replay("golden/run.mcap")
'''


def _project(pytester, trace):
    golden = pytester.path / "golden"
    golden.mkdir()
    (golden / "run.mcap").write_bytes(trace.read_bytes())
    pytester.makepyfile(test_golden=GOLDEN_TEST)
    return golden / "run.mcap"


def test_golden_traces_that_replay_identically_pass(pytester, sim_trace):
    _project(pytester, sim_trace)
    result = pytester.runpytest("-p", "no:cacheprovider")
    result.assert_outcomes(passed=2)


def test_a_divergent_trace_fails_with_its_first_divergence_and_no_traceback(pytester, sim_trace, tmp_path):
    def tamper(event):
        if isinstance(event, NodeEvaluated) and event.iteration == 1:
            return dataclasses.replace(event, reasons=tuple("edited" for _ in event.reasons))
        return event

    golden = _project(pytester, rewrite(sim_trace, tmp_path / "t.mcap", tamper))
    result = pytester.runpytest("-p", "no:cacheprovider")
    result.assert_outcomes(failed=2)
    result.stdout.fnmatch_lines(["*alpha-trace: *run.mcap no longer replays identically: seq * NodeEvaluated.reasons*",
                                 "*--alpha-trace-record*"])
    assert "pytest_plugin.py" not in result.stdout.str()  # the failure is the message, not a traceback

    recorded = pytester.runpytest("-p", "no:cacheprovider", "--alpha-trace-record")
    recorded.assert_outcomes(passed=2)
    assert diff_traces(sim_trace, golden).identical  # re-recorded live: the scripted model's run again
    pytester.runpytest("-p", "no:cacheprovider").assert_outcomes(passed=2)


def test_a_call_without_traces_or_marker_fails_with_usage(pytester):
    pytester.makepyfile(test_none="def test_none(alpha_trace_replay):\n    alpha_trace_replay()\n")
    result = pytester.runpytest("-p", "no:cacheprovider")
    result.assert_outcomes(failed=1)
    result.stdout.fnmatch_lines(["*got no trace*pytest.mark.alpha_trace*"])


def test_a_missing_trace_fails_with_the_recorders_message(pytester):
    pytester.makepyfile(test_missing="def test_missing(alpha_trace_replay):\n    alpha_trace_replay('nope.mcap')\n")
    result = pytester.runpytest("-p", "no:cacheprovider")
    result.assert_outcomes(failed=1)
    result.stdout.fnmatch_lines(["*no trace at*nope.mcap*"])


def test_the_options_and_marker_are_registered(pytester):
    help_text = pytester.runpytest("--help").stdout.str()
    assert "--alpha-trace-record" in help_text and "--alpha-trace-llm" in help_text
    markers = pytester.runpytest("--markers").stdout.str()
    assert "@pytest.mark.alpha_trace(*traces)" in markers
