"""The node panel's code-agent section: each program a ``call_code_agent`` node ran, with its exit status,
outputs, cuts and the run's stop, as markdown."""

from __future__ import annotations

from collections.abc import Sequence

from alpha_trace.events import CodeExecuted
from viz.documents import fenced

__all__ = ["code_section", "SHOWN_CHARS"]

SHOWN_CHARS = 4000  # of each output in the panel (the trace keeps what the run recorded; `table code` shows it)


def _shown(text: str) -> str:
    if len(text) <= SHOWN_CHARS:
        return text
    return text[:SHOWN_CHARS] + f"\n[... {len(text) - SHOWN_CHARS} more characters in the trace: alpha-trace table code]"


def code_section(steps: Sequence[CodeExecuted]) -> str:
    """The section for one node's code-agent steps ("" for a node that ran none)."""
    if not steps:
        return ""
    last = steps[-1]
    ran = sum(1 for s in steps if s.program)
    stop = {"done": "it said done", "errors": "too many failed programs", "max_code_steps": "max_code_steps reached"}
    lines = [f"## Code agent: {ran} program(s) in {len(steps)} step(s), stopped: {stop.get(last.stop, last.stop or '—')}"]
    if last.summary:
        lines += ["", f"reported: {last.summary}"]
    for s in steps:
        lines += ["", f"### step {s.step}" + ("" if s.program else " (no program)")]
        if not s.program:
            lines.append(s.stderr or "the answer only said done")
            continue
        flags = [f for f, on in ((f"{s.limit} limit", bool(s.limit)), ("stdout cut", s.stdout_cut),
                                 ("stderr cut", s.stderr_cut), ("changed nothing", s.changed is False)) if on]
        lines += [fenced(s.program, s.language or "text"),
                  f"exit status **{s.exit_status}**" + (f" — {', '.join(flags)}" if flags else "")]
        if s.stdout:
            lines += ["stdout:", fenced(_shown(s.stdout))]
        if s.stderr:
            lines += ["stderr:", fenced(_shown(s.stderr))]
    return "\n".join(lines)
