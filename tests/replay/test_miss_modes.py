"""Miss modes: error names the purpose, key and differing field; skip abandons and counts; live records live."""

from __future__ import annotations

import pytest

from alpha_trace.errors import AlphaTraceError, UsageError
from alpha_trace.events import LLMCalled, NodeExpanded, RunFinished
from alpha_trace.llm.keys import call_key
from alpha_trace.llm.scripted import ScriptedModel
from alpha_trace.llm.types import LLMRequest, LLMResponse, message
from replay import CacheMiss, CallCache, MissingOptionError, OnMiss, RecordedCall, ReplayClient, replay_trace


def _request(text: str, sample: int = 0) -> LLMRequest:
    return LLMRequest(model="m", messages=(message("system", "You plan."), message("user", text)),
                      params={"temperature": 1.0, "seed": 7}, purpose="plan", sample=sample, node="1.2")


def _cache(*requests: LLMRequest) -> CallCache:
    return CallCache(RecordedCall.of(LLMCalled(
        seq=i, iteration=1, key=call_key(r), purpose=r.purpose, node=r.node, sample=r.sample, chunk_step=0, attempt=0,
        model=r.model, messages=r.messages, params=dict(r.params), response=f"answer {i}",
        usage={"prompt_tokens": 3}, latency_s=0.0, finish_reason="stop", error=None, source="live"), "t.mcap")
        for i, r in enumerate(requests))


def test_a_hit_is_served_from_cache_with_the_recorded_answer():
    req = _request("Open the settings page")
    client = ReplayClient(_cache(req))
    resp = client.complete(req)
    assert (resp.text, resp.source, dict(resp.usage)) == ("answer 0", "cache", {"prompt_tokens": 3})
    assert client.model == "m" and client.coverage.report().cached == 1


def test_error_mode_names_purpose_node_key_and_the_differing_field():
    recorded = _request("Open the settings page and choose Bing")
    asked = _request("Open the settings page and choose Yahoo")
    client = ReplayClient(_cache(recorded))
    with pytest.raises(CacheMiss) as info:
        client.complete(asked)
    miss = info.value
    text = str(miss)
    assert isinstance(miss, AlphaTraceError) and isinstance(miss, KeyError) and miss.exit_code == 1
    assert miss.purpose == "plan" and miss.node == "1.2" and miss.key == call_key(asked)
    assert "plan call for node 1.2 sample 0" in text and call_key(asked)[:16] in text
    assert "messages[1].content[0].text" in text and "choose Bing'" in text and "choose Yahoo'" in text
    assert miss.nearest[0].fields[0].path == "messages[1].content[0].text"
    assert "\n" not in text
    assert client.coverage.errors == [miss]


def test_error_mode_says_when_every_recording_of_a_key_was_played():
    req = _request("again")
    client = ReplayClient(_cache(req))
    client.complete(req)
    with pytest.raises(CacheMiss, match="already played"):
        client.complete(req)


def test_skip_mode_answers_skipped_and_counts_it():
    client = ReplayClient(_cache(), on_miss="skip")
    resp = client.complete(_request("x", sample=2))
    assert (resp.text, resp.source) == ("", "skipped")
    report = client.coverage.report()
    assert (report.cached, report.skipped) == (0, 1) and report.missed[0].sample == 2


def test_live_mode_asks_the_live_model_and_marks_it_live():
    class Live:
        model = "m"

        def complete(self, request: LLMRequest) -> LLMResponse:
            return LLMResponse(text="fresh", source="cache")  # whatever it says, the answer is live

    client = ReplayClient(_cache(), on_miss=OnMiss.LIVE, live=Live())
    resp = client.complete(_request("x"))
    assert (resp.text, resp.source) == ("fresh", "live") and client.coverage.report().live == 1


def test_live_mode_without_a_live_model_is_a_usage_error():
    with pytest.raises(MissingOptionError, match="--llm") as info:
        ReplayClient(_cache(), on_miss="live")
    assert isinstance(info.value, UsageError) and info.value.exit_code == 2


def test_on_miss_parser_names_the_valid_values():
    with pytest.raises(UsageError, match="error, live, skip"):
        OnMiss.parse("ignore")
    assert OnMiss.parse("SKIP") is OnMiss.SKIP and OnMiss("live") == "live"


