"""The scripted model's code agent: short programs of the simulator's shell, chosen from the job's words.

Task-agnostic like the planner: it reads the job the planner handed over (its quoted names, its verbs,
its destination), looks the names up first (``find``, ``mail find``, ``settings``), then acts on what the
lookup printed (``rename``, ``mv``, ``mail move``, ``set``), and says DONE with what the last program
printed. A lookup that finds nothing ends the job with that finding; a failed program ends it with the
error. It knows only the shell's documented commands, never a task.
"""

from __future__ import annotations

import random
import re

from alpha_trace.llm.scripted.reading import find, sections
from alpha_trace.llm.scripted.skill import Skill
from alpha_trace.llm.scripted.text import Goal, read_goal, relevance, tokens

__all__ = ["code", "read_steps"]

_STEP = re.compile(r"^### Step \d+\n(?:```[\w+-]*\n(?P<program>.*?)\n```\nexit status (?P<exit>-?\d+)[^\n]*\n"
                   r"stdout:\n(?P<out>.*?)\nstderr:\n(?P<err>.*?)(?=\n### Step |\Z)|\(no program\)\n(?P<none>.*?)"
                   r"(?=\n### Step |\Z))", re.S | re.M)
_MAIL = frozenset({"email", "mail", "messag", "inbox"})
_FILES = frozenset({"file", "folder", "document", "download", "renam", "rename"})
_SETTING = re.compile(r"^(?P<key>[\w.]+) = (?P<value>.*?)  \[(?P<app>[^:\]]+): (?P<label>[^\]]+)\]"
                      r"(?:  \(one of: (?P<choices>.*)\))?$")
_RENAME = frozenset({"renam", "rename"})
_MOVE = frozenset({"move", "put", "file"})


def read_steps(history: str) -> list[tuple[str, int | None, str, str]]:
    """(program, exit status, stdout, stderr) of each earlier step."""
    steps = []
    for m in _STEP.finditer(history.strip()):
        if m.group("none") is not None:
            steps.append(("", None, "", m.group("none").strip()))
        else:
            out = m.group("out").strip()
            steps.append((m.group("program").strip(), int(m.group("exit")), "" if out == "(empty)" else out,
                          m.group("err").strip()))
    return steps


def _q(text: str) -> str:
    return "'" + text.replace("'", "") + "'"


def _lookup(goal: Goal, words: set[str]) -> str:
    """The first program: look every quoted name up where the job's words say it lives."""
    names = [q for q in goal.quoted if q not in goal.destinations] or list(goal.quoted)
    if words & _MAIL:
        return "\n".join(f"mail find {_q(n)}" for n in names) or "mail folders"
    if words & _FILES or any("." in n for n in names):
        return "\n".join(f"find {_q(n)}" for n in names) or "ls ~"
    return "settings"


def _paths(stdout: str) -> list[str]:
    return [ln.strip() for ln in stdout.splitlines() if ln.strip().startswith("~/")]


def _act_on_files(goal: Goal, words: set[str], stdout: str) -> str | None:
    paths = _paths(stdout)
    names = [q for q in goal.quoted if q not in goal.destinations]
    exact = [p for p in paths if names and p.rsplit("/", 1)[-1] == names[0]]
    if not exact:
        return None
    if words & _RENAME and len(goal.quoted) >= 2:
        return f"rename {_q(exact[0])} {_q(goal.quoted[1])}"
    if words & _MOVE and goal.destinations:
        return f"mv {_q(exact[0])} {_q('~/' + goal.destinations[0])}"
    return f"cat {_q(exact[0])}"


def _act_on_mail(goal: Goal, stdout: str) -> str | None:
    ids = [ln.split()[0] for ln in stdout.splitlines() if ln.strip() and not ln.startswith("(")]
    if not ids or not goal.destinations:
        return None
    return f"mail move {ids[0]} {_q(goal.destinations[0])}"


def _act_on_settings(goal: Goal, stdout: str) -> str | None:
    rows = [m.groupdict() for m in map(_SETTING.match, stdout.splitlines()) if m]
    best, program = 0.0, None
    for row in rows:
        choices = [c.strip() for c in (row["choices"] or "").split(",") if c.strip()]
        scored = max(((relevance(goal, c), c) for c in choices), default=(0.0, ""))
        rel = relevance(goal, row["label"]) + scored[0]
        if row["value"] in ("true", "false") and not choices:
            value = "false" if goal.negated else "true"
        elif scored[0] > 0:
            value = scored[1]
        else:
            continue
        if rel > best and value != row["value"]:
            best, program = rel, f"set {row['key']} {_q(value)}"
            label = row["label"].lower()
            automatic = next((r for r in rows if r["value"] == "true" and "automatic" in r["label"].lower()
                              and label in r["label"].lower() and r["key"] != row["key"]), None)
            if automatic is not None:  # an automatic setting overrides a manual choice: turn it off first
                program = f"set {automatic['key']} false\n" + program
    return program if best >= 0.8 else None


def code(text: str, rng: random.Random, skill: Skill) -> str:
    """Answer a code prompt with one program or a DONE line."""
    parts = sections(text)
    goal = read_goal(find(parts, "job"))
    words = set(tokens(find(parts, "job")))
    steps = read_steps(find(parts, "programs run"))
    if not steps:
        return f"```sim-shell\n{_lookup(goal, words)}\n```"
    program, status, out, err = steps[-1]
    if status is None or status != 0:
        return f"DONE: the job could not be done: {(err or 'no program ran').splitlines()[0]}"
    if len(steps) >= 2:  # the lookup, then the change: report what the change printed
        return f"DONE: {', then '.join(ln.strip() for ln in out.splitlines() if ln.strip()) or 'the program ran'}"
    if out.startswith("(nothing named like") or out == "(no messages)":
        return f"DONE: nothing matches: {out.strip('()')}"
    action = (_act_on_mail(goal, out) if program.startswith("mail ") else
              _act_on_settings(goal, out) if program.startswith("settings") else _act_on_files(goal, words, out))
    if action is None:
        return f"DONE: found only this, and no change fits the job: {out.splitlines()[0] if out else '(nothing)'}"
    return f"```sim-shell\n{action}\n```"
