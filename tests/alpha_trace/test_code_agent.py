"""The code agent inside the search: where the planner is offered it, what runs, what a refusal, a
failing program and an exhausted budget leave in the tree and the trace, and φ on its instruction."""

from __future__ import annotations

from dataclasses import dataclass, field

from alpha_trace.actions import normalise, same_function
from alpha_trace.code.programs import program_entry
from alpha_trace.code.step import OFF
from alpha_trace.config import RunOptions, SearchConfig
from alpha_trace.envs.sim import SimEnvironment
from alpha_trace.events import ActionExecuted, CodeExecuted, LLMCalled, NodeExpanded, ObservationCaptured, RunStarted
from alpha_trace.llm.keys import derive_seed
from alpha_trace.llm.scripted import ScriptedModel
from alpha_trace.llm.types import LLMRequest, LLMResponse
from alpha_trace.search.agent import AgentAlpha
from alpha_trace.sink import ListSink
from alpha_trace.tasks import resolve_task
from tests.alpha_trace.toy_env import TOY_TASK, ToyEnvironment

RENAME = resolve_task("sim/files/rename-report")
JOB = "call_code_agent('Rename the report to report-final.txt')"


def _run(task, config: SearchConfig, client, factory=SimEnvironment):
    sink = ListSink()
    agent = AgentAlpha(task=task, config=config, client=client, env_factory=factory, sink=sink,
                       options=RunOptions(workers=1))
    return agent.run(), sink.events, agent


def _plan_texts(events) -> list[str]:
    return [e.messages[1]["content"][0]["text"] for e in events if isinstance(e, LLMCalled) and e.purpose == "plan"]


@dataclass
class Coder:
    """The scripted model, except that the root's plan/ground calls propose ``JOB`` and code calls answer
    from ``programs`` (one per code step; past its end: DONE)."""

    programs: tuple[str, ...]
    inner: ScriptedModel = field(default_factory=ScriptedModel)

    @property
    def model(self) -> str:
        return self.inner.model

    def complete(self, request: LLMRequest) -> LLMResponse:
        if request.purpose == "ground" and request.node == "1":
            return LLMResponse(text=f"```python\n{JOB}\n```", finish_reason="stop")
        if request.purpose == "code":
            if request.chunk_step < len(self.programs):
                return LLMResponse(text=f"```sim-shell\n{self.programs[request.chunk_step]}\n```", finish_reason="stop")
            return LLMResponse(text="DONE: finished.", finish_reason="stop")
        return self.inner.complete(request)


def test_the_planner_is_offered_the_code_agent_only_where_the_environment_has_one() -> None:
    config = SearchConfig(iterations=1, expansion=1)
    _r, files, _a = _run(RENAME, config, ScriptedModel())
    _r, chrome, _a = _run(resolve_task("sim/chrome/bing-default-search"), config, ScriptedModel())
    _r, toy, _a = _run(TOY_TASK, config, ScriptedModel(), ToyEnvironment)
    assert all("call_code_agent('what to do" in t and "small shell over this desktop" in t for t in _plan_texts(files))
    for events in (chrome, toy):
        assert all("No code agent is available for this task" in t and "call_code_agent(" not in t
                   for t in _plan_texts(events))
    started = {name: next(e for e in ev if isinstance(e, RunStarted)) for name, ev in
               (("files", files), ("chrome", chrome), ("toy", toy))}
    assert started["files"].code_surface["name"] == "sim-shell"
    assert started["chrome"].code_surface == started["toy"].code_surface == {}


