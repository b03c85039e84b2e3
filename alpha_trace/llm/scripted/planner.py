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

__all__ = ["plan", "ground", "CLICKABLE", "CONFIRM_WORDS", "confirm_evidence", "step_evidence", "code_evidence",
           "code_fits", "REPORTED"]

CLICKABLE = frozenset({"push-button", "toggle-button", "menu-item", "menu", "list-item", "check-box", "radio-button",
                       "tab", "link", "combo-box", "text-field", "cell", "table-cell", "tree-item", "icon", "slider",
                       "switch", "spin-button"})
# Words a model knows lead to settings and options, though they share nothing with the task.
_NAV_WORDS = frozenset({"setting", "preference", "option", "menu", "more", "tool", "customize", "control", "edit",
                        "file", "view", "format", "advanced", "manage", "properties", "show", "open"})
CONFIRM_WORDS = frozenset({"apply", "ok", "save", "confirm", "yes", "done", "set"})
_REMOVAL_WORDS = frozenset({"delete", "clear", "remov", "erase"})
_ITEMS = frozenset({"list-item", "icon", "tree-item", "table-row", "file"})
# Verbs of requests that act on one item (its context menu offers them).
_OBJECT_VERBS = frozenset({"rename", "delete", "remov", "move", "copy", "open", "properti", "compres", "archive",
                           "forward", "reply", "print", "mark", "duplicate", "extract", "share"})
_SCROLLABLE = frozenset({"list", "scroll-bar", "document", "table"})


_QUOTED_NAME = re.compile(r"'(.*)'")
_TYPED_TEXT = re.compile(r"write\(['\"](.*)['\"]\)")


def step_evidence(goal: Goal, history: list[tuple[str, str, str]], in_dialog: bool) -> float:
    """Belief that the steps taken did the task (a model remembers what it clicked). 0 while a dialog
    is still open. Either the last click acted on an element named like the goal and changed the
    screen, or it confirmed a dialog (OK, Apply, Save ...) in which a recent step set a control
    named like the goal."""
    if not history or in_dialog:
        return 0.0
    _actions, effect, intent = history[-1]
    if _actions.startswith("call_code_agent("):
        return code_evidence(goal, effect)
    m = _QUOTED_NAME.search(intent)
    if m is None or "no visible change" in effect or not intent.startswith("Click"):
        return 0.0
    if intent.startswith("Click the push-button ") and set(tokens(m.group(1))) & CONFIRM_WORDS:
        return confirm_evidence(goal, history, in_dialog)
    if any(intent.startswith(f"Click the {role} ") for role in ("menu", "tab", "text-field", "combo-box",
                                                                 "list-item", "table-cell")):
        return 0.0  # opening a menu, a tab or a field, or selecting an item, only leads somewhere
    rel = relevance(goal, m.group(1))
    return 0.0 if rel < 1.2 else min(1.0, rel / 2.0)  # one shared word ("Play") proves nothing


def confirm_evidence(goal: Goal, history: list[tuple[str, str, str]], in_dialog: bool) -> float:
    """Belief that the last step confirmed a dialog (OK, Apply, Save ...) in which one of the few
    steps before set a control named like the goal (and the request's specific names, if any)."""
    if not history or in_dialog:
        return 0.0
    _actions, effect, intent = history[-1]
    if _actions.startswith("call_code_agent("):
        return code_evidence(goal, effect)
    m = _QUOTED_NAME.search(intent)
    if m is None or "no visible change" in effect or not intent.startswith("Click the push-button ") \
            or not set(tokens(m.group(1))) & CONFIRM_WORDS:
        return 0.0
    best = 0.0
    for _a, _e, i in history[-6:-1]:
        r = _QUOTED_NAME.search(i)
        if r is None or not any(i.startswith(f"Click the {role} ") for role in _SETTERS):
            continue
        if goal.specific and not set(tokens(r.group(1))) & goal.specific:
            continue
        best = max(best, relevance(goal, r.group(1)))
    return 0.0 if best < 1.0 else min(1.0, best / 1.2)


REPORTED = "the code agent reported:"
_UNDONE = frozenset({"nothing", "could", "cannot", "not", "no", "failed", "fail"})


def code_evidence(goal: Goal, effect: str) -> float:
    """Belief that a code agent did the task, from what it reported (a model trusts its own agent's report
    of a change, not of a lookup that found nothing or of a failure)."""
    reports = [part.split(REPORTED, 1)[1] for part in effect.split("; ") if REPORTED in part]
    if not reports or set(reports[-1].lower().replace(":", " ").split()) & _UNDONE:
        return 0.0
    rel = relevance(goal, reports[-1])
    return 0.0 if rel < 1.0 else min(1.0, rel / 1.2)


_CODE_JOB_WORDS = frozenset({"file", "folder", "document", "renam", "rename", "move", "setting", "preferenc",
                             "option", "config", "email", "mail", "messag", "zone"})
