"""Expansion: reflection, K parallel plan-and-ground proposals, φ de-duplication, chunk execution."""

from __future__ import annotations

import re
import time
from dataclasses import dataclass

from alpha_trace.actions import normalise, same_function, split_actions, try_parse_action
from alpha_trace.code import step as code_step
from alpha_trace.code.texts import planner_section
from alpha_trace.env import Observation, StepResult
from alpha_trace.events import Candidate
from alpha_trace.prompting import render
from alpha_trace.recording import Recording, Slot
from alpha_trace.search.calls import CallSkipped
from alpha_trace.search.context import RunContext
from alpha_trace.search.messages import Prompt, Shot, history_text, plan_prompt, ground_prompt, reflect_prompt
from alpha_trace.tree import Node

__all__ = ["Proposal", "Guidance", "reflect", "propose", "admit", "execute", "record_observation",
           "extract_action", "REFLECTION_CASES"]

REFLECTION_CASES = ("off_track", "on_track", "done")
_CODE = re.compile(r"```(?:python)?\s*(.*?)```", re.S)


@dataclass(frozen=True, slots=True, kw_only=True)
class Proposal:
    slot: int
    plan: str
    action: str


@dataclass(frozen=True, slots=True, kw_only=True)
class Guidance:
    """What the reflection phase hands to every plan call of one expansion."""

    reflection: str = ""
    alerts_text: str = ""


def record_observation(ctx: RunContext, out: Recording | Slot, node_id: str, prefix: tuple[str, ...],
                       obs: Observation) -> str:
    digest = ctx.digest_of(obs.screenshot, obs.screenshot_sha256)
    ctx.remember(digest, obs.screenshot)
    return out.observed(node_id, prefix, obs, digest=digest)


def _weaker_branches(ctx: RunContext, path: list[Node]) -> str:
    """Sibling branches along the path whose own value fell below their parent's (fixed at creation)."""
    lines = []
    for node in path[1:]:
        parent = ctx.tree[node.parent] if node.parent else None
        parent_value = parent.value if parent is not None and parent.parent is not None else 0.0
        for sib in ctx.tree.children(node.parent or ""):
            if sib.id != node.id and sib.value < parent_value:
                lines.append(f"- at step {sib.depth}: {' ; '.join(sib.actions)} scored {sib.value:+.2f}"
                             f" (below {parent_value:+.2f})")
    return "\n".join(lines) if lines else "none"


def reflect(ctx: RunContext, leaf: Node) -> Guidance:
    """Tree-informed reflection before a leaf (not the root) expands; alerts by depth."""
    cfg = ctx.config
    alerts, alert_text = [], ""
    if leaf.depth > cfg.deep_alert_depth:
        alerts.append("deep_search")
        alert_text += render("alert_deep", depth=leaf.depth, threshold=cfg.deep_alert_depth)
        alert_text += code_step.deep_alert_hint(ctx, ctx.tree.path(leaf.id)) + "\n"
    if leaf.depth >= cfg.infeasible_depth:
        alerts.append("infeasible")
        alert_text += render("alert_infeasible", depth=leaf.depth, threshold=cfg.infeasible_depth) + "\n"
    if leaf.depth == 0:
        return Guidance(alerts_text=alert_text)
    path = ctx.tree.path(leaf.id)
    path_text = "\n".join(
        f"{n.depth}. {' ; '.join(n.actions)} -> {(n.facts or 'no report').strip().replace(chr(10), '; ')}"
        f" [score {n.value:+.2f}]" for n in path[1:]
    )
    messages, images = reflect_prompt(ctx.task.instruction, path_text, _weaker_branches(ctx, path), leaf.a11y,
                                      ctx.shot(leaf.screenshot))
    resp = ctx.caller.call(ctx.rec, purpose="reflect", node=leaf.id, sample=0, chunk_step=0,
                           messages=messages, images=images)
    case, text = _parse_reflection(resp.text)
    ctx.rec.reflected(leaf.id, case, text, alerts)
    return Guidance(reflection=f"Case: {case}\n{text}" if text else "", alerts_text=alert_text)


def _parse_reflection(text: str) -> tuple[str, str]:
    case = "on_track"
    body = []
    for line in (text or "").splitlines():
        m = re.match(r"\s*CASE\s*:\s*([a-z_ ]+)", line, re.I)
        if m and case == "on_track" and not body:
            word = m.group(1).strip().lower().replace(" ", "_")
            case = word if word in REFLECTION_CASES else "on_track"
        elif line.strip():
            body.append(line.strip())
    return case, " ".join(body)


def _intent(plan: str) -> str:
    """The planned step in one line: the '(Next step)' part of a plan, else its first line."""
    for line in (plan or "").splitlines():
        if line.strip().lower().startswith("(next step)"):
            return line.strip()[len("(next step)"):].strip()[:200]
    return (plan or "").strip().split("\n")[0][:200]


def extract_action(text: str) -> str:
    """The first atomic action in a grounding answer (a code block if there is one)."""
    m = _CODE.search(text or "")
    lines = split_actions(m.group(1) if m else (text or ""))
    for line in lines:
        if try_parse_action(line) is not None:
            return line
    return lines[0] if lines else ""


def _plan_prompt(ctx: RunContext, leaf: Node, guidance: Guidance, obs_a11y: str, obs_png: Shot,
                 pending: tuple[str, ...]) -> Prompt:
    history = history_text(ctx.tree.path(leaf.id), pending)
    return plan_prompt(ctx.task.instruction, history, guidance.reflection, guidance.alerts_text, obs_a11y, obs_png,
                       code=planner_section(ctx.code_surface))


