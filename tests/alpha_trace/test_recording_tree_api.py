"""Recording's event-level calls, as a tree search of one's own uses them (the built-in search does too):
parallel branches recorded in slot order whatever order their threads finish in, duplicates, joint
judging, backups, reflections, abandoned expansions, iterations and the totals; a new event kind
through ``emit``; a trace file that the readers take as any other; the bad input."""

from __future__ import annotations

import io
import threading
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import pytest
from PIL import Image

from alpha_trace.config import RunOptions, SearchConfig
from alpha_trace.env import Observation
from alpha_trace.events import (ActionExecuted, Candidate, Event, LLMCalled, NodeExpanded, NodeUpdate, RunFinished,
                                RunStarted, SelectionStep, comparable, kind_of)
from alpha_trace.llm.types import LLMRequest, LLMResponse
from alpha_trace.recording import Recording, RecordingFinishedError, UnknownNodeError, own_agent_run
from alpha_trace.reducer import reduce_tree
from alpha_trace.sink import ListSink, TeeSink
from tests.alpha_trace.toy_env import TOY_TASK, ToyEnvironment


def _screen(n: int) -> Observation:
    buf = io.BytesIO()
    Image.new("RGB", (8, 6), (40 * n, 0, 0)).save(buf, format="PNG")
    return Observation(screenshot=buf.getvalue(), a11y_tree=f"screen {n}", instruction="", width=8, height=6)


def _call(out, node: str, sample: int, text: str) -> None:
    request = LLMRequest(model="m", messages=({"role": "user", "content": f"propose at {node}"},), params={},
                         purpose="propose", node=node, sample=sample)
    out.called(request, LLMResponse(text=text, usage={"prompt_tokens": 10, "completion_tokens": 2}))


def _in_reverse(n: int, work) -> None:
    """Run ``work(i)`` for each slot on its own thread, slot n-1 finishing first and slot 0 last."""
    done = [threading.Event() for _ in range(n)]

    def one(i: int) -> None:
        if i + 1 < n:
            assert done[i + 1].wait(10)
        work(i)
        done[i].set()

    with ThreadPoolExecutor(n) as pool:
        list(pool.map(one, range(n)))


def _own_tree_search(sink) -> Recording:
    """Two iterations of a small tree search: three proposals at the root (one a duplicate), executed and
    judged jointly, backed up; then a reflection at 1.2 and an expansion of it that is abandoned."""
    rec = Recording(sink, task="own/tree", config={"k": 3}, options={"workers": 3})
    root = rec.observed("1", (), _screen(0))
    actions = ["click(1, 1)", "click(2, 2)", "click(1, 1)"]

    rec.begin_iteration()
    rec.selected(("1",), (SelectionStep(node="1", candidates=(), winner=None),), "1")
    with rec.slots(3) as slots:
        _in_reverse(3, lambda i: _call(slots[i], "1", i, actions[i]))
    rec.expanded("1", [Candidate(slot=0, action=actions[0], key="a", plan="", duplicate_of=None, child="1.1"),
                       Candidate(slot=1, action=actions[1], key="b", plan="", duplicate_of=None, child="1.2"),
                       Candidate(slot=2, action=actions[2], key="a", plan="", duplicate_of=0, child=None)])
    with rec.slots(2) as slots:
        def execute(i: int) -> None:
            after = slots[i].observed(f"1.{i + 1}", (actions[i],), _screen(i + 1))
            slots[i].executed(f"1.{i + 1}", 0, actions[i], obs_before=root, obs_after=after)
        _in_reverse(2, execute)
    rec.evaluated("1", "joint", ("1.1", "1.2"), (0.2, 0.7), ("meh", "closer"))
    rec.backed_up("1", 0.7, (NodeUpdate(node="1", q_before=0.0, n_before=0, q_after=0.7, n_after=1),))
    rec.end_iteration(best_value=0.7, best_path=rec.path("1.2"))

    rec.begin_iteration()
    rec.selected(("1", "1.2"), (), "1.2")
    rec.reflected("1.2", "on_track", "keep going")
    rec.expanded("1.2", [Candidate(slot=0, action="done()", key="d", plan="", duplicate_of=None, child="1.2.1")])
    rec.abandoned("1.2", "judge call failed")
    rec.end_iteration(best_value=0.7, best_path=rec.path("1.2"))
    rec.run_finished("failure", stop_reason="budget", score=0.0, final_path=rec.path("1.2"),
                     final_actions=(actions[1],))
    return rec


def test_a_tree_search_of_ones_own_is_recorded_event_by_event_with_branches_in_slot_order():
    sink = ListSink()
    rec = _own_tree_search(sink)
    events = sink.events

    assert [e.seq for e in events] == list(range(len(events)))
    calls = [e for e in events if isinstance(e, LLMCalled)]
    assert [(c.sample, c.response, c.iteration) for c in calls] == [
        (0, "click(1, 1)", 1), (1, "click(2, 2)", 1), (2, "click(1, 1)", 1)]  # slot order, not finishing order
    assert [(e.node, e.obs_after == sink.events[events.index(e) - 1].screenshot)
            for e in events if isinstance(e, ActionExecuted)] == [("1.1", True), ("1.2", True)]
    assert len(sink.images) == 3  # each screenshot once
    tree = reduce_tree(events)
    assert sorted(tree.nodes) == ["1", "1.1", "1.2", "1.2.1"]
    assert (tree.nodes["1.1"].value, tree.nodes["1.2"].value, tree.nodes["1"].q) == (0.2, 0.7, 0.7)
    assert tree.nodes["1.2"].abandoned and tree.nodes["1.2.1"].discarded
    assert tree.best_path == tree.final_path == ("1", "1.2")

    started, finished = events[0], events[-1]
    assert isinstance(started, RunStarted) and own_agent_run(started)
    assert started.options == {"workers": 3, "recorded_with": "record"}
    assert isinstance(finished, RunFinished)
    assert {k: finished.totals[k] for k in ("llm_calls", "prompt_tokens", "completion_tokens", "nodes", "iterations",
                                            "abandoned")} == {"llm_calls": 3, "prompt_tokens": 30,
                                                              "completion_tokens": 6, "nodes": 3, "iterations": 2,
                                                              "abandoned": 1}
    assert rec.nodes == ("1", "1.1", "1.2")  # the abandoned expansion's child is gone
    assert sink.flushes == 3  # each iteration's end and the run's


