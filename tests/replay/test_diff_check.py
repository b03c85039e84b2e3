"""diff (first divergence and tree summary) and check (regression over files and folders)."""

from __future__ import annotations

import dataclasses
import math
import warnings

import pytest

from alpha_trace.errors import UsageError
from alpha_trace.events import LLMCalled, NodeSelected, RunFinished
from recorder import TraceReader
from replay import check_traces, diff_events, diff_traces, differences, first_divergence, replay_trace, same_value
from tests.replay.conftest import rewrite


def test_a_trace_and_its_replay_are_identical(sim_trace, tmp_path):
    out = tmp_path / "r.mcap"
    replay_trace(sim_trace, output=out)
    result = diff_traces(sim_trace, out)
    assert result.identical and result.first_divergence is None
    assert result.summary.only_a == result.summary.only_b == () and result.summary.changed == ()
    assert result.to_dict()["identical"] is True


def test_an_ablation_differs_at_its_config_and_where_the_search_parts(wide_trace):
    recorded = TraceReader(wide_trace).events()
    ablated = replay_trace(wide_trace, overrides={"c": "0"}, on_miss="skip").events  # pure exploitation
    result = diff_events(recorded, ablated)
    assert not result.identical
    first = result.first_divergence
    assert (first.seq, first.kind, first.path, first.a, first.b) == (0, "RunStarted", "config.c", 0.5, 0.0)
    assert [d.path for d in result.config] == ["c"]
    search = result.search_divergence
    assert search is not None and search.kind != "RunStarted" and search.seq > 0
    summary = result.summary
    assert summary.only_a or summary.only_b or summary.changed
    assert summary.outcome_a == recorded[-1].outcome and summary.outcome_b == ablated[-1].outcome
    data = result.to_dict()
    assert data["first_divergence"]["field"] == "config.c" and data["config"] == {"c": {"a": 0.5, "b": 0.0}}


def test_the_first_divergence_names_seq_iteration_node_kind_field_and_values(sim_trace):
    events = list(TraceReader(sim_trace).events())
    index = max(i for i, e in enumerate(events) if isinstance(e, LLMCalled))
    changed = list(events)
    changed[index] = dataclasses.replace(events[index], response=events[index].response + " (edited)")
    d = first_divergence(events, changed)
    e = events[index]
    assert e.iteration >= 1 and e.node
    assert (d.index, d.seq, d.iteration, d.node, d.kind, d.path) == (index, e.seq, e.iteration, e.node, "LLMCalled",
                                                                      "response")
    assert d.b == d.a + " (edited)" and "response" in d.describe() and "edited" in d.describe()
    shorter = first_divergence(events, events[:-1])
    assert shorter.b_ended and shorter.kind == "RunFinished" and "B ends here" in shorter.describe()


def test_volatile_fields_are_left_out_and_nan_equals_nan(sim_trace):
    events = list(TraceReader(sim_trace).events())
    call = next(i for i, e in enumerate(events) if isinstance(e, LLMCalled))
    other = list(events)
    other[call] = dataclasses.replace(events[call], latency_s=99.0, source="cache")
    assert first_divergence(events, other) is None
    assert same_value({"q": math.nan}, {"q": math.nan}) and not same_value([1], [1, 2])
    assert [d.path for d in differences({"a": [1, {"b": 2}]}, {"a": [1, {"b": 3}]})] == ["a[1].b"]


def test_check_passes_a_folder_of_faithful_traces_and_names_a_divergent_one(sim_trace, tmp_path):
    folder = tmp_path / "golden"
    (folder / "nested").mkdir(parents=True)
    (folder / "a.mcap").write_bytes(sim_trace.read_bytes())
    replay_trace(sim_trace, output=folder / "nested" / "b.mcap")
    results = check_traces([folder])
    assert [r.identical for r in results] == [True, True]

    def tamper(event):
        if isinstance(event, NodeSelected) and event.iteration == 1:
            return dataclasses.replace(event, path=event.path + ("9.9",))
        return event

    rewrite(sim_trace, folder / "nested" / "c.mcap", tamper)
    by_name = {r.path.rsplit("/", 1)[-1]: r for r in check_traces([folder])}
    assert by_name["a.mcap"].identical and by_name["b.mcap"].identical
    bad = by_name["c.mcap"]
    assert not bad.identical and bad.first_divergence.kind == "NodeSelected" and "DIVERGED" in bad.describe()