_FILE_NAME = re.compile(r"\.\w{2,4}$")


def code_fits(goal: Goal, nodes: list[A11yNode]) -> bool:
    """Whether the request or the screen shows a file, settings or mail job (what a code agent is for)."""
    return bool(goal.words & _CODE_JOB_WORDS) or any(
        _FILE_NAME.search(n.name) or set(tokens(n.name)) & {"setting", "preferenc"} for n in nodes if n.name)


# Controls whose click sets something a dialog's OK then applies.
_SETTERS = ("radio-button", "check-box", "toggle-button", "switch", "list-item", "menu-item")


def _points(steps) -> list[tuple[int, int]]:
    out = []
    for step in steps:
        for text in step.split(" ; "):
            action = try_parse_action(text.strip())
            if action is not None and action.point is not None:
                out.append(action.point)
    return out


def _inside(node: A11yNode, box: A11yNode) -> bool:
    return box.x <= node.x and box.y <= node.y and node.x + node.w <= box.x + box.w and node.y + node.h <= box.y + box.h


def _hit(node: A11yNode, points: list[tuple[int, int]]) -> bool:
    return any(node.x <= x < node.x + node.w and node.y <= y < node.y + node.h for x, y in points)


def text_for(goal: Goal, field: A11yNode, nodes: list[A11yNode]) -> str | None:
    """What to type into a field, if anything: the quoted text that the instruction puts beside the
    field's name ("the subject 'Budget review'"), else the first quoted text that is nowhere on
    screen yet (a quoted name already on screen is a place to go, not text to type), else a
    capitalised name for a search box."""
    shown = {n.name.strip().lower() for n in nodes if n.name} | {n.value.strip().lower() for n in nodes if n.value}
    pending = [q for q in goal.typed if q.strip().lower() not in shown]
    own = set(tokens(field.name))
    for q in pending:
        if own & set(goal.context.get(q, ())):
            return q
    if pending:
        return pending[0]
    if not goal.quoted and goal.names and field.role == "text-field" and field.value.strip() != goal.names[0]:
        return goal.names[0]
    return None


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
    dialogs = [n for n in nodes if n.role in ("dialog", "alert")]
    popup_open = any(n.role == "menu-item" for n in nodes)  # a menu is open: choose in it
    typed_before = " ".join(a for a, _e, _i in history)
    apps = {n.name for n in nodes if n.role in ("window", "title-bar")}
    role_counts: dict[str, int] = {}
    for n in nodes:
        role_counts[n.role] = role_counts.get(n.role, 0) + 1
    for n in nodes:
        if n.role not in CLICKABLE or "disabled" in n.states or not n.name and n.role != "text-field":
            continue
        done_here = any(q.strip().lower() == n.value.strip().lower() for q in goal.typed)
        label = n.name if done_here else f"{n.name} {n.value}".strip()  # its text is already in place
        own_app = n.name in apps and n.role not in ("window", "title-bar")  # the app's own taskbar entry
        rel = 0.0 if own_app else relevance(goal, label)
        nav = skill.nav_prior if set(tokens(n.name)) & _NAV_WORDS and not own_app else 0.0
        score = skill.base_prior + rel + nav
        if rel == 0 and nav == 0:
            # a model is not drawn to each of 200 blank cells: a group of look-alikes weighs as one;
            # and an element that bears on nothing in the task is rarely its next step
            score -= skill.plan_temperature * math.log(role_counts[n.role]) + skill.unrelated_penalty
        finishing = CONFIRM_WORDS | (_REMOVAL_WORDS if goal.removal else frozenset())
        if in_dialog and n.role == "push-button" and set(tokens(n.name)) & finishing:
            # a dialog holding the wanted change is confirmed; one that does not yet is checked first
            score = (score + skill.confirm_prior * 2 * c) * (0.4 + 1.2 * c)
        if n.role in ("combo-box", "spin-button") and rel > 0 and not set(tokens(n.value)) & (goal.words | goal.related):
            score += skill.unset_prior  # a setting the request names still holds another value
        if set(n.states) & {"checked", "selected", "on", "pressed"} and rel > 0 and not goal.negated:
            score *= 0.3  # already in the wanted state
        editable = n.role == "text-field" or (n.role in ("table-cell", "cell") and goal.typed)
        target = text_for(goal, n, nodes) if editable else None
        if target is not None:
            prior = skill.type_prior if goal.typed else skill.name_type_prior
            if set(n.states) & {"focused", "selected"} and (n.role != "text-field" or "focused" in n.states):
                if f"write({target!r})" in typed_before:
                    prior *= 0.2  # typed once already; typing it again will not do more
                intents.append((prior + rel, f"Type '{target}' into the {n.role} '{n.name}'."))
                score = skill.base_prior
            elif goal.typed and n.role == "text-field":
                score += skill.field_prior
        if n.role == "list-item" and n.name in goal.destinations:
            score *= 0.3  # where something goes is chosen after picking the thing
        keep = n.role in ("check-box", "toggle-button", "switch") and set(tokens(n.name)) & goal.avoided
        if keep and goal.removal and set(n.states) & {"checked", "on", "pressed"}:
            score = max(score, skill.keep_prior)  # "delete ... but keep Y": untick Y first
        if n.role == "menu" and "expanded" in n.states:
            score *= 0.1  # clicking an open menu's title only closes it
        if dialogs and not any(_inside(n, d) for d in dialogs):
            score *= 0.25  # a dialog is answered before the window behind it
        if _hit(n, ineffective):
            score *= 0.15
        elif _hit(n, tried):
            score *= 0.5
        if off_track and _hit(n, last_points):
            score *= 0.3
        intents.append((score, f"Click the {n.role} '{n.name}'."))
        if n.role in _ITEMS and rel > 0 and goal.words & _OBJECT_VERBS and not popup_open \
                and n.name not in goal.destinations and not _hit(n, ineffective):
            # what can be done to an item is in its context menu
            factor = 0.5 if _hit(n, tried) else 1.0
            intents.append((skill.context_prior * rel * factor, f"Right-click the {n.role} '{n.name}'."))
    if last_action.startswith("write("):
        last_intent = history[-1][2]
        # Enter commits a cell, a search or a dialog's field; in a form's field it adds nothing
        commits = in_dialog or any(w in last_intent.lower() for w in ("cell", "search", "address", "name", "url"))
        typed = _TYPED_TEXT.search(last_action)
        if typed and any(n.role in CLICKABLE and n.role != "text-field" and n.name.strip().lower()
                         == typed.group(1).strip().lower() for n in nodes):
            commits = False  # what was searched for is listed: pick it rather than press Enter
        intents.append((skill.enter_prior if commits else skill.enter_prior * 0.35, "Press the key 'enter'."))
    visible = " ".join(f"{n.name} {n.value}" for n in nodes).lower()
    # what to type cannot be scrolled to; a quoted name of a place can
    places = [q for q in goal.quoted if q not in goal.typed]
    missing = [q for q in places if q.lower() not in visible] + [
        w for w in goal.specific - {t for q in goal.typed for t in tokens(q)} if w not in visible]
    scrollables = [n for n in nodes if n.role in _SCROLLABLE]
    if scrollables and missing:
        intents.append((skill.scroll_prior, f"Scroll down in the {scrollables[0].role} '{scrollables[0].name}'."))
    c = max(c, skill.evidence_weight * step_evidence(goal, history, in_dialog))
    done_score = skill.done_gain * c + (1.0 if "case: done" in reflection.lower() else 0.0)
    if last_action.startswith("write(") or in_dialog:
        done_score *= skill.unconfirmed_factor  # typed text or a dialog's choice is not in effect until confirmed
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
    if "call_code_agent" in find(parts, "code agent") and "call_code_agent" in alerts and code_fits(goal, nodes):
        # the deep-search alert says the code agent has not been tried: hand it the whole request
        job = " ".join(find(parts, "task").split())
        intents.append((skill.code_alert_prior, f"Hand the job to the code agent: {job}"))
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