def _plan_and_ground(ctx: RunContext, out: Slot, leaf: Node, guidance: Guidance, sample: int, step: int,
                     obs_a11y: str, obs_png: Shot, pending: tuple[str, ...],
                     prompt: Prompt | None = None) -> tuple[str, str]:
    """One plan call and its ground call; ``prompt`` is the plan prompt when the caller built it already."""
    messages, images = prompt or _plan_prompt(ctx, leaf, guidance, obs_a11y, obs_png, pending)
    plan = ctx.caller.call(out, purpose="plan", node=leaf.id, sample=sample, chunk_step=step,
                           messages=messages, images=images).text
    messages, images = ground_prompt(plan, obs_a11y, obs_png)
    ground = ctx.caller.call(out, purpose="ground", node=leaf.id, sample=sample, chunk_step=step,
                             messages=messages, images=images).text
    return plan, extract_action(ground)


def propose(ctx: RunContext, leaf: Node, guidance: Guidance) -> list[Proposal] | CallSkipped:
    """K plan-and-ground calls in parallel, merged in slot order."""
    png = ctx.shot(leaf.screenshot)
    prompt = _plan_prompt(ctx, leaf, guidance, leaf.a11y, png, ())  # the K samples are asked the same question

    def one(slot: int, buf: Slot) -> Proposal:
        plan, action = _plan_and_ground(ctx, buf, leaf, guidance, slot, 0, leaf.a11y, png, (), prompt)
        return Proposal(slot=slot, plan=plan, action=action)

    results = ctx.parallel(one, list(range(ctx.config.expansion)))
    return _first_failure(results) or results  # type: ignore[return-value]


def _first_failure(results: list) -> CallSkipped | None:
    for result in results:
        if isinstance(result, CallSkipped):
            return result
    for result in results:
        if isinstance(result, BaseException):
            raise result
    return None


def admit(ctx: RunContext, leaf: Node, proposals: list[Proposal]) -> list[tuple[Proposal, Node]]:
    """φ in slot order: a candidate whose first action does what an admitted sibling's does is rejected."""
    admitted: list[tuple[Proposal, Node]] = []
    records = []
    for p in proposals:
        dup = next((q for q, _n in admitted if same_function(p.action, q.action, ctx.config.dedup_px)), None)
        child = None
        if dup is None:
            node = ctx.tree.add_child(leaf.id, (p.action,), normalise(p.action), ctx.rec.iteration)
            admitted.append((p, node))
            child = node.id
        if child is not None:
            admitted[-1][1].intent = _intent(p.plan)
        records.append(Candidate(slot=p.slot, action=p.action, key=normalise(p.action), plan=p.plan,
                                 duplicate_of=dup.slot if dup else None, child=child))
    leaf.expanded = True
    ctx.rec.expanded(leaf.id, records)
    return admitted


def execute(ctx: RunContext, leaf: Node, admitted: list[tuple[Proposal, Node]], guidance: Guidance) -> CallSkipped | None:
    """Each admitted candidate runs its chunk in its own environment instance, in parallel."""
    chunk = ctx.config.chunk

    def one(index: int, buf: Slot) -> None:
        proposal, child = admitted[index]
        with ctx.envs.lease() as env:
            obs = env.restore(leaf.prefix)
            actions: list[str] = []
            path: list[str] = []  # the prefix entries from the leaf: actions, and programs the code agent ran
            action = proposal.action
            before = ctx.digest_of(obs.screenshot, obs.screenshot_sha256)  # then each step's after: hashed once
            for step in range(chunk):
                if step > 0:
                    _plan, action = _plan_and_ground(ctx, buf, leaf, guidance, proposal.slot, step, obs.a11y_tree,
                                                     (before, obs.screenshot), tuple(actions))
                refused = code_step.refusal(ctx, action)
                if refused == "":  # call_code_agent: its programs run instead of a GUI step, and end the chunk
                    ran = code_step.run_in_slot(ctx, buf, child, proposal.slot, step, env, action,
                                                leaf.prefix + tuple(path), obs, before, record_observation)
                    actions.append(action)
                    path.extend(ran.entries)
                    obs, before, child.code = ran.observation, ran.screenshot, ran.summary
                    break
                t0 = time.perf_counter()
                # a refused call_code_agent changes nothing, so no environment is asked (a replay has no step for it)
                result = StepResult(observation=obs, info={"invalid_action": refused}) if refused else env.step(action)
                duration = time.perf_counter() - t0
                actions.append(action)
                path.append(action)
                obs = result.observation
                after = record_observation(ctx, buf, child.id, leaf.prefix + tuple(path), obs)
                parsed = try_parse_action(action)
                buf.executed(child.id, step, action, valid=parsed is not None and not refused, obs_before=before,
                             obs_after=after, reward=float(result.reward), done=bool(result.done),
                             info=_jsonable(dict(result.info)), duration_s=duration)
                before = after
                if parsed is not None and parsed.terminal:
                    break
        child.actions = tuple(actions)
        child.prefix = leaf.prefix + tuple(path)
        child.screenshot = before  # the last step's after
        child.a11y = obs.a11y_tree
        last = try_parse_action(actions[-1])
        child.terminal = last is not None and last.terminal

    return _first_failure(ctx.parallel(one, list(range(len(admitted)))))


def _jsonable(value: object) -> object:
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    return str(value)

