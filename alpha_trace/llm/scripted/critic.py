"""The scripted model's narrator, judges and reflection: reading change reports and element lists."""

from __future__ import annotations

import json
import math
import random
import re

from alpha_trace.a11y import A11yNode, parse_tree
from alpha_trace.actions import try_parse_action
from alpha_trace.llm.scripted.planner import CONFIRM_WORDS, REPORTED, confirm_evidence, step_evidence
from alpha_trace.llm.scripted.reading import candidate_blocks, find, history_actions, sections
from alpha_trace.llm.scripted.skill import Skill
from alpha_trace.llm.scripted.text import Goal, completion, focus, read_goal, relevance, tokens

__all__ = ["narrate", "judge", "reflect", "progress_score"]


_QUOTED_NAMES = re.compile(r"'([^']*)'|\"([^\"]*)\"")


def _key(n: A11yNode) -> tuple[str, str]:
    return n.role, n.name


def diff_lines(before: list[A11yNode], after: list[A11yNode]) -> list[str]:
    """Human-readable changes between two element lists."""
    b = {_key(n): n for n in before}
    a = {_key(n): n for n in after}
    lines = []
    added = [n for k, n in a.items() if k not in b]
    removed = [n for k, n in b.items() if k not in a]
    for n in added:
        if n.role in ("window", "dialog", "menu", "alert", "panel", "list"):
            lines.append(f"- a {n.role} '{n.name}' appeared")
    named = [f"'{n.name}'" for n in added if n.role not in ("window", "dialog", "menu", "alert", "panel") and n.name]
    if named:
        lines.append(f"- {len(named)} elements appeared: {', '.join(named[:8])}")
    for n in removed:
        if n.role in ("window", "dialog", "menu", "alert"):
            lines.append(f"- the {n.role} '{n.name}' closed")
    if len(removed) > 3:
        lines.append(f"- {len(removed)} elements disappeared")
    for k, n in a.items():
        if k in b:
            old = b[k]
            # focus matters only where typing goes next
            quiet = set() if n.role in ("text-field", "table-cell", "cell") else {"focused"}
            gained = sorted(set(n.states) - set(old.states) - quiet - {"focused"} | (
                {"focused"} if "focused" in set(n.states) - set(old.states) - quiet else set()))
            lost = sorted(set(old.states) - set(n.states) - {"focused"})
            if gained or lost:
                change = ", ".join([f"became {s}" for s in gained] + [f"is no longer {s}" for s in lost])
                lines.append(f"- the {n.role} '{n.name}' {change}")
            if n.value != old.value:
                lines.append(f"- the {n.role} '{n.name}' now reads '{n.value}'")
    return lines


def narrate(text: str, rng: random.Random, skill: Skill) -> str:
    parts = sections(text)
    lines = diff_lines(parse_tree(find(parts, "screen elements before")), parse_tree(find(parts, "screen elements after")))
    if lines and rng.random() < skill.narrator_miss_rate:
        lines.pop(rng.randrange(len(lines)))
    lines = _code_report(find(parts, "actions")) + lines
    body = "\n".join(lines) if lines else "- no visible change"
    return f"(thoughts)\nI compared the two screens around the marked action.\n(answer)\n{body}\n"


def _code_report(actions: str) -> list[str]:
    """What a code agent said it did, as the narrator passes it on (it cannot see it on the screen)."""
    head = next((ln for ln in actions.splitlines() if ln.startswith("code agent:")), "")
    if not head:
        return []
    failed = [ln.strip() for ln in actions.splitlines() if ln.strip().startswith("program ")
              and not ln.strip().split(":", 1)[0].endswith("exit 0")]
    told = head.split("it reported:", 1)[1].strip() if "it reported:" in head else "nothing"
    return [f"- {REPORTED} {told}"] + [f"- a program of the code agent failed ({ln.split(':', 1)[0]})" for ln in failed]


def _confirms(point: tuple[int, int], before: list[A11yNode], after: list[A11yNode]) -> bool:
    """Whether a click hit a dialog's confirming button (OK, Apply, Save ...) and the dialog closed."""
    x, y = point
    hit = [n for n in before if n.role == "push-button" and n.x <= x < n.x + n.w and n.y <= y < n.y + n.h]
    dialogs = {n.name for n in before if n.role == "dialog"} - {n.name for n in after if n.role == "dialog"}
    return bool(hit and dialogs and set(tokens(hit[-1].name)) & CONFIRM_WORDS)