_CLICK = re.compile(r"^\(Next step\) Click the ([\w-]+) '(.*)'\.")
_RIGHT_CLICK = re.compile(r"Right-click the ([\w-]+) '(.*)'\.")


def _aim(node: A11yNode, rng: random.Random, skill: Skill) -> tuple[int, int]:
    """The element's centre, with the grounding noise of the skill."""
    sigma = skill.miss_px if rng.random() < skill.miss_rate else skill.jitter_px
    return round(node.x + node.w / 2 + rng.gauss(0, sigma)), round(node.y + node.h / 2 + rng.gauss(0, sigma))
_TYPE = re.compile(r"Type '(.*)' into")
_PRESS = re.compile(r"Press the key '(.*)'")
_CODE_JOB = re.compile(r"Hand the job to the code agent: (.*)$")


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
            x, y = _aim(node, rng, skill)
            action = f"click({x}, {y})"
    elif (m := _RIGHT_CLICK.search(step_line)) is not None:
        node = next((n for n in nodes if n.role == m.group(1) and n.name == m.group(2)), None)
        if node is not None:
            x, y = _aim(node, rng, skill)
            action = f"right_click({x}, {y})"
    elif (m := _TYPE.search(step_line)) is not None:
        action = f"write({m.group(1)!r})"
    elif (m := _PRESS.search(step_line)) is not None:
        action = f"press({m.group(1)!r})"
    elif "Scroll down" in step_line:
        action = "scroll(-5)"
    elif (m := _CODE_JOB.search(step_line)) is not None:
        action = f"call_code_agent({m.group(1).strip()!r})"
    elif "declare it done" in step_line:
        action = "done()"
    elif "infeasible" in step_line:
        action = "fail()"
    return f"```python\n{action}\n```"
