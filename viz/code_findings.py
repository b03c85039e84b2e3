"""The explainer's code-agent detector: programs that failed, runs that spent their step or error budget,
and runs that changed nothing."""

from __future__ import annotations

from collections.abc import Sequence

from alpha_trace.events import CodeExecuted, Event
from viz.state import TreeState

__all__ = ["code_agent_findings", "CODE_FINDING_KINDS"]

Found = tuple[str, tuple[str, ...], str]  # (kind, nodes, detail): viz.findings makes each a Finding

CODE_FINDING_KINDS = ("code_error", "code_budget", "code_no_change")
_SHOWN = 6


def _runs(events: Sequence[Event]) -> dict[str, list[CodeExecuted]]:
    runs: dict[str, list[CodeExecuted]] = {}
    for e in events:
        if isinstance(e, CodeExecuted):
            runs.setdefault(e.node, []).append(e)
    return runs


def _list(items: list[str]) -> str:
    return "; ".join(items[:_SHOWN]) + (f" and {len(items) - _SHOWN} more" if len(items) > _SHOWN else "")


def code_agent_findings(state: TreeState, events: Sequence[Event]) -> list[Found]:
    out: list[Found] = []
    runs = _runs(events)
    failed = [(node, s) for node, steps in runs.items() for s in steps if s.program and s.exit_status != 0]
    if failed:
        out.append(("code_error", tuple(dict.fromkeys(n for n, _s in failed)), (
            f"{len(failed)} program(s) of the code agent failed: " + _list(
                [f"{n} step {s.step} exit {s.exit_status}{f' ({s.limit} limit)' if s.limit else ''}: "
                 f"{(s.stderr.strip().splitlines() or ['no error text'])[0][:100]}" for n, s in failed]))))
    spent = [(node, steps[-1].stop) for node, steps in runs.items() if steps[-1].stop in ("max_code_steps", "errors")]
    if spent:
        out.append(("code_budget", tuple(n for n, _s in spent), (
            "the code agent stopped before saying done: " + _list(
                [f"{n} ({'max_code_steps reached' if why == 'max_code_steps' else 'too many failed programs'})"
                 for n, why in spent]))))
    idle = [node for node, steps in runs.items() if not any(_changed(s) for s in steps)]
    if idle:
        out.append(("code_no_change", tuple(idle), (
            f"the code agent changed nothing at {_list(idle)} (no program changed the environment's state)")))
    return out


def _changed(step: CodeExecuted) -> bool:
    """A step changed something: its environment says so, or (where it cannot tell) the screen moved."""
    if not step.program:
        return False
    if step.changed is not None:
        return step.changed
    return step.obs_after != step.obs_before
