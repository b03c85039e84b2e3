"""Round trip: every event kind and its images written by McapRecorder come back equal from TraceReader."""

from __future__ import annotations

import json

import pytest
from mcap.reader import make_reader

from alpha_trace.events import (EVENT_TYPES, ActionExecuted, Backpropagated, Candidate, CandidateStat, CodeExecuted,
                                IterationFinished, LLMCalled, NodeEvaluated, NodeExpanded, NodeSelected, NodeUpdate,
                                ObservationCaptured, ReflectionMade, RunFinished, RunStarted, SelectionStep, to_dict)
from recorder import (McapRecorder, RecorderClosedError, Redactor, TraceReader, event_schema, ImageDigestError,
                      header_profile)
from recorder.well_known import SCHEMA_VERSION
from tests.recorder.trace_factory import png, sha, synthetic_run

ROOT_PNG, CHILD_PNG = png(1), png(2)
ROOT, CHILD = sha(ROOT_PNG), sha(CHILD_PNG)


def one_of_each() -> list:
    """One event of every kind, by hand, with nested records, None, unicode and edge floats."""
    return [
        RunStarted(seq=0, iteration=0, run_id="r-0001",
                   task={"id": "sim-form-2", "instruction": "Fill the form — café", "environment": "sim",
                         "domain": "sim", "tags": ["form", "login"]},
                   config={"iterations": 5, "expansion": 3, "c": 0.5, "backup": "max", "accept": 0.9},
                   options={"workers": 2, "out": "runs/a.mcap", "view": False}, seed=11,
                   versions={"alpha_trace": "0.1.0", "mcap": "1.6.0"}),
        ObservationCaptured(seq=1, iteration=0, node="1", prefix=(), screenshot=ROOT, size=len(ROOT_PNG), width=48,
                            height=32, a11y_digest=sha(b"a11y"), a11y_text="[1] textbox 'Name' (20, 30)\n[2] button"),
        NodeSelected(seq=2, iteration=1, path=("1",), leaf="1", steps=(SelectionStep(node="1", winner="1.1",
                     candidates=(CandidateStat(node="1.1", q=0.25, n=2, q_max=0.5, uct=1.125, selectable=True),
                                 CandidateStat(node="1.2", q=1.0, n=1, q_max=1.0, uct=None, selectable=False))),)),
        LLMCalled(seq=3, iteration=1, key="k" * 64, purpose="plan", source="live", model="gpt-5-mini", node="1",
                  sample=2, chunk_step=0, attempt=1,
                  messages=({"role": "system", "content": [{"type": "text", "text": "Plan one step."}]},
                            {"role": "user", "content": [{"type": "text", "text": "Écris 'bonjour' ✓"},
                                                         {"type": "image", "sha256": ROOT, "media_type": "image/png"}]}),
                  params={"temperature": 0.7, "max_tokens": 256, "seed": 123456789, "stop": ["\n\n"]},
                  response="click(20, 30)", usage={"prompt_tokens": 812, "completion_tokens": 9}, latency_s=1.25,
                  finish_reason="stop", error=None),
        NodeExpanded(seq=4, iteration=1, node="1", candidates=(
            Candidate(slot=0, action="click(20, 30)", key="click(20,30)", plan="Focus the name box", duplicate_of=None,
                      child="1.1"),
            Candidate(slot=1, action="click(21, 31)", key="click(20,30)", plan="Click name", duplicate_of=0,
                      child=None))),
        ActionExecuted(seq=5, iteration=1, node="1.1", step=0, action="click(20, 30)", valid=True, obs_before=ROOT,
                       obs_after=CHILD, reward=0.0, done=False, info={"focused": "Name", "nested": {"a": [1, 2]}},
                       duration_s=0.031),
        CodeExecuted(seq=6, iteration=1, node="1.1", step=0, program="ls ~/Café\nrename a b", language="sim-shell",
                     stdout="a.txt ✓", stderr="rename: no such file", exit_status=1, duration_s=0.002, stdout_cut=True,
                     stderr_cut=False, limit="commands", changed=None, obs_before=ROOT, obs_after=CHILD, stop="errors",
                     summary=""),
        NodeEvaluated(seq=7, iteration=1, node="1", judge="comparative", children=("1.1",), scores=(-0.5,),
                      reasons=("The box is focused but empty.",), errors=(True,)),
        ReflectionMade(seq=8, iteration=1, node="1.1", case="off_track", text="Typed nothing yet.",
                       alerts=("deep_search", "infeasible")),
        Backpropagated(seq=9, iteration=1, node="1", value=-0.5,
                       updates=(NodeUpdate(node="1", q_before=0.0, n_before=1, q_after=-0.5, n_after=2),)),
        IterationFinished(seq=10, iteration=1, tree_size=2, best_value=-0.5, best_path=("1", "1.1")),
        RunFinished(seq=11, iteration=1, outcome="error", stop_reason="error", score=None, final_path=("1", "1.1"),
                    final_actions=("click(20, 30)",), totals={"calls": 1, "tokens": 821, "wall_s": 3.5},
                    error="LLMError: 503 after 3 retries"),
    ]


