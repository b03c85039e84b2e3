"""TraceLogger: one run's events, in seq order, as entities of one Rerun recording (live or from a trace)."""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable
from typing import Any

import numpy as np
import rerun as rr

from alpha_trace.events import (Backpropagated, Event, IterationFinished, LLMCalled, NodeExpanded, NodeSelected,
                                ObservationCaptured, RunFinished, RunStarted)
from viz import documents as docs
from viz.compare import COMPARE
from viz.entities import EXPLAIN, LOG, METRICS, NODE_TIMELINE, PROMPTS, RUN, SELECTION_Q, SELECTION_UCT
from viz.explain import Explanation, explain_events
from viz.findings import read_by_detectors
from viz.layout import tree_aspect, tree_layout
from viz.lines import event_line
from viz.nodepanel import NodePanels, PanelRows, all_rows, focus_rows, node_indexes
from viz.state import ROOT, TreeState
from viz.trajectory import log_trajectory
from viz.treeview import GraphRows, Labels, Positions, tree_rows

__all__ = ["TraceLogger", "ImageSource", "TREE_EVERY", "TREE_GROWTH"]

ImageSource = Callable[[str], "tuple[bytes, str] | None"]  # hash -> (encoded bytes, media type)
TREE_EVERY = ("iteration", "expansion")
TREE_GROWTH = 32  # batch: an iteration's tree snapshot is kept once the tree grew by 1/32 since the last one


