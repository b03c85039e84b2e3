"""The scripted model's planner and grounder: propose a next step from the instruction and the
screen's elements, then turn the step into an action."""

from __future__ import annotations

import math
import random
import re

from alpha_trace.a11y import A11yNode, parse_tree
from alpha_trace.actions import try_parse_action
from alpha_trace.llm.scripted.reading import find, history_actions, sections
from alpha_trace.llm.scripted.skill import Skill
from alpha_trace.llm.scripted.text import Goal, completion, focus, read_goal, relevance, tokens

__all__ = ["plan", "ground", "CLICKABLE"]

CLICKABLE = frozenset({"push-button", "toggle-button", "menu-item", "menu", "list-item", "check-box", "radio-button",
                       "tab", "link", "combo-box", "text-field", "cell", "table-cell", "tree-item", "icon", "slider",
                       "switch", "spin-button"})
# Words a model knows lead to settings and options, though they share nothing with the task.
_NAV_WORDS = frozenset({"setting", "preference", "option", "menu", "more", "tool", "customize", "control", "edit",
                        "file", "view", "format", "advanced", "manage", "properties", "show", "open"})
_CONFIRM_WORDS = frozenset({"apply", "ok", "save", "confirm", "yes", "done", "set"})
_SCROLLABLE = frozenset({"list", "scroll-bar", "document", "table"})


_QUOTED_NAME = re.compile(r"'(.*)'")


def step_evidence(goal: Goal, history: list[tuple[str, str, str]], in_dialog: bool) -> float:
    """Belief that the last step did the task: it acted on an element named like the goal and the
    screen changed (a model remembers what it clicked). 0 while a dialog is still open."""
    if not history or in_dialog:
        return 0.0
    _actions, effect, intent = history[-1]
    m = _QUOTED_NAME.search(intent)
    if m is None or "no visible change" in effect or not intent.startswith("Click"):
        return 0.0
    if any(intent.startswith(f"Click the {role} ") for role in ("menu", "tab", "text-field", "combo-box")):
        return 0.0  # opening a menu, a tab or a field only leads somewhere
    return min(1.0, relevance(goal, m.group(1)) / 1.5)


def _points(steps) -> list[tuple[int, int]]:
    out = []
    for step in steps:
        for text in step.split(" ; "):
            action = try_parse_action(text.strip())
            if action is not None and action.point is not None:
                out.append(action.point)
    return out


def _hit(node: A11yNode, points: list[tuple[int, int]]) -> bool:
    return any(node.x <= x < node.x + node.w and node.y <= y < node.y + node.h for x, y in points)


def _intent_scores(goal: Goal, nodes: list[A11yNode], history: list[tuple[str, str, str]], reflection: str,
                   alerts: str, skill: Skill) -> list[tuple[float, str]]:
    """(score, plan sentence) for every step the model considers."""
    intents: list[tuple[float, str]] = []
    tried = _points(a for a, _e, _i in history)
    ineffective = _points(a for a, e, _i in history if "no visible change" in e)
    off_track = "case: off_track" in reflection.lower()
    last_action = history[-1][0] if history else ""
    last_points = _points([last_action])
    c = completion(goal, nodes)
    in_dialog = any(n.role in ("dialog", "alert") for n in nodes)
    apps = {n.name for n in nodes if n.role in ("window", "title-bar")}
    role_counts: dict[str, int] = {}
    for n in nodes:
        role_counts[n.role] = role_counts.get(n.role, 0) + 1
    for n in nodes:
        if n.role not in CLICKABLE or "disabled" in n.states or not n.name and n.role != "text-field":
            continue
        label = f"{n.name} {n.value}".strip()
        own_app = n.name in apps and n.role not in ("window", "title-bar")  # the app's own taskbar entry
        rel = 0.0 if own_app else relevance(goal, label)
        nav = skill.nav_prior if set(tokens(n.name)) & _NAV_WORDS and not own_app else 0.0
        score = skill.base_prior + rel + nav
        if rel == 0 and nav == 0:
            # a model is not drawn to each of 200 blank cells: a group of look-alikes weighs as one
            score -= skill.plan_temperature * math.log(role_counts[n.role])
        if in_dialog and n.role == "push-button" and set(tokens(n.name)) & _CONFIRM_WORDS:
            score += skill.confirm_prior * 2 * c  # a dialog holding the wanted change is confirmed
        if set(n.states) & {"checked", "selected", "on", "pressed"} and rel > 0 and not goal.negated:
            score *= 0.3  # already in the wanted state
        if n.role == "text-field" and (goal.quoted or goal.names):
            target = goal.quoted[0] if goal.quoted else goal.names[0]
            prior = skill.type_prior if goal.quoted else skill.name_type_prior
            if n.value.strip() != target:
                if "focused" in n.states:
                    intents.append((prior + rel, f"Type '{target}' into the text-field '{n.name}'."))
                    score = skill.base_prior
                elif goal.quoted:
                    score += skill.field_prior
        if _hit(n, ineffective):
            score *= 0.15
        elif _hit(n, tried):
            score *= 0.5
        if off_track and _hit(n, last_points):
            score *= 0.3
        intents.append((score, f"Click the {n.role} '{n.name}'."))
    if last_action.startswith("write("):
        intents.append((skill.enter_prior, "Press the key 'enter'."))
    visible = " ".join(f"{n.name} {n.value}" for n in nodes).lower()
    missing = [q for q in goal.quoted if q.lower() not in visible] + [w for w in goal.specific if w not in visible]
    scrollables = [n for n in nodes if n.role in _SCROLLABLE]
    if scrollables and missing:
        intents.append((skill.scroll_prior, f"Scroll down in the {scrollables[0].role} '{scrollables[0].name}'."))
    c = max(c, skill.evidence_weight * step_evidence(goal, history, in_dialog))
    done_score = skill.done_gain * c + (1.0 if "case: done" in reflection.lower() else 0.0)
    if c >= 0.5 or done_score >= 1.0:
        intents.append((done_score, "The task is complete: declare it done."))
    if "infeasible" in alerts.lower():
        intents.append((skill.fail_alert_prior, "Declare the task infeasible."))
    elif len(history) >= skill.fail_min_depth and off_track:
        best = max((relevance(goal, f"{n.name} {n.value}") for n in nodes), default=0.0)
        if best < 0.5:
            intents.append((skill.fail_prior, "Declare the task infeasible."))
    return intents


