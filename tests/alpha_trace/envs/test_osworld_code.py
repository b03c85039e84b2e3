"""The code agent on OSWorld: programs run through DesktopEnv's controller against the fake VM's HTTP API
(tests/.../osworld_fake.py), and a recorded search with a code-agent node replays without the VM."""

from __future__ import annotations

import importlib.util
from dataclasses import dataclass
from pathlib import Path

import pytest

from alpha_trace.code.programs import MAX_OUTPUT_CHARS, program_entry
from alpha_trace.config import SearchConfig
from alpha_trace.envs.osworld import INSTALL, osworld_task
from alpha_trace.events import CodeExecuted, LLMCalled
from alpha_trace.llm.scripted import ScriptedModel
from alpha_trace.llm.types import LLMRequest, LLMResponse
from alpha_trace.runner import run_search
from tests.alpha_trace.envs.osworld_fake import SETTINGS, TASK_CONFIG
from tests.alpha_trace.envs.test_osworld import TASK, Fake, fake  # noqa: F401 (the fixture)

pytestmark = pytest.mark.skipif(importlib.util.find_spec("desktop_env") is None,
                                reason=f"desktop_env is not installed: {INSTALL}")

TURN_ON = f"echo spellcheck=on > {SETTINGS}"


def test_bash_and_python_programs_run_on_the_vm_and_their_changes_reach_screen_and_evaluator(fake: Fake) -> None:
    env = fake.env()
    env.reset(TASK.spec)
    assert env.code_surface is not None and env.code_surface.languages == ("bash", "python")
    read = env.run_code(f"cat {SETTINGS}", "bash")
    assert (read.stdout.strip(), read.exit_status) == ("spellcheck=off", 0)
    changed = env.run_code(TURN_ON, "bash")
    assert changed.exit_status == 0 and "Spell check: on" in changed.observation.a11y_tree
    assert env.prefix == (program_entry("bash", f"cat {SETTINGS}"), program_entry("bash", TURN_ON))
    assert env.evaluate() == 1.0
    printed = env.run_code("print(6 * 7)", "python")
    assert (printed.stdout, printed.exit_status) == ("42", 0)
    failed = env.run_code("print(undefined_name)", "python")
    assert failed.exit_status == 1 and "NameError" in failed.stderr
    assert ("POST", "/run_python", {"code": "print(6 * 7)"}) in fake.vm.requests


def test_restoring_a_prefix_runs_its_programs_again(fake: Fake) -> None:
    env = fake.env()
    env.reset(TASK.spec)
    env.run_code(TURN_ON, "bash")
    env.reset(TASK.spec)
    assert "Spell check: off" in env.restore(()).a11y_tree
    obs = env.restore((program_entry("bash", TURN_ON),))
    assert "Spell check: on" in obs.a11y_tree
    assert fake.executed().count("bash: " + TURN_ON) == 2


def test_a_looping_program_is_cut_by_the_timeout_and_megabytes_of_output_at_the_limit(fake: Fake) -> None:
    env = fake.env()
    env.reset(TASK.spec)
    looped = env.run_code("while true; do :; done", "bash")
    assert (looped.exit_status, looped.limit) == (-1, "time") and "timed out after 30 seconds" in looped.stderr
    loud = env.run_code("seq 1000000", "bash")  # about 6.9 MB
    assert loud.exit_status == 0 and loud.stdout_cut
    assert len(loud.stdout) < MAX_OUTPUT_CHARS + 200 and loud.stdout.endswith("character limit]")


def test_chrome_tasks_have_no_code_surface_and_refuse_the_call(fake: Fake) -> None:
    chrome = osworld_task({**TASK_CONFIG, "id": "c0ffee-chrome"}, domain="chrome")
    env = fake.env(chrome)
    env.reset(chrome.spec)
    assert env.code_surface is None
    result = env.step("call_code_agent('turn on spell check')")
    assert "call_code_agent is not offered here" in result.info["invalid_action"]
    assert not [c for c in fake.executed() if "spell" in c.lower()]


@dataclass
class CodingModel:
    """The scripted model, whose code calls write the settings file and then say DONE."""

    inner: ScriptedModel

    @property
    def model(self) -> str:
        return self.inner.model

    def complete(self, request: LLMRequest) -> LLMResponse:
        if request.purpose != "code":
            return self.inner.complete(request)
        text = f"```bash\n{TURN_ON}\n```" if request.chunk_step == 0 else "DONE: Spell check is on in its settings file."
        return LLMResponse(text=text, finish_reason="stop")


def test_a_search_with_a_code_agent_node_replays_without_the_vm(fake: Fake, tmp_path: Path) -> None:
    from recorder import McapRecorder, TraceReader
    from replay import replay_trace

    trace = tmp_path / "notes-code.mcap"
    config = SearchConfig(iterations=4, expansion=2, seed=0, deep_alert_depth=1, max_depth=5)
    with McapRecorder(trace) as recorder:
        result = run_search(TASK.spec, config, CodingModel(ScriptedModel()), recorder, env_factory=fake.env)
    assert result.error is None
    events = TraceReader(trace).events()
    steps = [e for e in events if isinstance(e, CodeExecuted)]
    assert [(s.step, s.program, s.exit_status, s.stop) for s in steps[:2]] == [
        (0, TURN_ON, 0, ""), (1, "", None, "done")]
    assert any(e.purpose == "code" for e in events if isinstance(e, LLMCalled))
    assert "bash: " + TURN_ON in fake.executed()

    served = len(fake.vm.requests)
    replayed = replay_trace(trace, verify=True)  # the recorded environment serves each program's result
    assert replayed.identical, replayed.first_divergence
    assert len(fake.vm.requests) == served  # the VM was not asked again