class TraceLogger:
    """Logs events to a RecordingStream as they come.

    It keeps of the events only what it still has to show: each expansion's calls until its documents
    are written, the observations (for the trajectory), and the events the findings read
    (``findings_events``, ``viz.findings.read_by_detectors``); not every call with its prompts.

    Args:
        rec: the recording to log to.
        images: returns the encoded bytes and media type of a screenshot hash (None if unknown).
        positions: fixed node positions (an export knows the final tree); None re-lays the tree out
            at every snapshot (a live run does not).
        batch: keep the tree snapshots, time series and log lines and send each as columns at
            ``finish`` (an export); otherwise send each piece at once (live). Screenshots, their
            overlays and the documents are logged as they come either way. With ``batch`` and no
            ``positions``, the tree is placed where the final tree puts its nodes.
        tree_every: log a tree snapshot after every iteration, or after every expansion as well. With
            ``batch``, an iteration's snapshot is left out while the tree has grown by less than
            1/``TREE_GROWTH`` of its size at the last snapshot (at least one node), so that the
            snapshots together hold at most ``TREE_GROWTH + 2`` times the final tree's nodes; the
            first (the root) and the last (the whole tree, at the run's end) are always logged.
        focus: the node the recording opens on (index 0 of the ``node`` timeline); None: where the
            run ended (the final path's end).

    The node panel (``viz.nodepanel``) is sent at ``finish`` with ``batch``; live, the rows of the
    nodes an iteration touched are sent when it ends. The tree, the log lines and the explain and run
    documents are also at index 0 of the ``node`` timeline, so they show whichever node is chosen.
    """

    def __init__(self, rec: rr.RecordingStream, images: ImageSource, *, positions: Positions | None = None,
                 batch: bool = False, tree_every: str = "iteration", focus: str | None = None) -> None:
        if tree_every not in TREE_EVERY:
            raise ValueError(f"tree_every must be one of {', '.join(TREE_EVERY)}, not {tree_every!r}")
        self.rec, self.images = rec, images
        self.state = TreeState()
        self.findings_events: list[Event] = []  # those the findings read (viz.findings.read_by_detectors), for the explanation
        self.last: Event | None = None  # the last event logged
        self.observations: list[ObservationCaptured] = []  # for the trajectory's frames
        self.counts: Counter[str] = Counter()
        self._fixed, self._batch, self._every = positions, batch, tree_every
        self.panels = NodePanels()  # each node's panel rows, on the node timeline
        self._dirty: dict[str, None] = {}  # live: nodes whose panel changed since it was last sent
        self._shown: set[str] = set()  # live: nodes whose screenshot was sent
        self.focus = focus
        self.divergence: Any = None  # a viz.compare.Divergence to mark, set before the first event
        self.walk: str | None = None  # the node whose path the step timeline walks (None: the final path)
        self._systems: dict[str, str] = {}
        self._series: dict[str, tuple[list[int], list[int], list[float]]] = {}
        self._lines: tuple[list[int], list[int], list[str], list[str]] = ([], [], [], [])
        self._graph = GraphRows()
        self._snapshot_nodes = 0  # nodes in the last tree snapshot
        self._labels = Labels()
        self.explanation: Explanation | None = None  # the findings, once the run has finished
        self._finished = False
        self._time: tuple[int, int] | None = None  # the stream's time as last set
        self._now = (0, 0)  # the time of the event being logged

    # ---- plumbing ----------------------------------------------------------------------
    def _set_time(self, when: tuple[int, int]) -> None:
        if when != self._time:
            self._time = when
            self.rec.set_time("iteration", sequence=when[0])
            self.rec.set_time("seq", sequence=when[1])
            self.rec.set_time(NODE_TIMELINE, sequence=0)  # shown beside whichever node is chosen

    def _log(self, entity: str, *archetypes: Any, at: tuple[int, int] | None = None, static: bool = False) -> None:
        """Log at the current event's time (or ``at``); the stream's time is set only when it changes,
        since most events log nothing at once."""
        if not static:
            self._set_time(at or self._now)
        self.rec.log(entity, *archetypes, static=static)

    def _doc(self, entity: str, text: str, *, static: bool = False) -> None:
        self.counts["documents"] += 1
        self._log(entity, rr.TextDocument(text, media_type=rr.MediaType.MARKDOWN), static=static)

    def _scalar(self, entity: str, event: Event, value: float) -> None:
        self.counts["scalars"] += 1
        if self._batch:
            its, seqs, vals = self._series.setdefault(entity, ([], [], []))
            its.append(event.iteration), seqs.append(event.seq), vals.append(float(value))
        else:
            self._log(entity, rr.Scalars(float(value)))

    def _line(self, event: Event) -> None:
        text, level = event_line(event)
        self.counts["log_lines"] += 1
        if self._batch:
            for column, value in zip(self._lines, (event.iteration, event.seq, text, level)):
                column.append(value)  # type: ignore[attr-defined]
        else:
            self._log(LOG, rr.TextLog(text, level=level))

    def forget_time(self) -> None:
        """Someone else set the stream's time: set it again before the next log."""
        self._time = None

    def positions(self) -> Positions:
        parents = self.state.parents()
        return self._fixed if self._fixed is not None else tree_layout(parents, aspect=tree_aspect(parents))

    # ---- events ------------------------------------------------------------------------
    def log(self, event: Event) -> None:
        """Apply one event to the tree and log what it shows."""
        self.state.apply(event)
        if read_by_detectors(event, self.state):
            self.findings_events.append(event)
        elif type(event) is ObservationCaptured:
            self.observations.append(event)
        self.last = event
        self.counts["events"] += 1
        self._now = (event.iteration, event.seq)
        self.panels.observe(event)
        self._line(event)
        handler = _HANDLERS.get(type(event))
        if handler is not None:
            handler(self, event)

    def _run_started(self, e: RunStarted) -> None:
        self._doc(RUN, docs.run_doc(e, None))
        for name in ("best_value", "root_q", "tree_size"):
            self._log(f"{METRICS}/{name}", rr.SeriesLines(names=name.replace("_", " ")), static=True)

    def _observation(self, e: ObservationCaptured) -> None:
        if e.node == ROOT and not self.counts["tree_snapshots"]:
            self._dirty[ROOT] = None
            self._tree()  # the tree from iteration 0 on: the root alone
            self._send_panels()

    def _selected(self, e: NodeSelected) -> None:
        for step in e.steps:
            for c in step.candidates:
                self._dirty[c.node] = None
                if c.uct is not None:
                    self._scalar(f"{SELECTION_UCT}/{c.node}", e, c.uct)
                self._scalar(f"{SELECTION_Q}/{c.node}", e, c.q)

    def _called(self, e: LLMCalled) -> None:
        if e.purpose not in self._systems:
            found = docs.system_prompts([e])
            if found:
                self._systems.update(found)
                self._doc(f"{PROMPTS}/{e.purpose}", f"# System prompt: {e.purpose}\n\n{docs.fenced(found[e.purpose])}\n",
                          static=True)

    def _expanded(self, e: NodeExpanded) -> None:
        if e.abandoned:
            self._expansion_ended(e.node)
            if self._every == "expansion" and self._grown():
                self._tree()

    def _backed_up(self, e: Backpropagated) -> None:
        root = next((u for u in e.updates if u.node == ROOT), None)
        if root is not None:
            self._scalar(f"{METRICS}/root_q", e, root.q_after)
        self._dirty.update((u.node, None) for u in e.updates)
        self._expansion_ended(e.node)
        if self._every == "expansion" and self._grown():
            self._tree()

    def _iteration(self, e: IterationFinished) -> None:
        self._scalar(f"{METRICS}/best_value", e, e.best_value)
        self._scalar(f"{METRICS}/tree_size", e, e.tree_size)
        if self._grown():
            self._tree()
        self._send_panels()

    def _run_finished(self, e: RunFinished) -> None:
        self._flush_pending()
        self._dirty.update(dict.fromkeys(self.state.nodes))  # live: the final path is known now, in every summary
        self.explanation = explain_events(self.findings_events, state=self.state)
        self._tree(self.explanation.findings)
        self._doc(EXPLAIN, _explain_doc(self.explanation, node_indexes(self.state)))
        self._doc(RUN, docs.run_doc(self.state.started, e))
        self._set_time(self._now)  # the trajectory is logged at the run's end, on its own step timeline too
        self.counts["trajectory_frames"] += log_trajectory(self, e, self.walk if self.walk in self.state.nodes else None)
        self._finished = True

    # ---- pieces --------------------------------------------------------------------------
    def _expansion_ended(self, node_id: str) -> None:
        children = self.panels.expansion_ended(node_id, self.state, node_indexes(self.state))
        self._dirty.update((n, None) for n in (node_id, *children))

    def _send_panels(self) -> None:
        """Live: send the panel rows of the nodes that changed (each screenshot once)."""
        if self._batch or not self._dirty:
            return
        index = node_indexes(self.state)
        rows = PanelRows()
        for node_id in self._dirty:
            node = self.state.nodes.get(node_id)
            if node is None:
                continue
            first = node_id not in self._shown and bool(node.screenshot)
            self.panels.node_rows(rows, node, index[node_id], self.state, index,
                                  self.images if first else _no_image)
            if rows.images and rows.images[-1][0] == index[node_id]:
                self._shown.add(node_id)
        self._dirty = {}
        self._count_panel(rows)
        rows.send(self.rec)

    def _count_panel(self, rows: PanelRows) -> None:
        self.counts["images"] += sum(1 for i, _, _ in rows.images if i)
        self.counts["overlays"] += sum(1 for i, m in rows.marks if i and m.points)
        self.counts["documents"] += sum(1 for r in rows.texts.values() for i, _ in r if i)

    def _send_all_panels(self) -> None:
        """Batch: every node's panel, and the focus's at index 0."""
        focus = self.focus if self.focus in self.state.nodes else _ended_at(self.state)
        rows, missing = all_rows(self.panels, self.state, self.images, focus)
        self.counts["missing_images"] += missing
        self._count_panel(rows)
        rows.send(self.rec)

    def _focus_panel(self) -> None:
        """Live, once the run ended: the node it ended at, at index 0."""
        focus = self.focus if self.focus in self.state.nodes else _ended_at(self.state)
        index = node_indexes(self.state)
        rows = PanelRows()
        self.panels.node_rows(rows, self.state.nodes[focus], index[focus], self.state, index, self.images)
        focus_rows(rows, index[focus])
        for entity in rows.texts:
            rows.texts[entity] = [r for r in rows.texts[entity] if r[0] == 0]
        rows.images = [r for r in rows.images if r[0] == 0]
        rows.marks = [r for r in rows.marks if r[0] == 0]
        rows.send(self.rec)

    def _grown(self) -> bool:
        """Whether this tree snapshot is logged: always live; in a batch, once the tree grew by
        1/TREE_GROWTH since the last one (an export of thousands of iterations would otherwise log
        iterations × nodes)."""
        if not self._batch:
            return True
        last = self._snapshot_nodes
        return len(self.state.nodes) - last >= max(1.0, last / TREE_GROWTH)

    def _tree(self, findings: tuple = ()) -> None:
        diverged = self.divergence.node if self.divergence is not None else None
        self._graph.add(self._now, tree_rows(self.state, self._labels, findings, diverged))
        self._snapshot_nodes = len(self.state.nodes)
        self.counts["tree_snapshots"] += 1
        self._send_tree()

    def _send_tree(self) -> None:
        if not self._batch:
            self._graph.send(self.rec, self.positions())
            self.forget_time()

    def _flush_pending(self) -> None:
        for node_id in self.panels.pending():
            self._expansion_ended(node_id)

    def finish(self) -> dict[str, int]:
        """Log what is still pending (a run cut short has no RunFinished) and send the batched columns."""
        if not self._finished:
            self._flush_pending()
            if self.last is not None:
                last = self.last
                self._now = (last.iteration, last.seq)
                self._tree()
        if self._graph.pending:  # an export: every snapshot placed where the final tree puts its nodes
            self._graph.send(self.rec, self.positions())
            self.forget_time()
        if self.divergence is not None:
            self._doc(COMPARE, self.divergence.document(node_indexes(self.state).get(self.divergence.node or "")))
        if self.state.nodes:
            if self._batch:
                self._send_all_panels()
            else:
                self._send_panels()
                self._focus_panel()
        for entity, (its, seqs, vals) in self._series.items():  # plotted against iterations, not nodes
            self.rec.send_columns(entity, indexes=[rr.TimeColumn("iteration", sequence=its),
                                                   rr.TimeColumn("seq", sequence=seqs)],
                                  columns=rr.Scalars.columns(scalars=np.asarray(vals, dtype=np.float64)))
        its, seqs, texts, levels = self._lines
        if texts:
            self.rec.send_columns(LOG, indexes=[rr.TimeColumn("iteration", sequence=its),
                                                rr.TimeColumn("seq", sequence=seqs),
                                                rr.TimeColumn(NODE_TIMELINE, sequence=np.zeros(len(its), np.int64))],
                                  columns=rr.TextLog.columns(text=texts, level=levels))
        self._series, self._lines = {}, ([], [], [], [])
        self.counts["nodes"] = len(self.state.nodes)
        return dict(self.counts)