def plan(text: str, rng: random.Random, skill: Skill) -> str:
    """Answer a plan prompt in the four-part format."""
    parts = sections(text)
    nodes = parse_tree(find(parts, "screen elements"))
    goal = focus(read_goal(find(parts, "task")), nodes)
    history = history_actions(find(parts, "steps taken"))
    reflection = find(parts, "reflection")
    alerts = " ".join(v for k, v in parts.items() if k.startswith("alert"))
    intents = _intent_scores(goal, nodes, history, reflection, alerts, skill)
    if not intents:
        choice = "Wait for the screen to change."
    elif rng.random() < skill.distractor_rate:
        choice = intents[rng.randrange(len(intents))][1]
    else:
        top = max(s for s, _p in intents)
        weights = [math.exp((s - top) / skill.plan_temperature) for s, _p in intents]
        choice = rng.choices([p for _s, p in intents], weights=weights, k=1)[0]
    previous = "The last step changed the screen." if history and "no visible change" not in history[-1][1] else (
        "The last step had no visible effect." if history else "Nothing has been done yet.")
    return (f"(Previous step) {previous}\n(Screen) {len(nodes)} elements are visible.\n"
            f"(Next step) {choice}\n(Why) It looks like the most direct way toward the task.")


_CLICK = re.compile(r"Click the ([\w-]+) '(.*)'\.")
_TYPE = re.compile(r"Type '(.*)' into")
_PRESS = re.compile(r"Press the key '(.*)'")


def ground(text: str, rng: random.Random, skill: Skill) -> str:
    """Answer a grounding prompt with one action in a code block."""
    parts = sections(text)
    step_line = next((ln for ln in find(parts, "planned step").splitlines() if ln.startswith("(Next step)")), "")
    nodes = parse_tree(find(parts, "screen elements"))
    action = "wait()"
    if (m := _CLICK.search(step_line)) is not None:
        role, name = m.group(1), m.group(2)
        node = next((n for n in nodes if n.role == role and n.name == name), None)
        if node is not None:
            sigma = skill.miss_px if rng.random() < skill.miss_rate else skill.jitter_px
            x = round(node.x + node.w / 2 + rng.gauss(0, sigma))
            y = round(node.y + node.h / 2 + rng.gauss(0, sigma))
            action = f"click({x}, {y})"
    elif (m := _TYPE.search(step_line)) is not None:
        action = f"write({m.group(1)!r})"
    elif (m := _PRESS.search(step_line)) is not None:
        action = f"press({m.group(1)!r})"
    elif "Scroll down" in step_line:
        action = "scroll(-5)"
    elif "declare it done" in step_line:
        action = "done()"
    elif "infeasible" in step_line:
        action = "fail()"
    return f"```python\n{action}\n```"
