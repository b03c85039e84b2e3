"""The tree as the viewer and the explainer see it, rebuilt event by event from a trace's stream."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

from alpha_trace.actions import Action, try_parse_action
from alpha_trace.events import (ActionExecuted, Backpropagated, Event, IterationFinished, LLMCalled, NodeEvaluated,
                                NodeExpanded, NodeSelected, ObservationCaptured, ReflectionMade, RunFinished, RunStarted)

__all__ = ["ROOT", "NodeView", "Rejected", "TreeState", "parsed_action"]

ROOT = "1"
_PASSED_OVER = frozenset({LLMCalled, NodeSelected})  # they change no node


@lru_cache(maxsize=8192)
def parsed_action(text: str) -> Action | None:
    """``try_parse_action``, remembered: the same few action strings recur all over a tree."""
    return try_parse_action(text)


@dataclass(slots=True)
class NodeView:
    """One node as far as the events so far tell."""

    id: str
    parent: str | None
    depth: int
    created: int  # iteration
    actions: list[str] = field(default_factory=list)
    value: float | None = None  # V, the judge's value
    q: float | None = None
    n: int = 0
    screenshot: str | None = None  # hash of the node's last observation
    screen_time: tuple[int, int] = (0, 0)  # (iteration, seq) of that observation
    size: tuple[int, int] = (0, 0)  # width, height of the screenshot
    reason: str = ""  # the judge's reason for V
    judge_error: bool = False
    ineffective_steps: list[int] = field(default_factory=list)  # steps whose screenshot did not change
    invalid: bool = False  # an action the environment refused
    expanded: bool = False
    abandoned: bool = False  # its expansion was abandoned (a skipped call)
    discarded: bool = False  # created by an expansion that was then abandoned

    @property
    def label_action(self) -> str:
        return " ; ".join(self.actions)

    @property
    def terminal(self) -> bool:
        if not self.actions:
            return False
        parsed = parsed_action(self.actions[-1])
        return parsed.terminal if parsed is not None else self.actions[-1].startswith(("done(", "fail("))


@dataclass(frozen=True, slots=True, kw_only=True)
class Rejected:
    """A candidate φ rejected as a duplicate of an admitted sibling."""

    parent: str
    slot: int
    action: str
    duplicate_of: int  # slot of the admitted sibling
    twin: str | None  # node id of that sibling
    iteration: int

    @property
    def id(self) -> str:
        return f"{self.parent}~{self.slot}"


class TreeState:
    """Nodes, marks and run facts, updated by ``apply`` in seq order."""

    def __init__(self) -> None:
        self.nodes: dict[str, NodeView] = {}
        self.rejected: list[Rejected] = []
        self.best_path: tuple[str, ...] = ()
        self.started: RunStarted | None = None
        self.finished: RunFinished | None = None
        self.alerts: dict[str, tuple[str, ...]] = {}  # node -> alerts raised when reflecting on it
        self.iteration = 0
        self.seq = -1

    # ---- queries ------------------------------------------------------------------------
    @property
    def final_path(self) -> tuple[str, ...]:
        return tuple(self.finished.final_path) if self.finished else ()

    @property
    def accepted(self) -> str | None:
        """The accepted terminal: the final path's last node when the search stopped on acceptance."""
        f = self.finished
        if f and f.stop_reason == "accepted" and f.final_path and f.final_path[-1] in self.nodes:
            node = self.nodes[f.final_path[-1]]
            return node.id if node.terminal else None
        return None

    def parents(self) -> dict[str, str | None]:
        return {n.id: n.parent for n in self.nodes.values()}

    def created_by(self, iteration: int) -> list[NodeView]:
        return [n for n in self.nodes.values() if n.created <= iteration]

    # ---- updates ------------------------------------------------------------------------
    def _node(self, node_id: str, iteration: int) -> NodeView:
        node = self.nodes.get(node_id)
        if node is None:
            parent = node_id.rsplit(".", 1)[0] if "." in node_id else None
            depth = self.nodes[parent].depth + 1 if parent in self.nodes else node_id.count(".")
            node = self.nodes[node_id] = NodeView(id=node_id, parent=parent, depth=depth, created=iteration)
        return node

    def apply(self, event: Event) -> None:
        self.iteration, self.seq = event.iteration, event.seq
        if type(event) in _PASSED_OVER:  # most events of a trace are LLM calls
            return
        if isinstance(event, RunStarted):
            self.started = event
            self._node(ROOT, event.iteration)
        elif isinstance(event, ObservationCaptured):
            node = self._node(event.node, event.iteration)
            node.screenshot, node.screen_time = event.screenshot, (event.iteration, event.seq)
            node.size = (event.width, event.height)
        elif isinstance(event, NodeExpanded):
            self._expanded(event)
        elif isinstance(event, ActionExecuted):
            node = self._node(event.node, event.iteration)
            node.actions.append(event.action)
            node.invalid = node.invalid or not event.valid
            if event.obs_before and event.obs_before == event.obs_after:
                node.ineffective_steps.append(event.step)
        elif isinstance(event, NodeEvaluated):
            for i, (child, score) in enumerate(zip(event.children, event.scores)):
                node = self._node(child, event.iteration)
                node.value = node.q = float(score)
                node.n = 1
                node.reason = event.reasons[i] if i < len(event.reasons) else ""
                node.judge_error = bool(event.errors[i]) if i < len(event.errors) else False
        elif isinstance(event, Backpropagated):
            for u in event.updates:
                node = self._node(u.node, event.iteration)
                node.q, node.n = float(u.q_after), int(u.n_after)
        elif isinstance(event, ReflectionMade):
            if event.alerts:
                self.alerts[event.node] = tuple(event.alerts)
        elif isinstance(event, IterationFinished):
            self.best_path = tuple(event.best_path)
        elif isinstance(event, RunFinished):
            self.finished = event
            self.best_path = tuple(event.final_path) or self.best_path

    def _expanded(self, event: NodeExpanded) -> None:
        parent = self._node(event.node, event.iteration)
        if event.abandoned:
            parent.abandoned = True
            for node in self.nodes.values():
                if node.parent == parent.id:
                    node.discarded = True
            return
        parent.expanded = True
        slots = {c.slot: c.child for c in event.candidates}
        for c in event.candidates:
            if c.child is not None:
                child = self._node(c.child, event.iteration)
                child.parent, child.depth, child.created = parent.id, parent.depth + 1, event.iteration
            elif c.duplicate_of is not None:
                self.rejected.append(Rejected(parent=parent.id, slot=c.slot, action=c.action,
                                              duplicate_of=c.duplicate_of, twin=slots.get(c.duplicate_of),
                                              iteration=event.iteration))