def progress_score(goal: Goal, actions: str, changes: str, before: list[A11yNode], after: list[A11yNode],
                   evidence: float = 0.0, typed_last: bool = False, confirmed: float = 0.0) -> float:
    """How far one candidate moved the task, in [-1, 1], before any noise. ``evidence`` is the belief,
    from the steps that led here, that the task was already done; ``typed_last``: the step before
    this candidate typed text that nothing has confirmed yet; ``confirmed``: the belief that the steps
    before confirmed a dialog in which a control named like the goal was set."""
    steps = [a.strip() for a in actions.split(" ; ")] if actions else []
    last = try_parse_action(steps[-1]) if steps else None
    c_after = completion(goal, after)
    if last is not None and last.name == "done":
        # only what the screen shows can make a done() acceptable; remembered steps earn some credit
        score = max(-0.45 + 1.4 * c_after, -0.2 + 0.6 * evidence, -0.2 + 1.1 * confirmed)
        if (steps[-2].startswith("write(") if len(steps) > 1 else typed_last):
            score -= 0.5  # typed text is not in effect until Enter, OK or Save
        return score
    if last is not None and last.name == "fail":
        best = max((relevance(goal, f"{n.name} {n.value}") for n in after), default=0.0)
        return 0.1 - 0.5 * min(best, 1.5)
    if "no visible change" in changes or not changes.strip():
        return -0.35
    c_before = completion(goal, before)
    if last is not None and last.name == "click" and last.point is not None and _confirms(last.point, before, after):
        # the dialog that held the change was confirmed: what it showed is now in effect
        c_after = max(c_after, min(1.0, 2 * c_before))
    top = lambda nodes: sum(sorted((relevance(goal, f"{n.name} {n.value}") for n in nodes), reverse=True)[:3])
    # a reader weighs the most telling change (a window named like the task opening), not the
    # length of the report
    names = [a or b for a, b in _QUOTED_NAMES.findall(changes)]
    moved = max((relevance(goal, t) for t in names + [ln for ln in changes.splitlines() if ln.strip()]), default=0.0)
    if goal.avoided and any("no longer checked" in ln and set(tokens(ln)) & goal.avoided for ln in changes.splitlines()):
        moved = max(moved, 1.0)  # what the user wants kept is now left out
    score = 0.05 + 0.2 * math.tanh(top(after) - top(before)) + 0.4 * math.tanh(moved) + 0.9 * (c_after - c_before)
    return max(-1.0, min(1.0, score))


def _judge_parts(text: str) -> tuple[Goal, list[A11yNode], list[dict[str, str]], float, bool, float]:
    parts = sections(text)
    start = find(parts, "starting screen elements").split("There are")[0].split("### Candidate")[0]
    before = parse_tree(start)
    goal = focus(read_goal(find(parts, "task")), before)
    in_dialog = any(n.role in ("dialog", "alert") for n in before)
    history = history_actions(find(parts, "steps that led"))
    evidence = step_evidence(goal, history, in_dialog)
    typed_last = bool(history) and history[-1][0].split(" ; ")[-1].strip().startswith("write(")
    return goal, before, candidate_blocks(text), evidence, typed_last, confirm_evidence(goal, history, in_dialog)


def judge(text: str, rng: random.Random, skill: Skill) -> str:
    """Both judges: one call's candidates share one draw of the call's noise (``judge_shared_sigma``)
    and each gets its own (``judge_item_sigma``). A comparative call holds every sibling, so the shared
    draw cannot change their order; an independent call holds one child, so each child gets a draw of
    its own. That is the only difference between the two: the paper's point about joint comparison."""
    goal, before, blocks, evidence, typed_last, confirmed = _judge_parts(text)
    shared = rng.gauss(0, skill.judge_shared_sigma)
    scores = []
    for block in blocks:
        base = progress_score(goal, block["actions"], block["changes"], before, parse_tree(block["after"]), evidence,
                              typed_last, confirmed)
        scores.append(round(max(-1.0, min(1.0, base + shared + rng.gauss(0, skill.judge_item_sigma))), 3))
    if len(scores) > 1 and rng.random() < skill.malformed_rate:
        scores = scores[:-1]
    return json.dumps(scores)


_STEP = re.compile(r"^\s*\d+\.\s*(.*?)\s*->\s*(.*?)\s*\[score ([-+]?\d*\.?\d+)\]\s*$")


def reflect(text: str, rng: random.Random, skill: Skill) -> str:
    parts = sections(text)
    nodes = parse_tree(find(parts, "screen elements now"))
    goal = focus(read_goal(find(parts, "task")), nodes)
    steps = [m.groups() for m in (_STEP.match(ln) for ln in find(parts, "path so far").splitlines()) if m]
    if completion(goal, nodes) >= 0.99:
        return "CASE: done\nThe screen shows what the task asks for."
    stalled = [s for s in steps[-2:] if "no visible change" in s[1]]
    actions = [s[0] for s in steps]
    repeated = len(actions) >= 2 and actions[-1] == actions[-2]
    low = steps and float(steps[-1][2]) < 0.0
    if stalled or repeated or low:
        why = ("the last steps changed nothing on screen" if stalled else
               "the same action was repeated" if repeated else "the last step was judged to move away from the goal")
        return f"CASE: off_track\nThe path is not going to plan: {why}. Something different is needed."
    return "CASE: on_track\nThe path is making progress; continue in the same direction."
