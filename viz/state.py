"""The tree as the viewer and the explainer see it, rebuilt event by event from a trace's stream."""

from __future__ import annotations

from dataclasses import dataclass, field
from itertools import islice

from alpha_trace.events import (ActionExecuted, Event, LLMCalled, NodeEvaluated, NodeExpanded, NodeSelected,
                                ObservationCaptured, ReflectionMade, RunFinished, RunStarted)
from alpha_trace.reducer import NodeFacts, TreeReducer, parsed_action
from alpha_trace.tree import ROOT_ID

__all__ = ["ROOT", "NodeView", "Rejected", "TreeState", "parsed_action"]

ROOT = ROOT_ID
_PASSED_OVER = frozenset({LLMCalled, NodeSelected})  # they change no node


@dataclass(slots=True)
class NodeView(NodeFacts):
    """One node as far as the events so far tell: the tree reducer's facts (parent, depth, actions,
    V, Q, N, Q_max, the expanded, abandoned, discarded and terminal flags) and what the viewer shows besides."""

    screenshot: str | None = None  # hash of the node's last observation
    screen_time: tuple[int, int] = (0, 0)  # (iteration, seq) of that observation
    size: tuple[int, int] = (0, 0)  # width, height of the screenshot
    reason: str = ""  # the judge's reason for V
    judge_error: bool = False
    ineffective_steps: list[int] = field(default_factory=list)  # steps whose screenshot did not change
    invalid: bool = False  # an action the environment refused

    @property
    def label_action(self) -> str:
        return " ; ".join(self.actions)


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
    """Nodes, marks and run facts, updated by ``apply`` in seq order; the tree itself is the tree
    reducer's (``alpha_trace.reducer``), this adds what the viewer shows besides."""

    def __init__(self) -> None:
        self._tree = TreeReducer(NodeView)
        self.nodes: dict[str, NodeView] = self._tree.nodes  # type: ignore[assignment]  # NodeView is the node type
        self.rejected: list[Rejected] = []
        self.started: RunStarted | None = None
        self.alerts: dict[str, tuple[str, ...]] = {}  # node -> alerts raised when reflecting on it
        self.iteration = 0
        self.seq = -1
        self._index: dict[str, int] = {}

    # ---- queries ------------------------------------------------------------------------
    @property
    def finished(self) -> RunFinished | None:
        return self._tree.finished

    @property
    def best_path(self) -> tuple[str, ...]:
        """The final path once the run finished with one, else the last finished iteration's best path."""
        return self._tree.final_path or self._tree.best_path

    @property
    def final_path(self) -> tuple[str, ...]:
        return self._tree.final_path

    @property
    def accepted(self) -> str | None:
        """The accepted terminal: the final path's last node when the search stopped on acceptance."""
        f = self.finished
        if f and f.stop_reason == "accepted" and f.final_path and f.final_path[-1] in self.nodes:
            node = self.nodes[f.final_path[-1]]
            return node.id if node.terminal else None
        return None

    def indexes(self) -> dict[str, int]:
        """node id -> its index on the viewer's ``node`` timeline: the root 1, then in the order the tree
        made them. Kept as the tree grows (nodes are only ever added, at the end), so asking after
        every expansion costs the new nodes, not the tree; the caller must not change it."""
        index, new = self._index, len(self.nodes) - len(self._index)
        if new > 0:
            for node_id in reversed(list(islice(reversed(self.nodes), new))):
                index[node_id] = len(index) + 1
        return index

    def parents(self) -> dict[str, str | None]:
        return {n.id: n.parent for n in self.nodes.values()}

    def created_by(self, iteration: int) -> list[NodeView]:
        return [n for n in self.nodes.values() if n.created <= iteration]

    # ---- updates ------------------------------------------------------------------------
    def apply(self, event: Event) -> None:
        self.iteration, self.seq = event.iteration, event.seq
        kind = type(event)
        if kind in _PASSED_OVER:  # most events of a trace are LLM calls
            return
        self._tree.apply(event)
        if kind is RunStarted:
            self.started = event
        elif kind is ObservationCaptured:
            node = self.nodes[event.node]
            node.screenshot, node.screen_time = event.screenshot, (event.iteration, event.seq)
            node.size = (event.width, event.height)
        elif kind is NodeExpanded:
            self._rejected(event)
        elif kind is ActionExecuted:
            node = self.nodes[event.node]
            node.invalid = node.invalid or not event.valid
            # a code-agent run may change what the screen does not show: code_no_change judges it instead
            if event.obs_before and event.obs_before == event.obs_after and "code_agent" not in event.info:
                node.ineffective_steps.append(event.step)
        elif kind is NodeEvaluated:
            for i, child in enumerate(event.children[:len(event.scores)]):
                node = self.nodes[child]
                node.reason = event.reasons[i] if i < len(event.reasons) else ""
                node.judge_error = bool(event.errors[i]) if i < len(event.errors) else False
        elif kind is ReflectionMade:
            if event.alerts:
                self.alerts[event.node] = tuple(event.alerts)

    def _rejected(self, event: NodeExpanded) -> None:
        if event.abandoned:
            return
        slots = {c.slot: c.child for c in event.candidates}
        for c in event.candidates:
            if c.child is None and c.duplicate_of is not None:
                self.rejected.append(Rejected(parent=event.node, slot=c.slot, action=c.action,
                                              duplicate_of=c.duplicate_of, twin=slots.get(c.duplicate_of),
                                              iteration=event.iteration))