def test_skip_mode_in_a_search_abandons_each_expansion_that_misses(sim_trace):
    # K=4 asks for a fourth sample the recording never drew: the root's plan call for slot 3 misses; the
    # root is then expanded again and, each recording playing once, its repeated calls miss too
    result = replay_trace(sim_trace, overrides={"expansion": 4}, on_miss="skip")
    abandoned = [e for e in result.events if isinstance(e, NodeExpanded) and e.abandoned]
    skipped = [e for e in result.events if isinstance(e, LLMCalled) and e.source == "skipped"]
    assert abandoned and skipped and all(e.purpose == "plan" and e.node == "1" for e in skipped)
    assert (skipped[0].sample, skipped[0].iteration) == (3, 1)
    cached = [e for e in result.events if isinstance(e, LLMCalled) and e.source == "cache"]
    assert {e.sample for e in cached} == {0, 1, 2}
    assert result.coverage.skipped == len(skipped) and result.result.abandoned == len(abandoned)
    assert all("plan call skipped" in e.reason for e in abandoned)
    finished = result.events[-1]
    assert isinstance(finished, RunFinished) and finished.totals["abandoned"] == len(abandoned)


def test_live_mode_in_a_search_records_live_answers(sim_trace, tmp_path):
    out = tmp_path / "live.mcap"
    result = replay_trace(sim_trace, overrides={"expansion": 4}, on_miss="live", llm=ScriptedModel(), env="live",
                          output=out)
    live = [e for e in result.events if isinstance(e, LLMCalled) and e.source == "live"]
    assert live and result.coverage.live == len(live) and result.coverage.cached > 0
    assert any(e.sample == 3 for e in live)
    again = replay_trace(out, verify=True)  # the new trace is itself replayable, with no miss
    assert again.identical and again.coverage.cached == result.coverage.total


def test_error_mode_in_a_search_raises_the_miss_after_the_run(sim_trace):
    with pytest.raises(CacheMiss) as info:
        replay_trace(sim_trace, overrides={"expansion": 4})
    assert info.value.purpose == "plan" and info.value.sample == 3


def test_further_cassettes_answer_what_the_trace_itself_never_asked(sim_trace, tmp_path):
    filled = tmp_path / "k4.mcap"
    replay_trace(sim_trace, overrides={"expansion": 4}, on_miss="live", llm=ScriptedModel(), env="live", output=filled)
    with pytest.raises(CacheMiss):
        replay_trace(sim_trace, overrides={"expansion": 4}, env="live")
    again = replay_trace(sim_trace, overrides={"expansion": 4}, env="live", cassettes=[filled])
    assert again.coverage.live == again.coverage.skipped == 0 and again.coverage.cached == again.coverage.total


def test_a_replay_that_ended_in_a_miss_checks_identical_though_its_cache_is_another_trace(wide_trace, tmp_path):
    """The miss's summary is the event's error; what the cache held near it (which differs when the trace
    replayed is the ablation itself, not the recording it came from) is its volatile detail."""
    from replay import check_trace
    from recorder import TraceReader

    ablation = tmp_path / "renamed-ablation.mcap"
    with pytest.raises(CacheMiss) as info:
        replay_trace(wide_trace, overrides={"c": "3.0"}, on_miss="error", output=ablation)
    finished = TraceReader(ablation).run_finished
    assert finished.outcome == "error" and finished.stop_reason == "error"
    assert finished.error == f"CacheMiss: {info.value.summary}"
    assert wide_trace.name not in finished.error and "nearest recorded" not in finished.error
    assert finished.error_detail == f"CacheMiss: {info.value}"
    assert f"({wide_trace.name} seq " in finished.error_detail  # the recording it was looked up in
    from recorder.commands import format_info, info_dict

    info = info_dict(ablation)  # `alpha-trace info`: what ended the run, told whole
    assert (info["error"], info["error_detail"]) == (finished.error, finished.error_detail)
    assert f"\nerror    {finished.error_detail}\n" in format_info(info)
    assert info_dict(wide_trace)["error"] is None and "\nerror " not in format_info(info_dict(wide_trace))

    result = check_trace(ablation)  # its own calls are now the cache: the detail names another file
    assert result.identical, result.describe()
    replayed = replay_trace(ablation, verify=True)
    assert replayed.identical and replayed.result.outcome == "error"
    again = replayed.events[-1]
    assert isinstance(again, RunFinished) and again.error == finished.error
    assert f"(renamed-ablation.mcap seq " in again.error_detail and again.error_detail != finished.error_detail


def test_a_miss_summary_leaves_out_what_was_searched():
    from replay import EnvironmentMiss

    miss = EnvironmentMiss(prefix=("click(1, 2)", "press('enter')"), digest="ab" * 32, trace="/x/rec.mcap", known=7)
    assert "rec.mcap" in str(miss) and "7 prefixes" in str(miss)
    assert miss.summary == ("environment miss: no observation after 2 actions [click(1, 2) ; press('enter')] "
                            "(prefix abababababababab)")
    req = _request("asked")
    with pytest.raises(CacheMiss) as info:
        ReplayClient(_cache(_request("recorded"))).complete(req)
    assert info.value.summary == f"cache miss: plan call for node 1.2 sample 0, key {call_key(req)[:16]}"
    assert str(info.value).startswith(info.value.summary + "; nearest recorded")
    assert AlphaTraceError("plain").summary == "plain"
