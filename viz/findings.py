"""The explainer's detectors: each reads the rebuilt tree (and the events) and names the nodes at fault."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

from alpha_trace.actions import same_function
from alpha_trace.events import CodeExecuted, Event, LLMCalled, NodeExpanded
from viz.code_findings import CODE_FINDING_KINDS, code_agent_findings
from viz.state import ROOT, NodeView, TreeState

__all__ = ["Finding", "HIGH_VALUE", "MAX_LISTED", "FINDING_KINDS", "DETECTORS", "detect", "read_by_detectors"]

_same_function = lru_cache(maxsize=65536)(same_function)  # each parses both actions; trees repeat them
HIGH_VALUE = 0.5  # a judge value at or above this is "scored high"
MAX_LISTED = 8  # nodes named in a detail line before "and N more"


@dataclass(frozen=True, slots=True, kw_only=True)
class Finding:
    """One thing that went wrong or cost too much, and the nodes where it shows."""

    kind: str
    nodes: tuple[str, ...]
    detail: str

    def to_dict(self) -> dict[str, Any]:
        return {"kind": self.kind, "nodes": list(self.nodes), "detail": self.detail}


def _n(count: int, noun: str, plural: str | None = None) -> str:
    """"1 node", "3 nodes"."""
    return f"{count} {noun if count == 1 else plural or noun + 's'}"


def _names(nodes: Sequence[str]) -> str:
    shown = ", ".join(nodes[:MAX_LISTED])
    return shown + (f" and {len(nodes) - MAX_LISTED} more" if len(nodes) > MAX_LISTED else "")


def _act(node: NodeView) -> str:
    return node.label_action or "(no action)"


def _on_and_off_path(kind: str, nodes: list[NodeView], path: set[str], on: Callable[[NodeView], str],
                     off: Callable[[int], str]) -> list[Finding]:
    """One finding per node on the final path, and one for all the others."""
    out = [Finding(kind=kind, nodes=(n.id,), detail=on(n)) for n in nodes if n.id in path]
    rest = [n.id for n in nodes if n.id not in path]
    if rest:
        out.append(Finding(kind=kind, nodes=tuple(rest), detail=f"{off(len(rest))}: {_names(rest)}"))
    return out


# ---- detectors ----------------------------------------------------------------------
def judge_disagreement(state: TreeState, events: Sequence[Event]) -> list[Finding]:
    f = state.finished
    if f is None or not f.final_path or f.final_path[-1] not in state.nodes:
        return []
    last = state.nodes[f.final_path[-1]]
    v = last.value
    if v is None:
        return []
    if f.outcome == "failure" and v >= HIGH_VALUE:
        return [Finding(kind="judge_overrated", nodes=(last.id,),
                        detail=f"the judge scored {last.id} ({_act(last)}) {v:+.2f} but the evaluator failed the "
                               f"final path that ends there (score {f.score})")]
    if f.outcome == "success" and v < HIGH_VALUE:
        low = [n for n in f.final_path[1:] if state.nodes.get(n) and (state.nodes[n].value or 0.0) < HIGH_VALUE]
        return [Finding(kind="judge_underrated", nodes=(last.id, *[n for n in low if n != last.id]),
                        detail=f"the evaluator passed the final path but the judge scored its end {last.id} "
                               f"({_act(last)}) only {v:+.2f}")]
    return []


def ineffective_actions(state: TreeState, events: Sequence[Event]) -> list[Finding]:
    nodes = [n for n in state.nodes.values() if n.ineffective_steps and not n.terminal]
    return _on_and_off_path("ineffective_action", nodes, set(state.final_path),
                            lambda n: f"{_act(n)} at {n.id} (final path) left the screenshot unchanged",
                            lambda k: f"the action left the screenshot unchanged at {_n(k, 'other node')}")


def _same(a: NodeView, b: NodeView, px: int) -> bool:
    """Two chunks that do the same thing (φ within the run's dedup tolerance)."""
    return (len(a.actions) == len(b.actions) and bool(a.actions)
            and all(x == y or _same_function(x, y, px) for x, y in zip(a.actions, b.actions)))


def repeats_and_loops(state: TreeState, events: Sequence[Event]) -> list[Finding]:
    """The same action done again along a path, and a screen that returns to an earlier state of its path
    (two or more steps back: one step back is an ineffective action)."""
    px = int(state.started.config.get("dedup_px", 10)) if state.started else 10
    path = state.final_path
    on_path = set(path)
    out: list[Finding] = []
    # on the final path: every group of steps doing the same thing, adjacent or apart
    steps = [state.nodes[n] for n in path[1:] if n in state.nodes and not state.nodes[n].terminal]
    grouped: set[str] = set()
    for i, node in enumerate(steps):
        if node.id in grouped:
            continue
        same = [node.id] + [m.id for m in steps[i + 1:] if m.id not in grouped and _same(node, m, px)]
        if len(same) > 1:
            grouped.update(same)
            out.append(Finding(kind="repeated_action", nodes=tuple(same),
                               detail=f"the final path does {_act(node)} {len(same)} times: {_names(same)}"))
    # elsewhere: a node repeating its parent's action
    rest = [n.id for n in state.nodes.values() if n.id not in on_path and n.parent in state.nodes
            and not n.terminal and _same(n, state.nodes[n.parent], px)]
    if rest:
        out.append(Finding(kind="repeated_action", nodes=tuple(rest),
                           detail=f"the parent's action was repeated at {_n(len(rest), 'other node')}: {_names(rest)}"))
    loops: list[NodeView] = []
    back: dict[str, str] = {}
    seen: dict[str, dict[str, str]] = {}  # node -> screenshot -> the first ancestor that showed it
    for node in sorted(state.nodes.values(), key=lambda n: n.depth):
        parent = state.nodes.get(node.parent) if node.parent else None
        history = dict(seen.get(parent.id, {})) if parent is not None else {}
        if parent is not None:
            shot = node.screenshot
            if shot and shot != parent.screenshot and shot in history:
                loops.append(node)
                back[node.id] = history[shot]
            if parent.screenshot:
                history.setdefault(parent.screenshot, parent.id)
        seen[node.id] = history
    out += _on_and_off_path("loop", loops, on_path,
                            lambda n: f"{n.id} ({_act(n)}) returns to the screen of its ancestor {back[n.id]} "
                                      f"(final path)",
                            lambda k: f"the screen returned to one seen earlier on the path at {_n(k, 'other node')}")
    return out


def shallow_search(state: TreeState, events: Sequence[Event]) -> list[Finding]:
    f, s = state.finished, state.started
    if f is None or s is None or f.outcome == "success":
        return []
    expected = s.task.get("expected_steps")
    if not isinstance(expected, int) or expected <= 0:
        return []
    deepest = max((n.depth for n in state.nodes.values()), default=0)
    if deepest >= expected:
        return []
    tips = sorted(n.id for n in state.nodes.values() if n.depth == deepest)
    return [Finding(kind="shallow_search", nodes=tuple(tips),
                    detail=f"the search stopped ({f.stop_reason}) at depth {deepest}, short of the task's "
                           f"{expected} expected steps; deepest: {_names(tips)}")]


def no_accepted_terminal(state: TreeState, events: Sequence[Event]) -> list[Finding]:
    """A failed run that stopped without accepting a terminal: which done()/fail() came closest, if any."""
    f, s = state.finished, state.started
    if f is None or f.outcome != "failure" or f.stop_reason in ("accepted", "error"):
        return []
    accept = s.config.get("accept", 0.9) if s is not None else 0.9
    terminals = sorted((n for n in state.nodes.values() if n.terminal and n.value is not None),
                       key=lambda n: (-(n.value or 0.0), n.id))
    if not terminals:
        end = f.final_path[-1] if f.final_path else ROOT
        return [Finding(kind="no_accepted_terminal", nodes=(end,),
                        detail=f"the search stopped ({f.stop_reason}) before any done() or fail() was proposed; "
                               f"the final path ends at the non-terminal {end}")]
    best = terminals[:3]
    shown = ", ".join(f"{n.id} {_act(n)} {n.value:+.2f}" for n in best)
    return [Finding(kind="no_accepted_terminal", nodes=tuple(n.id for n in best),
                    detail=f"the search stopped ({f.stop_reason}) with no terminal at the accept value {accept}; "
                           f"the best: {shown}")]


def alerts(state: TreeState, events: Sequence[Event]) -> list[Finding]:
    by_alert: dict[str, list[str]] = {}
    for node, raised in state.alerts.items():
        for alert in raised:
            by_alert.setdefault(alert, []).append(node)
    return [Finding(kind="alert", nodes=tuple(nodes), detail=f"reflection raised the {alert} alert at {_names(nodes)}")
            for alert, nodes in by_alert.items()]


def duplicate_expansions(state: TreeState, events: Sequence[Event]) -> list[Finding]:
    heavy: list[tuple[str, int, int]] = []
    for e in events:
        if isinstance(e, NodeExpanded) and e.candidates:
            dup = sum(c.duplicate_of is not None for c in e.candidates)
            if dup * 2 >= len(e.candidates) and dup:
                heavy.append((e.node, dup, len(e.candidates)))
    if not heavy:
        return []
    nodes = tuple(h[0] for h in heavy)
    rejected = sum(h[1] for h in heavy)
    proposed = sum(h[2] for h in heavy)
    return [Finding(kind="mostly_duplicates", nodes=nodes,
                    detail=f"{_n(len(heavy), 'expansion')} had at least half their candidates rejected as duplicates "
                           f"({rejected} of {proposed}): {_names(nodes)}")]


def replay_coverage(state: TreeState, events: Sequence[Event]) -> list[Finding]:
    """Calls a replay could not serve from its cache (answered live or skipped) and abandoned expansions."""
    replay = _is_replay(state)
    live: dict[str, int] = {}
    skipped: dict[str, int] = {}
    for e in events:
        if isinstance(e, LLMCalled):
            if e.source == "skipped":
                skipped[e.node] = skipped.get(e.node, 0) + 1
            elif e.source == "live" and replay:
                live[e.node] = live.get(e.node, 0) + 1
    out = []
    if live:
        nodes = tuple(live)
        out.append(Finding(kind="cache_miss", nodes=nodes,
                           detail=f"{_n(sum(live.values()), 'call')} of this replay missed the cache and were answered "
                                  f"live, at {_names(nodes)}"))
    if skipped:
        nodes = tuple(skipped)
        out.append(Finding(kind="skipped_call", nodes=nodes,
                           detail=f"{_n(sum(skipped.values()), 'call')} skipped, at {_names(nodes)}"))
    for e in events:
        if isinstance(e, NodeExpanded) and e.abandoned:
            out.append(Finding(kind="abandoned", nodes=(e.node,),
                               detail=f"the expansion of {e.node} was abandoned: {e.reason or 'a call was skipped'}"))
    return out


def errors(state: TreeState, events: Sequence[Event]) -> list[Finding]:
    """Invalid actions, unparseable judge answers and failed calls."""
    out = []
    invalid = tuple(n.id for n in state.nodes.values() if n.invalid)
    if invalid:
        out.append(Finding(kind="invalid_action", nodes=invalid,
                           detail=f"the environment refused the action of {_names(invalid)}"))
    unparsed = tuple(n.id for n in state.nodes.values() if n.judge_error)
    if unparsed:
        out.append(Finding(kind="judge_error", nodes=unparsed,
                           detail=f"the judge's answer did not parse (scored 0.0) for {_names(unparsed)}"))
    failed = tuple(dict.fromkeys(e.node for e in events if isinstance(e, LLMCalled) and e.error))
    if failed:
        out.append(Finding(kind="llm_error", nodes=failed, detail=f"calls failed at {_names(failed)}"))
    f = state.finished
    if f is not None and f.outcome == "error":
        out.append(Finding(kind="run_error", nodes=(ROOT,),
                           detail=f"the run ended in an error: {f.error_detail or f.error}"))
    return out


def code_agent(state: TreeState, events: Sequence[Event]) -> list[Finding]:
    """Failed programs, a spent step or error budget, and code-agent runs that changed nothing."""
    return [Finding(kind=k, nodes=n, detail=d) for k, n, d in code_agent_findings(state, events)]


DETECTORS: tuple[Callable[[TreeState, Sequence[Event]], list[Finding]], ...] = (
    errors, judge_disagreement, no_accepted_terminal, ineffective_actions, repeats_and_loops, shallow_search, alerts,
    duplicate_expansions, replay_coverage, code_agent)
FINDING_KINDS = ("run_error", "invalid_action", "judge_error", "llm_error", "judge_overrated", "judge_underrated",
                 "no_accepted_terminal", "ineffective_action", "repeated_action", "loop", "shallow_search", "alert",
                 "mostly_duplicates", "cache_miss", "skipped_call", "abandoned", *CODE_FINDING_KINDS)


def detect(state: TreeState, events: Sequence[Event]) -> tuple[Finding, ...]:
    """Every detector's findings, in DETECTORS order."""
    return tuple(f for d in DETECTORS for f in d(state, events))


def _is_replay(state: TreeState) -> bool:
    return bool(state.started and state.started.options.get("replay_of"))


def read_by_detectors(event: Event, state: TreeState) -> bool:
    """Whether any detector reads ``event`` beyond the tree state (``state``: the run's, its RunStarted
    applied): an expansion, a code-agent step, and a call that failed, was skipped, or was answered live
    in a replay. Every other event shows in the findings only through the state, so ``detect(state,
    [e for e in events if read_by_detectors(e, state)])`` is ``detect(state, events)``: a logger
    explaining a run at its end keeps only these, not the thousands of calls with their prompts
    (tests/viz/test_findings_events.py)."""
    kind = type(event)
    if kind is LLMCalled:
        return event.error is not None or event.source == "skipped" or (event.source == "live" and _is_replay(state))
    return kind is NodeExpanded or kind is CodeExecuted
