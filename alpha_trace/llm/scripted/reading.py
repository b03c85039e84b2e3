"""Reading the search's prompts back into parts, as a model reads its context."""

from __future__ import annotations

import re

from alpha_trace.llm.types import LLMRequest

__all__ = ["user_text", "sections", "history_actions", "candidate_blocks"]


def user_text(request: LLMRequest) -> str:
    parts = []
    for m in request.messages:
        if m.get("role") == "user":
            parts.extend(p["text"] for p in m["content"] if p.get("type") == "text")
    return "\n".join(parts)


def sections(text: str, level: str = "## ") -> dict[str, str]:
    """Map each markdown heading of the given level (lower-cased, first words) to its body."""
    out: dict[str, str] = {}
    current, body = "", []
    for line in text.splitlines():
        if line.startswith(level) and not line.startswith(level + "#"):
            if current:
                out[current] = "\n".join(body).strip()
            current, body = line[len(level):].strip().lower(), []
        else:
            body.append(line)
    if current:
        out[current] = "\n".join(body).strip()
    return out


def find(sections_: dict[str, str], prefix: str) -> str:
    for key, value in sections_.items():
        if key.startswith(prefix):
            return value
    return ""


_STEP = re.compile(r"^\s*\d+\.\s*(.*?)(?:\s\[([^\]]*)\])?\s*->\s*(.*)$")


def history_actions(history: str) -> list[tuple[str, str, str]]:
    """(actions, effect, intent) per step of a 'Steps taken so far' section."""
    out = []
    for line in history.splitlines():
        m = _STEP.match(line)
        if m:
            out.append((m.group(1), m.group(3), m.group(2) or ""))
    return out


def candidate_blocks(text: str) -> list[dict[str, str]]:
    """Each '### Candidate n' block of a judge prompt: actions, changes, final elements."""
    blocks = re.split(r"^### Candidate \d+\s*$", text, flags=re.M)[1:]
    out = []
    for block in blocks:
        actions = re.search(r"^Actions:\s*(.*)$", block, re.M)
        changes = re.search(r"^Changes reported:\s*\n(.*?)^Final screen elements:", block, re.M | re.S)
        after = re.search(r"^Final screen elements:\s*\n(.*)$", block, re.M | re.S)
        out.append({
            "actions": actions.group(1).strip() if actions else "",
            "changes": changes.group(1).strip() if changes else "",
            "after": after.group(1).strip() if after else "",
        })
    return out
