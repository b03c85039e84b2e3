"""The code agent inside one expansion slot: whether a proposed ``call_code_agent`` runs, and running it
with the slot's environment, calls and event buffer."""

from __future__ import annotations

import time
from typing import Any

from alpha_trace.actions import CODE_AGENT, CODE_AGENT_ELSEWHERE, try_parse_action
from alpha_trace.code.agent import CodeAgentResult, run_code_agent
from alpha_trace.code.texts import alert_hint
from alpha_trace.env import Observation
from alpha_trace.search.context import RunContext
from alpha_trace.tree import Node

__all__ = ["refusal", "run_in_slot", "deep_alert_hint", "OFF"]

OFF = "the code agent is turned off in this run (code_agent=false): use GUI actions"


def refusal(ctx: RunContext, action: str) -> str | None:
    """None: not a call_code_agent; "": run the code agent; else why it is refused (``invalid_action``)."""
    parsed = try_parse_action(action)
    if parsed is None or parsed.name != CODE_AGENT:
        return None
    if ctx.code_surface is None:
        return CODE_AGENT_ELSEWHERE
    return "" if ctx.config.code_agent else OFF


def run_in_slot(ctx: RunContext, buf: Any, child: Node, slot: int, step: int, env: Any, action: str,
                prefix: tuple[str, ...], observation: Observation, screenshot: str, observe: Any) -> CodeAgentResult:
    """One code-agent job for ``child`` from the state at ``prefix``; its calls and steps go to ``buf``, then
    one ``ActionExecuted`` of the ``call_code_agent`` action for the whole run (chunk step ``step``), so every
    reader of actions (tables, viewer, explain) sees the node's action like any other.
    ``observe(ctx, out, node, prefix, obs)`` records an observation (the search's ``record_observation``)."""
    assert ctx.code_surface is not None
    instruction = str(try_parse_action(action).args[0])  # type: ignore[union-attr]

    def call(code_step: int, messages: tuple[dict[str, Any], ...]) -> Any:  # the code step is its chunk_step
        return ctx.caller.call(buf, purpose="code", node=child.id, sample=slot, chunk_step=code_step,
                               messages=messages, images={})

    t0 = time.perf_counter()
    result = run_code_agent(instruction=instruction, task=ctx.task.instruction, surface=ctx.code_surface, env=env,
                            node=child.id, prefix=prefix, observation=observation, screenshot=screenshot,
                            max_steps=ctx.config.max_code_steps, call=call, emit=buf.emit,
                            observe=lambda p, obs: observe(ctx, buf, child.id, p, obs))
    if not result.entries:  # no program ran: the node's screen is the one it started from
        observe(ctx, buf, child.id, prefix, result.observation)
    buf.executed(child.id, step, action, valid=True, obs_before=screenshot, obs_after=result.screenshot,
                 info={"code_agent": {"programs": len(result.entries), "steps": result.steps, "stop": result.stop}},
                 duration_s=time.perf_counter() - t0)
    return result


def deep_alert_hint(ctx: RunContext, path: list[Node]) -> str:
    """The deep-search alert's code-agent line, unless a node on the path already called it. Like the
    planner's code-agent section it depends on the environment alone, not on ``code_agent``: an ablation
    with the code agent off asks the recording's questions (and is refused what it proposes)."""
    tried = any(a.startswith(CODE_AGENT + "(") for n in path for a in n.actions)
    return alert_hint(ctx.code_surface, tried)
