"""One line of text per event, for the recording's TextLog."""

from __future__ import annotations

from alpha_trace.events import (ActionExecuted, Backpropagated, Event, IterationFinished, LLMCalled, NodeEvaluated,
                                NodeExpanded, NodeSelected, ObservationCaptured, ReflectionMade, RunFinished, RunStarted)

__all__ = ["event_line"]


def event_line(e: Event) -> tuple[str, str]:
    """(text, level) for one event; level is a rerun TextLogLevel name (INFO, WARN, ERROR, DEBUG)."""
    if isinstance(e, LLMCalled):
        usage = e.usage or {}
        text = (f"{e.purpose} call for {e.node} sample {e.sample}: {e.source}, "
                f"{usage.get('prompt_tokens', 0)}→{usage.get('completion_tokens', 0)} tokens")
        if e.error:
            return f"{text}; error: {e.error}", "ERROR"
        return text, "WARN" if e.source == "skipped" else "DEBUG"
    if isinstance(e, RunStarted):
        return f"run started: {e.task.get('id')} — {e.task.get('instruction', '')}", "INFO"
    if isinstance(e, ObservationCaptured):
        return f"screen of {e.node} after {len(e.prefix)} actions ({e.width}×{e.height}, {e.screenshot[:10]})", "DEBUG"
    if isinstance(e, NodeSelected):
        return f"selected {' › '.join(e.path)} (leaf {e.leaf or 'none'})", "INFO"
    if isinstance(e, NodeExpanded):
        if e.abandoned:
            return f"expansion of {e.node} abandoned: {e.reason}", "WARN"
        kids = [c.child for c in e.candidates if c.child]
        dups = sum(c.duplicate_of is not None for c in e.candidates)
        return f"expanded {e.node}: {', '.join(kids) or 'no children'}; {dups} duplicates rejected", "INFO"
    if isinstance(e, ActionExecuted):
        note = "" if e.obs_before != e.obs_after else " — the screen did not change"
        if not e.valid:
            return f"{e.node} step {e.step}: {e.action} was refused", "WARN"
        return f"{e.node} step {e.step}: {e.action}{note}", "WARN" if note else "INFO"
    if isinstance(e, NodeEvaluated):
        scores = ", ".join(f"{c} {s:+.2f}{'!' if err else ''}" for c, s, err in zip(e.children, e.scores, e.errors))
        return f"judged the children of {e.node} ({e.judge}): {scores}", "WARN" if any(e.errors) else "INFO"
    if isinstance(e, ReflectionMade):
        alerts = f"; alerts: {', '.join(e.alerts)}" if e.alerts else ""
        return f"reflection on {e.node}: {e.case}{alerts}", "WARN" if e.alerts else "INFO"
    if isinstance(e, Backpropagated):
        return f"backed up V={e.value:+.2f} from {e.node} through {len(e.updates)} nodes", "DEBUG"
    if isinstance(e, IterationFinished):
        return f"iteration {e.iteration} finished: {e.tree_size} nodes, best value {e.best_value:+.2f}", "INFO"
    if isinstance(e, RunFinished):
        level = "INFO" if e.outcome == "success" else "ERROR"
        return f"run finished: {e.outcome} ({e.stop_reason}), score {e.score}", level
    return type(e).__name__, "DEBUG"
