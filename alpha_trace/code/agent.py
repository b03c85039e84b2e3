"""The code agent: a bounded loop of ``code`` calls, each answered with one program that runs in the
environment; what it printed, its exit status and the screen after it feed the next call.

The loop stops when an answer says DONE, when ``MAX_CODE_ERRORS`` programs have failed (non-zero exit,
or an answer with neither a program nor DONE), or after ``max_steps`` calls. Every step is a
``CodeExecuted`` event; every program that ran is one entry of the node's action prefix
(``programs.program_entry``), so restoring the node runs the programs again and a recorded environment
serves their results by prefix. The run's result, a summary and the final screen, is the node's
observation: narration, the judge and back-propagation treat the node like any other.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any, Callable

from alpha_trace.code.programs import (MAX_CODE_ERRORS, CodeRun, CodeSurface, cut, program_entry)
from alpha_trace.code.texts import code_prompt, read_answer, step_text
from alpha_trace.env import Observation
from alpha_trace.events import CodeExecuted

__all__ = ["CodeAgentResult", "run_code_agent", "STOPS"]

STOPS = ("done", "errors", "max_code_steps")

Call = Callable[[int, tuple[dict[str, Any], ...]], Any]  # (code step, messages) -> LLMResponse
Emit = Callable[..., Any]
Observe = Callable[[tuple[str, ...], Observation], str]  # (prefix, observation) -> screenshot sha256


@dataclass(frozen=True, slots=True, kw_only=True)
class CodeAgentResult:
    entries: tuple[str, ...]  # the prefix entries of the programs that ran, in order
    observation: Observation  # the screen after the last program (the start's when none ran)
    screenshot: str
    summary: str  # what narration reads beside the action
    steps: int
    stop: str


def run_code_agent(*, instruction: str, task: str, surface: CodeSurface, env: Any, node: str, prefix: tuple[str, ...],
                   observation: Observation, screenshot: str, max_steps: int, call: Call, emit: Emit,
                   observe: Observe) -> CodeAgentResult:
    """Run one code-agent job from the state at ``prefix`` (the environment stands there).

    ``call`` makes one ``code`` LLM call (a skipped or failed call raises, which abandons the
    expansion like any other); ``emit`` records a ``CodeExecuted``; ``observe`` records an observation
    and returns its screenshot's sha256.
    """
    history: list[str] = []
    entries: list[str] = []
    notes: list[str] = []
    errors, stop, summary = 0, "", ""
    obs, digest = observation, screenshot
    step = 0
    for step in range(max_steps):
        answer = read_answer(call(step, code_prompt(surface, instruction, task, history)).text, surface)
        before = digest
        run: CodeRun | None = None
        duration = 0.0
        if answer.program:
            t0 = time.perf_counter()
            run = env.run_code(answer.program, answer.language)
            duration = time.perf_counter() - t0
            entries.append(program_entry(answer.language, answer.program))
            obs = run.observation
            digest = observe(prefix + tuple(entries), obs)
            errors += run.exit_status != 0
        elif not answer.done:
            errors += 1
        stdout, out_cut = cut(run.stdout) if run else ("", False)
        stderr, err_cut = cut(run.stderr) if run else ("", False)
        if run is None and not answer.done:
            stderr = "the answer held neither a program in a code block nor a DONE: line"
        if answer.done:
            stop, summary = "done", answer.summary
        elif errors >= MAX_CODE_ERRORS:
            stop = "errors"
        elif step == max_steps - 1:
            stop = "max_code_steps"
        emit(CodeExecuted, node=node, step=step, program=answer.program, language=answer.language, stdout=stdout,
             stderr=stderr, exit_status=run.exit_status if run else None, duration_s=duration,
             stdout_cut=out_cut or (run.stdout_cut if run else False),
             stderr_cut=err_cut or (run.stderr_cut if run else False), limit=run.limit if run else "",
             changed=run.changed if run else None,
             obs_before=before, obs_after=digest, stop=stop, summary=summary)
        history.append(step_text(step, answer.language, answer.program, run.exit_status if run else None,
                                 stdout, stderr, run.limit if run else ""))
        if run is not None:
            first = (stdout.strip().splitlines() or stderr.strip().splitlines() or [""])[0][:120]
            notes.append(f"program {len(entries)} exit {run.exit_status}: {first}".rstrip(": "))
        if stop:
            break
    told = f"; it reported: {summary}" if summary else ""
    text = (f"code agent: {len(entries)} program(s) in {step + 1} step(s), stopped by {stop}{told}"
            + "".join(f"\n  {n}" for n in notes))
    return CodeAgentResult(entries=tuple(entries), observation=obs, screenshot=digest, summary=text,
                           steps=step + 1, stop=stop)