def test_a_code_agent_node_runs_its_programs_and_they_are_its_prefix() -> None:
    program = "rename ~/Documents/report-draft.txt report-final.txt"
    result, events, agent = _run(RENAME, SearchConfig(iterations=1, expansion=1), Coder((program,)))
    node = agent.tree["1.1"]
    assert node.actions == (JOB,) and node.prefix == (program_entry("sim-shell", program),)
    steps = [e for e in events if isinstance(e, CodeExecuted)]
    assert [(s.node, s.step, s.exit_status, s.stop) for s in steps] == [("1.1", 0, 0, ""), ("1.1", 1, None, "done")]
    assert steps[0].stdout == "renamed ~/Documents/report-draft.txt to report-final.txt"
    observed = [e for e in events if isinstance(e, ObservationCaptured) and e.node == "1.1"]
    assert [tuple(e.prefix) for e in observed] == [node.prefix] and steps[0].obs_after == observed[0].screenshot
    assert "code agent: 1 program(s) in 2 step(s), stopped by done" in node.code
    codes = [e for e in events if isinstance(e, LLMCalled) and e.purpose == "code"]
    assert [c.params["seed"] for c in codes] == [derive_seed(0, "1.1", "code", 0, s) for s in (0, 1)]
    narrated = next(e for e in events if isinstance(e, LLMCalled) and e.purpose == "narrate")
    assert "stopped by done" in narrated.messages[1]["content"][0]["text"]  # the narrator reads the result
    env = SimEnvironment()
    env.reset(RENAME, 0)
    env.restore(node.prefix)
    assert env.evaluate() == 1.0


def test_a_failing_program_keeps_the_node_and_the_search_goes_on() -> None:
    result, events, agent = _run(RENAME, SearchConfig(iterations=3, expansion=1),
                                 Coder(("rm ~/Documents", "cat /etc/passwd", "ls ~/Nowhere")))
    steps = [e for e in events if isinstance(e, CodeExecuted)]
    assert [(s.exit_status, s.stop) for s in steps] == [(2, ""), (2, ""), (1, "errors")]
    assert "1.1" in agent.tree.nodes and agent.tree["1.1"].n >= 1  # judged and backed up like any node
    assert result.iterations == 3 and len(agent.tree) >= 3 and result.error is None


def test_the_step_budget_stops_a_code_agent_that_never_says_done() -> None:
    _result, events, _agent = _run(RENAME, SearchConfig(iterations=1, expansion=1, max_code_steps=2),
                                   Coder(("ls", "ls", "ls", "ls")))
    steps = [e for e in events if isinstance(e, CodeExecuted)]
    assert [(s.step, s.stop) for s in steps] == [(0, ""), (1, "max_code_steps")]


def test_with_code_agent_false_the_call_is_refused_as_an_invalid_action() -> None:
    _result, events, agent = _run(RENAME, SearchConfig(iterations=1, expansion=1, code_agent=False), Coder(("ls",)))
    assert not [e for e in events if isinstance(e, CodeExecuted)]
    assert not [e for e in events if isinstance(e, LLMCalled) and e.purpose == "code"]
    step = next(e for e in events if isinstance(e, ActionExecuted))
    assert (step.action, step.valid, step.info["invalid_action"]) == (JOB, False, OFF)
    assert agent.tree["1.1"].prefix == (JOB,)


def test_on_a_browser_task_the_environment_refuses_the_call() -> None:
    _result, events, _agent = _run(resolve_task("sim/chrome/bing-default-search"),
                                   SearchConfig(iterations=1, expansion=1), Coder(("ls",)))
    step = next(e for e in events if isinstance(e, ActionExecuted))
    assert not step.valid and "call_code_agent is not offered here" in step.info["invalid_action"]


def test_phi_merges_code_agent_calls_by_their_instruction_text() -> None:
    a, b = "call_code_agent('Rename  the report.')", "call_code_agent(\"rename the REPORT\")"
    assert normalise(a) == normalise(b) == "call_code_agent('rename the report')"
    assert same_function(a, b, 10) and not same_function(a, "call_code_agent('move the report')", 10)

    @dataclass
    class Twice(Coder):
        def complete(self, request: LLMRequest) -> LLMResponse:
            if request.purpose == "ground" and request.node == "1":
                return LLMResponse(text=a if request.sample == 0 else b, finish_reason="stop")
            return super().complete(request)

    _r, events, _a = _run(RENAME, SearchConfig(iterations=1, expansion=2), Twice(("ls",)))
    expanded = next(e for e in events if isinstance(e, NodeExpanded))
    assert [(c.child, c.duplicate_of) for c in expanded.candidates] == [("1.1", None), (None, 0)]