def _write(path, events, images):
    with McapRecorder(path, redact=Redactor()) as rec:
        for digest, data in images.items():
            rec.put_image(digest, data)
        for e in events:
            rec.emit(e)
    return path


def test_one_of_each_kind_round_trips(tmp_path):
    events = one_of_each()
    assert {type(e).__name__ for e in events} == set(EVENT_TYPES)
    path = _write(tmp_path / "t.mcap", events, {ROOT: ROOT_PNG, CHILD: CHILD_PNG})
    reader = TraceReader(path)
    assert list(reader.iter_events()) == events
    assert reader.screenshot(ROOT) == ROOT_PNG and reader.screenshot(CHILD) == CHILD_PNG
    assert reader.run_started == events[0] and reader.run_finished == events[-1]
    assert [type(e).__name__ for e in reader.iter_events(["LLMCalled", NodeExpanded])] == ["LLMCalled", "NodeExpanded"]


def _check(schema, value, where="$"):
    """A small JSON Schema validator for the keywords the recorder's schemas use."""
    types = {"string": str, "integer": int, "number": (int, float), "boolean": bool, "null": type(None),
             "array": list, "object": dict}
    if "const" in schema:
        assert value == schema["const"], where
    if "anyOf" in schema:
        errors = 0
        for option in schema["anyOf"]:
            try:
                _check(option, value, where)
            except AssertionError:
                errors += 1
        assert errors < len(schema["anyOf"]), where
    if "type" in schema:
        names = schema["type"] if isinstance(schema["type"], list) else [schema["type"]]
        assert any(isinstance(value, types[n]) and not (n in ("integer", "number") and isinstance(value, bool))
                   for n in names), f"{where}: {value!r} is not {names}"
    if isinstance(value, dict):
        for key in schema.get("required", ()):
            assert key in value, f"{where}: missing {key}"
        for key, sub in schema.get("properties", {}).items():
            if key in value:
                _check(sub, value[key], f"{where}.{key}")
        if isinstance(schema.get("additionalProperties"), dict):
            for key, v in value.items():
                _check(schema["additionalProperties"], v, f"{where}.{key}")
    if isinstance(value, list) and "items" in schema:
        for i, v in enumerate(value):
            _check(schema["items"], v, f"{where}[{i}]")


def test_mcap_library_sees_topics_schemas_metadata(tmp_path):
    events = one_of_each()
    path = _write(tmp_path / "t.mcap", events, {ROOT: ROOT_PNG, CHILD: CHILD_PNG})
    with open(path, "rb") as f:
        reader = make_reader(f, validate_crcs=True)
        assert reader.get_header().profile == header_profile() == f"alpha-trace/{SCHEMA_VERSION}"
        summary = reader.get_summary()
        topics = {c.topic: c for c in summary.channels.values()}
        assert set(topics) == {f"/alpha_trace/{k}" for k in EVENT_TYPES}
        for channel in topics.values():
            schema = summary.schemas[channel.schema_id]
            assert channel.message_encoding == "json" and schema.encoding == "jsonschema"
            assert schema.name == "alpha_trace." + channel.topic.rsplit("/", 1)[1]
            assert json.loads(schema.data)["title"] == schema.name
        decoded = [(c.topic, json.loads(m.data)) for _, c, m in reader.iter_messages()]
        assert [d for _, d in decoded] == [to_dict(e) for e in events]
        for topic, data in decoded:
            _check(event_schema(data["kind"]), data)
        assert [m.sequence for _, _, m in reader.iter_messages()] == [e.seq for e in events]
        (meta,) = [m for m in reader.iter_metadata() if m.name == "run"]
        assert meta.metadata["schema_version"] == SCHEMA_VERSION
        assert json.loads(meta.metadata["task"])["instruction"] == "Fill the form — café"
        assert meta.metadata["seed"] == "11" and json.loads(meta.metadata["config"])["expansion"] == 3
        assert {a.name: a.media_type for a in reader.iter_attachments()} == {ROOT: "image/png", CHILD: "image/png"}
        assert {c.compression for c in summary.chunk_indexes} == {"zstd"}


