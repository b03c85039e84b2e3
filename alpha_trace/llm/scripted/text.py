"""Reading text as the scripted model does: tokens, crude stems, the instruction's targets, relevance."""

from __future__ import annotations

import functools
import math
import re
from dataclasses import dataclass

from alpha_trace.a11y import A11yNode

__all__ = ["tokens", "stem", "Goal", "read_goal", "focus", "relevance", "realised", "completion"]

_STOP = frozenset("""a an the to of in on for and or my me i you can could please help make set when look stuff up it
is be with as at by from this that into so all any your its do get want would like need now then there their them
main new current using use via just also should must will which what where how our we us named called but other
""".split())
_WORD = re.compile(r"[a-z0-9]+(?:[.\-_][a-z0-9]+)*")
_QUOTED = re.compile(r"'([^']+)'|\"([^\"]+)\"")
_NEGATIONS = ("disable", "turn off", "uncheck", "switch off", "deselect", "stop")
_REMOVALS = ("delete", "remove", "trash", "discard")
ON_STATES = frozenset({"checked", "selected", "on", "pressed"})
# Roles whose on-state is a setting; a selected list item or tab is only where the pointer went.
_SETTING_ROLES = frozenset({"check-box", "toggle-button", "radio-button", "switch", "menu-item"})
_ON_WORDS = frozenset({"on", "enabled", "yes", "true", "active", "default"})
_OFF_WORDS = frozenset({"off", "disabled", "no", "false", "inactive"})


def stem(word: str) -> str:
    for suffix in ("ing", "ed", "es", "s"):
        if len(word) > len(suffix) + 3 and word.endswith(suffix):
            return word[: -len(suffix)]
    return word


@functools.lru_cache(maxsize=1 << 16)
def tokens(text: str) -> tuple[str, ...]:
    """Lower-case content words, stemmed; dotted names such as report.txt stay whole (cached: the
    same element names recur in every prompt)."""
    return tuple(stem(word) for word in _WORD.findall(text.lower()) if word not in _STOP)


@dataclass(frozen=True, slots=True, kw_only=True)
class Goal:
    """What the model takes the instruction to ask for."""

    words: frozenset[str]  # stemmed content words
    specific: frozenset[str]  # stemmed names, numbers and quoted words: they weigh double
    quoted: tuple[str, ...]  # exact texts to type or find
    names: tuple[str, ...]  # capitalised names as written (Tokyo, Bing): worth typing into a search box
    negated: bool  # the instruction asks to turn something off
    removal: bool  # the instruction asks to delete something


def read_goal(instruction: str) -> Goal:
    quoted = tuple(a or b for a, b in _QUOTED.findall(instruction))
    specific: set[str] = set()
    names: list[str] = []
    for q in quoted:
        specific.update(tokens(q))
    for i, raw in enumerate(re.findall(r"[A-Za-z0-9][\w.\-]*", _QUOTED.sub(" ", instruction))):
        if (raw[0].isupper() and i > 0 and raw not in ("I",)) or raw[0].isdigit():
            specific.update(tokens(raw))
            if raw[0].isupper():
                names.append(raw.rstrip(".,;:!?"))
    low = instruction.lower()
    return Goal(words=frozenset(tokens(_QUOTED.sub(" ", instruction))) | frozenset(specific),
                specific=frozenset(specific), quoted=quoted, names=tuple(names),
                negated=any(n in low for n in _NEGATIONS), removal=any(r in low for r in _REMOVALS))


def focus(goal: Goal, nodes: list[A11yNode]) -> Goal:
    """The goal without the words that name the application in use (its window titles): being in
    VLC is the context of 'stop VLC from ...', not its target."""
    bars = [n for n in nodes if n.role == "panel" and any(w in n.name.lower() for w in ("taskbar", "dock", "launcher"))]
    in_bar = lambda n: any(b.x <= n.x and n.y >= b.y and n.x + n.w <= b.x + b.w and n.y + n.h <= b.y + b.h for b in bars)
    context = {t for n in nodes if n.role in ("window", "title-bar") or (n.role == "toggle-button" and in_bar(n))
               for t in tokens(n.name)}
    words, specific = goal.words - context, goal.specific - context
    if not words:
        return goal
    return Goal(words=words, specific=specific, quoted=goal.quoted, names=tuple(
        n for n in goal.names if not set(tokens(n)) & context), negated=goal.negated, removal=goal.removal)


@functools.lru_cache(maxsize=1 << 16)
def relevance(goal: Goal, text: str) -> float:
    """Weighted overlap of the goal's words with a text, damped by the text's length."""
    toks = tokens(text)
    if not toks:
        return 0.0
    hit = 0.0
    for t in set(toks):
        if t in goal.specific:
            hit += 2.0
        elif t in goal.words:
            hit += 1.0
    low = text.lower()
    for q in goal.quoted:
        if q.lower() == low.strip():
            hit += 2.0
    return hit / math.sqrt(len(toks))


def realised(goal: Goal, target: str, nodes: list[A11yNode]) -> bool:
    """Whether one target of the goal shows as done on screen."""
    matches = [n for n in nodes if target in tokens(n.name) or target in tokens(n.value)
               or (target.lower() in n.value.lower() and len(target) > 3)]
    for n in matches:
        status = set(_WORD.findall(n.name.split(":", 1)[1].lower())) if ":" in n.name else set()
        if status & (_OFF_WORDS if goal.negated else _ON_WORDS):
            return True  # a status line such as "Sprinkler: on"
        on = bool(ON_STATES & set(n.states)) and n.role in _SETTING_ROLES
        if goal.negated:
            if n.role in _SETTING_ROLES and not on:
                return True
            continue
        if on or (n.role in ("combo-box", "spin-button", "slider") and target in tokens(n.value)):
            return True
        # typed text counts only where the user quoted it: a name typed into a search box sets nothing
        if n.role in ("text-field", "cell", "table-cell") and any(target in tokens(q) for q in goal.quoted) \
                and target in tokens(n.value):
            return True
    return False


def completion(goal: Goal, nodes: list[A11yNode]) -> float:
    """The fraction of the goal's targets realised on screen, halved while a dialog is open."""
    targets = sorted(goal.specific) if goal.specific else sorted(goal.words)
    if not targets:
        return 0.0
    done = sum(1 for t in targets if realised(goal, t, nodes))
    c = done / len(targets)
    if any(n.role in ("dialog", "alert") for n in nodes):
        c *= 0.5
    return c
