"""replay_trace: verification, shrinking iterations, ablations that reuse the cache, prompt changes, workers."""

from __future__ import annotations

import pytest

from alpha_trace import prompting
from alpha_trace.events import LLMCalled, NodeExpanded, RunFinished, RunStarted, comparable
from recorder import TraceReader
from replay import CacheMiss, ReplayOptionError, default_output, first_divergence, replay_trace
from tests.replay.conftest import BushyModel


def _expanded(events) -> set[str]:
    return {e.node for e in events if isinstance(e, NodeExpanded) and not e.abandoned}


def test_replay_with_the_recorded_config_is_identical_event_for_event(sim_trace, tmp_path):
    out = tmp_path / "again.mcap"
    result = replay_trace(sim_trace, verify=True, output=out)
    recorded = TraceReader(sim_trace).events()
    assert result.identical is True and result.first_divergence is None
    assert [comparable(e) for e in result.events] == [comparable(e) for e in recorded]
    calls = sum(isinstance(e, LLMCalled) for e in recorded)
    assert (result.coverage.cached, result.coverage.live, result.coverage.skipped) == (calls, 0, 0)
    assert result.coverage.unused == 0 and result.outcome == TraceReader(sim_trace).run_finished.outcome
    # the written trace is the same run, and itself replayable
    assert first_divergence(recorded, TraceReader(out).events()) is None
    assert replay_trace(out, verify=True).identical


def test_verification_reports_the_first_divergence_of_a_tampered_recording(sim_trace, tmp_path):
    import dataclasses

    from alpha_trace.events import NodeEvaluated
    from tests.replay.conftest import rewrite

    seen = []

    def change(event):
        if isinstance(event, NodeEvaluated) and not seen:
            seen.append(event.seq)
            return dataclasses.replace(event, scores=tuple(s - 0.5 for s in event.scores))
        return event

    tampered = rewrite(sim_trace, tmp_path / "tampered.mcap", change)
    result = replay_trace(tampered, verify=True)
    assert result.identical is False
    d = result.first_divergence
    assert (d.seq, d.kind, d.path) == (seen[0], "NodeEvaluated", "scores[0]")
    assert d.a == pytest.approx(d.b - 0.5)


def test_shrinking_iterations_is_served_wholly_from_cache(wide_trace):
    recorded = TraceReader(wide_trace)
    ran = recorded.run_finished.totals["iterations"]
    assert ran >= 2, "the recording should run at least two iterations"
    result = replay_trace(wide_trace, overrides={"iterations": ran - 1})
    assert result.coverage.live == result.coverage.skipped == 0
    assert result.coverage.cached == result.coverage.total > 0 and result.coverage.fraction_cached == 1.0
    assert result.result.iterations == ran - 1


def _shared_calls_all_cached(recorded, result) -> set[str]:
    shared = _expanded(recorded) & _expanded(result.events)
    assert shared, "the two trees share no expanded node"
    calls = [e for e in result.events if isinstance(e, LLMCalled) and e.node in shared]
    not_cached = [(e.purpose, e.node, e.sample, e.source) for e in calls if e.source != "cache"]
    assert calls and not not_cached
    return shared


@pytest.mark.parametrize("key,values", [("c", ("0", "2", "5")), ("backup", ("mean",))])
def test_ablations_hit_the_cache_for_every_node_both_trees_expanded(wide_trace, key, values):
    recorded = TraceReader(wide_trace).events()
    moved = False
    for value in values:
        result = replay_trace(wide_trace, overrides={key: value}, on_miss="live", llm=BushyModel(), env="live")
        assert result.events[0].config[key] == type(recorded[0].config[key])(value)
        _shared_calls_all_cached(recorded, result)
        # coverage says exactly what missed: every live call, for nodes only the ablation expanded
        live = [e for e in result.events if isinstance(e, LLMCalled) and e.source == "live"]
        assert len(live) == result.coverage.live == len(result.coverage.missed)
        assert {m.node for m in result.coverage.missed} <= _expanded(result.events) - _expanded(recorded)
        moved |= _expanded(result.events) != _expanded(recorded) or first_divergence(recorded, result.events,
                                                                                      ignore_config=True) is not None
    assert moved, f"no {key} ablation changed the search: the test would prove nothing"


def test_a_changed_prompt_template_misses_naming_the_differing_field(sim_trace, monkeypatch):
    original = prompting.template

    def changed(name: str) -> str:
        text = original(name)
        return text + "\nAnswer in one short line." if name == "plan_system" else text

    monkeypatch.setattr(prompting, "template", changed)
    with pytest.raises(CacheMiss) as info:
        replay_trace(sim_trace)
    miss = info.value
    assert miss.purpose == "plan" and miss.node == "1"
    assert miss.nearest and miss.nearest[0].fields[0].path == "messages[0].content[0].text"
    assert "messages[0].content[0].text" in str(miss) and "Answer in one" in str(miss)
    verified = replay_trace(sim_trace, verify=True)  # verification reports it instead of raising
    assert verified.identical is False and "messages[0].content[0].text" in verified.miss


def test_replays_with_1_and_4_workers_give_identical_events(wide_trace):
    one = replay_trace(wide_trace, verify=True, workers=1)
    four = replay_trace(wide_trace, verify=True, workers=4)
    assert one.identical and four.identical
    assert first_divergence(one.events, four.events) is None
    assert four.events[0].options["workers"] == 4  # a run option, left out of every comparison


def test_verify_refuses_overrides(sim_trace):
    with pytest.raises(ReplayOptionError, match="--verify") as info:
        replay_trace(sim_trace, verify=True, overrides={"c": "1"})
    assert info.value.exit_code == 2


def test_the_default_output_sits_beside_the_input(tmp_path):
    assert default_output(tmp_path / "run.mcap") == tmp_path / "run.replay.mcap"


def test_a_different_seed_misses_on_the_seed_field(sim_trace):
    with pytest.raises(CacheMiss) as info:
        replay_trace(sim_trace, overrides={"seed": 99})
    assert "params.seed" in [d.path for d in info.value.nearest[0].fields]


def test_replay_records_its_provenance_in_the_run_options(sim_trace):
    result = replay_trace(sim_trace)
    started = result.events[0]
    assert isinstance(started, RunStarted) and started.options["replay_of"] == str(sim_trace)
    assert isinstance(result.events[-1], RunFinished) and result.events[-1].totals["by_source"] == {
        "cache": result.coverage.cached}