def test_schemas_reject_a_wrong_message():
    bad = to_dict(one_of_each()[2])
    bad["steps"][0]["candidates"][0]["n"] = "two"
    with pytest.raises(AssertionError):
        _check(event_schema("NodeSelected"), bad)


def test_synthetic_run_round_trips(tmp_path):
    run = synthetic_run()
    reader = TraceReader(run.write(tmp_path / "run.mcap"))
    assert reader.events() == tuple(run.events)
    assert set(reader.screenshots) == set(run.images)
    assert all(reader.screenshot(h) == data for h, data in run.images.items())
    info = reader.info
    assert info.counts["iterations"] == 10 and info.counts["unique_screenshots"] == len(run.images)
    assert info.outcome == "failure" and info.stop_reason == "budget" and info.complete


def test_same_png_referenced_five_times_is_stored_once(tmp_path):
    data = png(5)
    digest = sha(data)
    path = tmp_path / "t.mcap"
    with McapRecorder(path, redact=Redactor()) as rec:
        for i in range(5):
            rec.put_image(digest, data)
            rec.emit(ObservationCaptured(seq=i, iteration=i, node="1", prefix=("wait()",) * i, screenshot=digest,
                                         size=len(data), width=48, height=32, a11y_digest="", a11y_text=""))
        assert rec.images == 1
    with open(path, "rb") as f:
        attachments = list(make_reader(f).iter_attachments())
    assert [a.name for a in attachments] == [digest] and attachments[0].data == data
    info = TraceReader(path).info
    assert info.counts["screenshots"] == 5 and info.counts["unique_screenshots"] == 1
    assert info.bytes["screenshots"] < 2 * len(data)


def test_put_image_checks_the_digest_and_close_is_final(tmp_path):
    rec = McapRecorder(tmp_path / "t.mcap", redact=Redactor())
    with pytest.raises(ImageDigestError, match="hashes to"):
        rec.put_image("0" * 64, png(3))
    rec.close()
    rec.close()  # idempotent
    with pytest.raises(RecorderClosedError):
        rec.emit(one_of_each()[0])
    assert TraceReader(tmp_path / "t.mcap").events() == ()


def test_run_that_raises_still_leaves_a_whole_file(tmp_path):
    events = one_of_each()
    with pytest.raises(RuntimeError):
        with McapRecorder(tmp_path / "t.mcap", redact=Redactor()) as rec:
            rec.emit(events[0])
            raise RuntimeError("search crashed")
    reader = TraceReader(tmp_path / "t.mcap")
    assert reader.complete and reader.events() == (events[0],)


def _llm_call(**changes) -> LLMCalled:
    base = dict(seq=0, iteration=1, key="k" * 64, purpose="plan", source="live", model="m", node="1", sample=0,
                chunk_step=0, attempt=0, params={"temperature": 0.2, "seed": 7},
                messages=({"role": "user", "content": [{"type": "text", "text": "tab\there \"q\" \\ \x01 é 😀"}]},),
                response="click(1, 2)", usage={"prompt_tokens": 3}, latency_s=1e-05, finish_reason="stop",
                error=None)
    return LLMCalled(**{**base, **changes})


@pytest.mark.parametrize("changes", [
    {},  # orjson straight from the dataclass
    {"latency_s": float("nan")},  # non-finite floats: the standard encoder, which keeps them
    {"params": {"temperature": float("inf"), "nested": [1.5, float("-inf")]}},
    {"params": {1: "a non-string key"}},  # orjson refuses: the general path
    {"usage": {"prompt_tokens": 2**70}},  # beyond 64 bits
])
def test_every_llm_call_encoding_path_reads_back_the_same_value(tmp_path, changes):
    call = _llm_call(**changes)
    path = tmp_path / "c.mcap"
    with McapRecorder(path, redact=Redactor()) as rec:
        rec.emit(call)
    (back,) = TraceReader(path).events()
    expected = json.loads(json.dumps(to_dict(call)))  # what the standard library writes and reads
    assert json.dumps(to_dict(back), sort_keys=True) == json.dumps(expected, sort_keys=True)
    assert type(back.latency_s) is float and back.messages == call.messages