def test_explain_reports_failed_programs_a_spent_budget_and_a_run_that_changed_nothing() -> None:
    from viz.explain import explain_events

    _r, failing, _a = _run(RENAME, SearchConfig(iterations=1, expansion=1),
                           Coder(("rm ~/Documents", "cat /etc/passwd", "ls ~/Nowhere")))
    found = {f.kind: f for f in explain_events(failing).findings}
    assert found["code_error"].nodes == ("1.1",) and "3 program(s) of the code agent failed" in found["code_error"].detail
    assert "1.1 step 0 exit 2: rm: unknown command" in found["code_error"].detail
    assert "too many failed programs" in found["code_budget"].detail
    assert found["code_no_change"].nodes == ("1.1",)
    _r, looking, _a = _run(RENAME, SearchConfig(iterations=1, expansion=1, max_code_steps=2), Coder(("ls", "ls", "ls")))
    found = {f.kind: f for f in explain_events(looking).findings}
    assert "code_error" not in found and "max_code_steps reached" in found["code_budget"].detail
    assert "changed nothing at 1.1" in found["code_no_change"].detail
    _r, renaming, _a = _run(RENAME, SearchConfig(iterations=1, expansion=1),
                            Coder(("rename ~/Documents/report-draft.txt report-final.txt",)))
    kinds = {f.kind for f in explain_events(renaming).findings}
    assert not kinds & {"code_error", "code_budget", "code_no_change", "ineffective_action"}


def test_the_node_panel_shows_the_programs_and_their_outputs() -> None:
    from viz.nodepanel import NodePanels, node_indexes
    from viz.state import TreeState

    _r, events, _a = _run(RENAME, SearchConfig(iterations=1, expansion=1), Coder(("find report", "cat /etc/passwd")))
    state, panels = TreeState(), NodePanels()
    for e in events:
        state.apply(e)
        panels.observe(e)
    index = node_indexes(state)
    text = panels.summary(state.nodes["1.1"], index["1.1"], state, index)
    assert f"- action: `{JOB}`" in text
    assert "## Code agent: 2 program(s) in 3 step(s), stopped: it said done" in text
    assert "```sim-shell\nfind report\n```\nexit status **0** — changed nothing" in text
    assert "~/Documents/report-draft.txt" in text and "exit status **2**" in text
    assert "is outside the desktop's file tree" in text
    assert "## Code agent" not in panels.summary(state.nodes["1"], index["1"], state, index)


def test_a_long_or_loud_program_is_cut_and_the_cut_is_recorded() -> None:
    _r, events, _a = _run(RENAME, SearchConfig(iterations=1, expansion=1), Coder(("help\n" * 40, "ls\n" * 150)))
    loud, long = [e for e in events if isinstance(e, CodeExecuted)][:2]
    assert loud.stdout_cut and loud.exit_status == 0 and loud.stdout.endswith("character limit]")
    assert (long.limit, long.exit_status) == ("commands", 1) and "stopped after 100 commands" in long.stderr


def test_miniwob_offers_no_code_surface_and_the_grounder_is_told_of_the_call() -> None:
    from alpha_trace.code.programs import surface_of
    from alpha_trace.envs.miniwob.environment import MiniWoBEnvironment
    from alpha_trace.prompting import render

    assert surface_of(MiniWoBEnvironment.__new__(MiniWoBEnvironment)) is None  # the planner is told there is none
    assert "call_code_agent('job') when the planned step hands a job to the code agent" in render("ground_system")


def test_the_next_code_call_reads_a_loud_output_shortened_and_the_trace_keeps_it_whole() -> None:
    from alpha_trace.code.texts import PROMPT_OUTPUT_CHARS

    _r, events, _a = _run(RENAME, SearchConfig(iterations=1, expansion=1), Coder(("help\n" * 40,)))
    loud = next(e for e in events if isinstance(e, CodeExecuted))
    second = [e for e in events if isinstance(e, LLMCalled) and e.purpose == "code"][1]
    prompt = second.messages[1]["content"][0]["text"]
    assert len(loud.stdout) > PROMPT_OUTPUT_CHARS + 1000
    shown = prompt.split("stdout:\n", 1)[1].split("\n[... ", 1)[0]
    assert shown == loud.stdout[:PROMPT_OUTPUT_CHARS]
    assert f"[... {len(loud.stdout) - PROMPT_OUTPUT_CHARS} more characters not shown]" in prompt
