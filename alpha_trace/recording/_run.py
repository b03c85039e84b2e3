"""The run's side of a recording: the start, seq and iteration numbers, slots merged in slot order, the
tree-search facts (selection, expansion, judging, backup, reflection), iterations and the end."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import asdict, dataclass, field, is_dataclass
from typing import Any

from alpha_trace import __version__
from alpha_trace.env import TaskSpec
from alpha_trace.errors import ConfigError
from alpha_trace.events import (Backpropagated, Candidate, Event, IterationFinished, NodeEvaluated, NodeExpanded,
                                NodeSelected, NodeUpdate, ReflectionMade, RunFinished, RunStarted, SelectionStep)
from alpha_trace.facts import CallTotals
from alpha_trace.recording._writes import RecordingFinishedError, Slot, UnknownNodeError, Writes
from alpha_trace.sink import EventSink
from alpha_trace.tree import ROOT_ID

__all__ = ["RunLog", "RECORDED_WITH", "OUTCOMES", "own_agent_run"]

RECORDED_WITH = "record"  # RunStarted.options["recorded_with"] of a trace written by an agent of one's own
OUTCOMES = ("success", "failure", "error", "unknown")


def own_agent_run(started: RunStarted) -> bool:
    """Whether a trace's RunStarted was written by an agent of one's own (not the built-in search)."""
    return started.options.get("recorded_with") == RECORDED_WITH


@dataclass(slots=True)
class _Node:
    parent: str | None
    prefix: tuple[str, ...]
    children: list[str] = field(default_factory=list)
    screenshot: str = ""


def _task(task: TaskSpec | Mapping[str, Any] | str) -> dict[str, Any]:
    if isinstance(task, str):
        task = TaskSpec(id=task, instruction="", environment="own", domain="own")
    if is_dataclass(task) and not isinstance(task, type):
        return asdict(task)
    if isinstance(task, Mapping) and "id" in task:
        data = dict(task)
        for key, default in (("instruction", ""), ("environment", "own"), ("domain", "own")):
            data.setdefault(key, default)
        return data
    raise ConfigError("task", task, "a TaskSpec, a dict with at least 'id', or a task id")


class RunLog(Writes):
    """Numbers and hands on every event of one run; the tree-search facts, one event each (``Recording``
    adds the agent-level calls on top). Thread-safe; a ``Slot`` keeps a parallel branch's events in order."""

    sink: EventSink
    task: dict[str, Any]
    totals: CallTotals
    finished: bool

    def _start(self, sink: EventSink, *, task: TaskSpec | Mapping[str, Any] | str, config: Mapping[str, Any] | None,
               options: dict[str, Any], seed: int, run_id: str, versions: Mapping[str, str] | None,
               on_secret: Callable[[str], None] | None, clock: Callable[[], float],
               code_surface: Mapping[str, Any] | None = None) -> None:
        self.sink, self._on_secret, self._clock = sink, on_secret, clock
        self._t0 = clock()
        self._lock = threading.RLock()
        self._seq = self._iteration = self._abandoned = 0
        self._images: set[str] = set()
        self._nodes: dict[str, _Node] = {ROOT_ID: _Node(parent=None, prefix=())}
        self.finished = False
        self.totals = CallTotals()
        self.task = _task(task)
        self.emit(RunStarted, run_id=run_id, task=self.task, config=dict(config or {}), options=options,
                  seed=int(seed), versions={"alpha_trace": __version__, **(versions or {})},
                  code_surface=dict(code_surface or {}))

    # every event and image -----------------------------------------------------------------
    def emit(self, kind: type[Event], **fields: Any) -> Event:
        with self._lock:
            if self.finished:
                raise RecordingFinishedError(kind.__name__)
            event = kind(seq=self._seq, iteration=self._iteration, **fields)
            self._seq += 1
            self.sink.emit(event)
            return event

    def image(self, digest: str, data: bytes, media_type: str = "image/png") -> None:
        with self._lock:
            if digest not in self._images:
                self._images.add(digest)
                self.sink.put_image(digest, data, media_type)

    def _count(self, called: dict[str, Any]) -> None:
        with self._lock:
            self.totals.add(called)

    @contextmanager
    def slots(self, n: int) -> Iterator[list[Slot]]:
        """``n`` slots for the branches of a parallel step; when the block ends (or raises an ordinary
        exception) their events are recorded slot by slot. On Ctrl-C they are dropped: branches still
        under way are not waited for."""
        buffers = [Slot(self) for _ in range(n)]
        try:
            yield buffers
        except Exception:
            self._merge(buffers)
            raise
        self._merge(buffers)

    def _merge(self, buffers: list[Slot]) -> None:
        for buffer in buffers:
            for kind, a, b in buffer.items:
                if kind is None:
                    self.image(a, *b)
                else:
                    self.emit(kind, **a)
            buffer.items.clear()

    def flush(self) -> None:
        """Make what was recorded so far durable (a file sink writes its chunk)."""
        self.sink.flush()

    # the tree search's facts ------------------------------------------------------------------
    def selected(self, path: Sequence[str], steps: Sequence[SelectionStep] = (), leaf: str | None = None) -> None:
        """``NodeSelected``: the descent from the root (``path``), each level's candidates and winner, and
        the leaf chosen to expand (None: nothing left to select)."""
        self.emit(NodeSelected, path=tuple(path), steps=tuple(steps), leaf=leaf or "")

    def expanded(self, node: str, candidates: Sequence[Candidate]) -> None:
        """``NodeExpanded``: the proposals made at ``node``, duplicates included; each admitted one names its
        new child (``child``), which becomes a known node."""
        with self._lock:
            up = self._nodes[self._known(node)]
            for candidate in candidates:
                if candidate.child is not None:
                    self._nodes[candidate.child] = _Node(parent=node, prefix=up.prefix + (candidate.action,))
                    up.children.append(candidate.child)
            self.emit(NodeExpanded, node=node, candidates=tuple(candidates))

    def abandoned(self, node: str, reason: str) -> None:
        """``NodeExpanded`` marked abandoned: the expansion of ``node`` gave up (``reason``); its children are gone."""
        with self._lock:
            up = self._nodes[self._known(node)]
            for child in up.children:
                self._nodes.pop(child, None)
            up.children.clear()
            self._abandoned += 1
            self.emit(NodeExpanded, node=node, candidates=(), abandoned=True, reason=reason)

    def evaluated(self, node: str, judge: str, children: Sequence[str], scores: Sequence[float],
                  reasons: Sequence[str], errors: Sequence[bool] | None = None) -> None:
        """``NodeEvaluated``: ``judge``'s scores of ``node``'s ``children`` (jointly or one by one), with the
        reasons and which scores are stand-ins for an unusable answer (``errors``)."""
        self.emit(NodeEvaluated, node=node, judge=judge, children=tuple(children), scores=tuple(scores),
                  reasons=tuple(reasons), errors=tuple(errors) if errors is not None else (False,) * len(children))

    def reflected(self, node: str, case: str, text: str, alerts: Sequence[str] = ()) -> None:
        """``ReflectionMade``: the reflection before ``node`` expands (``case``: off_track, on_track or done)."""
        self.emit(ReflectionMade, node=node, case=case, text=text, alerts=tuple(alerts))

    def backed_up(self, node: str, value: float, updates: Sequence[NodeUpdate]) -> None:
        """``Backpropagated``: the value of ``node``'s expansion and each ancestor's statistics before and after."""
        self.emit(Backpropagated, node=node, value=value, updates=tuple(updates))

    # iterations and the end -------------------------------------------------------------------
    @property
    def iteration(self) -> int:
        """The current iteration (0 before the first)."""
        return self._iteration

    def begin_iteration(self) -> int:
        """The next iteration begins: the events from here on carry its number, which is returned."""
        with self._lock:
            self._iteration += 1
            return self._iteration

    def end_iteration(self, *, tree_size: int | None = None, best_value: float, best_path: Sequence[str]) -> None:
        """``IterationFinished`` with the search's belief so far (its best value and path), then a flush:
        a crash after this loses nothing of the iteration. ``tree_size`` defaults to the nodes known."""
        self.emit(IterationFinished, tree_size=len(self._nodes) if tree_size is None else tree_size,
                  best_value=best_value, best_path=tuple(best_path))
        self.flush()

    def run_finished(self, outcome: str, *, stop_reason: str, score: float | None, final_path: Sequence[str],
                     final_actions: Sequence[str], error: str | None = None, nodes: int | None = None,
                     abandoned: int | None = None, error_detail: str | None = None) -> RunFinished:
        """``RunFinished`` with the run's totals (calls, tokens and sources as recorded; ``nodes`` and
        ``abandoned`` default to the nodes known and the ``abandoned`` calls), then a flush. Nothing can
        be recorded after it. Returns the event."""
        if outcome not in OUTCOMES:
            raise ConfigError("outcome", outcome, f"one of {', '.join(OUTCOMES)}")
        with self._lock:
            totals = self.totals.run_totals(nodes=len(self._nodes) if nodes is None else nodes,
                                            iterations=self._iteration,
                                            abandoned=self._abandoned if abandoned is None else abandoned,
                                            wall_s=self._clock() - self._t0)
            event = self.emit(RunFinished, outcome=outcome, stop_reason=stop_reason, score=score,
                              final_path=tuple(final_path), final_actions=tuple(final_actions), error=error,
                              error_detail=error_detail, totals=totals)
            self.finished = True
        self.flush()
        return event

    # the nodes known -----------------------------------------------------------------------
    @property
    def nodes(self) -> tuple[str, ...]:
        """Every node id made so far (the root ``1``, then each admitted candidate's child)."""
        return tuple(self._nodes)

    def path(self, node: str) -> tuple[str, ...]:
        """The ids from the root down to ``node``."""
        ids = [self._known(node)]
        while (up := self._nodes[ids[-1]].parent) is not None:
            ids.append(up)
        return tuple(reversed(ids))

    def _known(self, node: str) -> str:
        if node not in self._nodes:
            raise UnknownNodeError(str(node), list(self._nodes))
        return node