def _no_image(digest: str) -> None:
    return None


def _ended_at(state: TreeState) -> str:
    """The node a run ended at: the final path's end (the best path's while running), else the root."""
    path = state.final_path or state.best_path
    return path[-1] if path and path[-1] in state.nodes else ROOT


def _explain_doc(ex: Explanation, index: dict[str, int]) -> str:
    lines = [f"# Explain: {ex.outcome or 'unfinished'} ({ex.stop_reason or '?'})", ""]
    if not ex.findings:
        lines.append("No findings.")
    for f in ex.findings:
        nodes = ", ".join(f"#{index[n]} `{n}`" for n in f.nodes if n in index)
        lines.append(f"- **{f.kind}** — {f.detail}" + (f" (nodes {nodes})" if nodes else ""))
    lines.append("\nType a node's # in the time panel's time field (the `node` timeline) to show it.")
    return "\n".join(lines) + "\n"


_HANDLERS: dict[type, Callable[[TraceLogger, Any], None]] = {
    RunStarted: TraceLogger._run_started, ObservationCaptured: TraceLogger._observation,
    NodeSelected: TraceLogger._selected, LLMCalled: TraceLogger._called, NodeExpanded: TraceLogger._expanded,
    Backpropagated: TraceLogger._backed_up, IterationFinished: TraceLogger._iteration,
    RunFinished: TraceLogger._run_finished,
}