def test_the_same_tree_search_recorded_again_gives_the_same_events_whatever_the_threads_do():
    first, second = ListSink(), ListSink()
    _own_tree_search(first)
    _own_tree_search(second)
    drop = {"run_id"}
    assert [{k: v for k, v in comparable(e).items() if k not in drop} for e in first.events] == \
           [{k: v for k, v in comparable(e).items() if k not in drop} for e in second.events]


def test_an_ordinary_exception_in_a_slots_block_keeps_the_branches_and_ctrl_c_drops_them():
    sink = ListSink()
    rec = Recording(sink, task="own/raise")
    with pytest.raises(ValueError), rec.slots(2) as slots:
        _call(slots[0], "1", 0, "a")
        raise ValueError("the agent's own bug")
    with pytest.raises(KeyboardInterrupt), rec.slots(2) as slots:
        _call(slots[1], "1", 1, "b")
        raise KeyboardInterrupt
    assert [e.response for e in sink.of(LLMCalled)] == ["a"]
    assert rec.totals.calls == 2  # a call is counted when it is made, recorded or not


@dataclass(frozen=True, slots=True, kw_only=True)
class CodeRan(Event):
    """An event kind the recording does not know: what a code-running agent might add."""

    node: str
    code: str
    exit_code: int


def test_a_new_event_kind_goes_through_emit_in_the_run_and_in_a_slot():
    sink = ListSink()
    rec = Recording(sink, task="own/code")
    rec.begin_iteration()
    with rec.slots(2) as slots:
        slots[1].emit(CodeRan, node="1", code="print(2)", exit_code=0)
        slots[0].emit(CodeRan, node="1", code="print(1)", exit_code=1)
    ran = rec.emit(CodeRan, node="1", code="exit()", exit_code=0)
    assert [(kind_of(e), e.seq, e.iteration, getattr(e, "code", None)) for e in sink.events] == [
        ("RunStarted", 0, 0, None), ("CodeRan", 1, 1, "print(1)"), ("CodeRan", 2, 1, "print(2)"),
        ("CodeRan", 3, 1, "exit()")]
    assert ran is sink.events[-1]


def test_bad_input_fails_at_once_with_one_line():
    rec = Recording(ListSink(), task="own/bad")
    with pytest.raises(UnknownNodeError, match=r"unknown node '1\.7': the recording has made 1 so far"):
        rec.expanded("1.7", [])
    with pytest.raises(UnknownNodeError):
        rec.abandoned("2", "no such node")
    rec.run_finished("unknown", stop_reason="done", score=None, final_path=("1",), final_actions=())
    with pytest.raises(RecordingFinishedError, match="NodeExpanded after finish"):
        rec.expanded("1", [])
    with pytest.raises(RecordingFinishedError):
        rec.end_iteration(best_value=0.0, best_path=("1",))


def test_the_builtin_search_start_keeps_its_own_options_and_replay_takes_it_for_the_search():
    sink = ListSink()
    Recording.builtin_search(sink, run_id="r", task={"id": "t"}, config={}, options={"workers": 2}, seed=4,
                             versions={"python": "3"})
    [started] = sink.events
    assert started.options == {"workers": 2} and not own_agent_run(started)
    assert started.versions["python"] == "3" and "alpha_trace" in started.versions and started.seed == 4


def test_a_tree_search_recorded_to_a_file_reads_back_as_recorded(tmp_path):
    from recorder import McapRecorder, TraceReader

    path, kept = tmp_path / "tree.mcap", ListSink()
    with McapRecorder(path) as sink:
        _own_tree_search(TeeSink(sink, kept))
    reader = TraceReader(path)
    assert [comparable(e) for e in reader.events()] == [comparable(e) for e in kept.events]
    nodes = reader.nodes().set_index("id")
    assert list(nodes.index) == ["1", "1.1", "1.2", "1.2.1"] and nodes.loc["1.1", "value"] == 0.2
    assert list(nodes["on_final_path"]) == [True, False, True, False]


def test_the_builtin_searchs_calls_are_counted_in_the_recordings_totals():
    from alpha_trace.llm.scripted import ScriptedModel
    from alpha_trace.search.agent import AgentAlpha

    sink = ListSink()
    result = AgentAlpha(task=TOY_TASK, config=SearchConfig(iterations=2, expansion=2), client=ScriptedModel(),
                        env_factory=ToyEnvironment, sink=sink, options=RunOptions(workers=2)).run()
    [finished] = sink.of(RunFinished)
    assert result.llm_calls == finished.totals["llm_calls"] == len(sink.of(LLMCalled))
    assert result.wall_s == finished.totals["wall_s"]
    assert [e.node for e in sink.of(NodeExpanded)][:1] == ["1"]