def test_check_reports_an_unreadable_trace_and_refuses_an_empty_folder(tmp_path):
    (tmp_path / "junk.mcap").write_bytes(b"not a trace")
    [result] = check_traces([tmp_path])
    assert not result.identical and "not an MCAP file" in result.error
    (tmp_path / "empty").mkdir()
    with pytest.raises(UsageError, match="no traces"):
        check_traces([tmp_path / "empty"])
    [missing] = check_traces([tmp_path / "nope.mcap"])
    assert not missing.identical and "no trace at" in missing.error


def test_check_fails_a_truncated_golden_trace_instead_of_warning(sim_trace, tmp_path):
    data = sim_trace.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) * 2 // 3])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        [result] = check_traces([cut])
    assert not result.identical and result.error


def test_a_run_that_finished_differently_is_reported_in_the_summary(sim_trace):
    events = list(TraceReader(sim_trace).events())
    other = events[:-1] + [dataclasses.replace(events[-1], outcome="success", score=1.0)]
    result = diff_events(events, other)
    assert isinstance(events[-1], RunFinished)
    assert result.first_divergence.kind == "RunFinished" and result.summary.outcome_b == "success"


def test_diff_of_a_trace_and_its_verify_replay_reports_no_divergence(sim_trace, tmp_path):
    out = tmp_path / "verified.mcap"
    replayed = replay_trace(sim_trace, verify=True, output=out)
    assert replayed.identical
    result = diff_traces(sim_trace, out)
    assert result.identical and result.describe()[0].startswith("identical")


def test_diff_takes_c_changed_by_1e_12_as_no_divergence_where_an_exact_comparison_sees_one(wide_trace):
    recorded = TraceReader(wide_trace).events()
    nudged = replay_trace(wide_trace, overrides={"c": str(0.5 + 1e-12)}).events  # every call from the cache
    assert nudged[0].config["c"] != recorded[0].config["c"]
    exact = first_divergence(recorded, nudged)
    assert exact is not None and exact.path == "config.c"
    # the UCT values move too, below the tolerance
    assert first_divergence(recorded, nudged, ignore_config=True) is not None
    result = diff_events(recorded, nudged)
    assert result.identical and result.config == () and result.summary.changed == ()


def test_float_noise_in_a_backup_is_no_divergence_but_a_real_change_is(sim_trace):
    events = list(TraceReader(sim_trace).events())
    index = next(i for i, e in enumerate(events) if type(e).__name__ == "Backpropagated" and e.updates)
    backup = events[index]

    def nudged(factor: float):
        first = dataclasses.replace(backup.updates[0], q_after=backup.updates[0].q_after * factor + 1e-17)
        return events[:index] + [dataclasses.replace(backup, updates=(first, *backup.updates[1:]))] + events[index + 1:]

    assert first_divergence(events, nudged(1 + 1e-15)) is not None  # exactly, it differs
    assert diff_events(events, nudged(1 + 1e-15)).identical  # the 0.388 / 0.3879999999999999 case
    found = diff_events(events, nudged(1 + 1e-6)).first_divergence
    assert found is not None and found.kind == "Backpropagated" and found.path == "updates[0].q_after"
    # told to 12 digits where those differ; whole where only the last bits do (as --verify sees them)
    assert found.describe().endswith(f"A {found.a:.12g} != B {found.b:.12g}")
    exact = first_divergence(events, nudged(1 + 1e-15))
    assert exact.describe().endswith(f"A {exact.a!r} != B {exact.b!r}")


def test_differing_values_are_shown_short():
    from replay.fields import short_pair

    assert short_pair(-0.08999999999999997, 1.4100000000000001) == ("-0.09", "1.41")
    assert short_pair(0.388, 0.3879999999999999) == ("0.388", "0.3879999999999999")
    assert short_pair(1, 1.5) == ("1", "1.5") and short_pair(True, 0.5) == ("True", "0.5")
    assert short_pair("x" * 80, "y")[0] == "'" + "x" * 58 + "…"


def test_the_summary_prints_no_empty_only_in_lines(sim_trace):
    events = list(TraceReader(sim_trace).events())
    other = events[:-1] + [dataclasses.replace(events[-1], outcome="success", score=1.0)]
    lines = diff_events(events, other).describe()
    assert not any("only in" in line for line in lines)
    assert any(line.startswith("shared nodes:") and line.endswith("changed Q, N or actions: 0") for line in lines)
    summary = diff_events(events, events[:2]).summary
    assert summary.only_a and any(line.startswith("nodes only in A:") for line in summary.describe())
    assert not any(line.startswith("nodes only in B:") for line in summary.describe())
