"""The node panel: one node's screenshot, action, proposal, judge, reflection and statistics on the ``node`` timeline.

Every node has an index (``#k``: 1 for the root, then in the order the tree made them); index 0 is
the node a recording opens on (where the run ended, or the node asked for). The panel's entities are
few and fixed (``node/screen``, ``node/summary`` ...), each with one row per node at its index, so
moving the time cursor of the ``node`` timeline to ``#k`` shows node k in every panel at once. Every
node gets a row in every entity (an empty one where it has nothing), so nothing of another node
lingers.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import rerun as rr

from alpha_trace.events import (CodeExecuted, Event, LLMCalled, NodeEvaluated, NodeExpanded, NodeSelected,
                                ReflectionMade)
from viz import documents as docs
from viz.code_panel import code_section
from viz.entities import (NODE_DRAGS, NODE_EXPANSION, NODE_MARKS, NODE_PROPOSAL, NODE_SCREEN, NODE_STATS,
                          NODE_SUMMARY, NODE_TIMELINE)
from viz.overlays import LINE_RADIUS, action_marks
from viz.palette import DRAG, packed
from viz.state import NodeView, TreeState

__all__ = ["NodePanels", "PanelRows", "node_indexes", "FOCUS_INDEX"]

FOCUS_INDEX = 0  # the node the recording opens on, repeated before #1
_PROPOSING = ("plan", "ground", "narrate")  # the calls of one sample: they made (and described) one child
_DRAG = packed([DRAG])
ImageSource = Callable[[str], "tuple[bytes, str] | None"]


def node_indexes(state: TreeState) -> dict[str, int]:
    """node id -> its index on the ``node`` timeline: the root 1, then in the order the tree made them."""
    return state.indexes()


@dataclass(slots=True)
class _Expansion:
    """What one expansion said, kept until its documents are written."""

    calls: list[LLMCalled]
    reflection: ReflectionMade | None = None
    expansion: NodeExpanded | None = None
    evaluation: NodeEvaluated | None = None


class PanelRows:
    """The panel rows made so far: entity -> (index, value) pairs, sent as columns or logged one by one."""

    def __init__(self) -> None:
        self.texts: dict[str, list[tuple[int, str]]] = {}
        self.images: list[tuple[int, bytes, str]] = []
        self.marks: list[tuple[int, Any]] = []  # (index, Marks)

    def __len__(self) -> int:
        return sum(map(len, self.texts.values())) + len(self.images) + len(self.marks)

    def text(self, entity: str, index: int, value: str) -> None:
        self.texts.setdefault(entity, []).append((index, value))

    def send(self, rec: rr.RecordingStream) -> int:
        """Send every row as columns on the ``node`` timeline (then forget them); returns how many rows."""
        n = len(self)
        md = rr.MediaType.MARKDOWN
        for entity, rows in self.texts.items():
            rec.send_columns(entity, indexes=[rr.TimeColumn(NODE_TIMELINE, sequence=[i for i, _ in rows])],
                             columns=rr.TextDocument.columns(text=[t for _, t in rows], media_type=[md] * len(rows)))
        if self.images:
            rec.send_columns(NODE_SCREEN, indexes=[rr.TimeColumn(NODE_TIMELINE, sequence=[i for i, _, _ in self.images])],
                             columns=rr.EncodedImage.columns(blob=[b for _, b, _ in self.images],
                                                             media_type=[m for _, _, m in self.images]))
        if self.marks:
            self._send_marks(rec)
        self.texts, self.images, self.marks = {}, [], []
        return n

    def _send_marks(self, rec: rr.RecordingStream) -> None:
        times = [rr.TimeColumn(NODE_TIMELINE, sequence=[i for i, _ in self.marks])]
        ms = [m for _, m in self.marks]
        pts = np.asarray([p for m in ms for p in m.points], dtype=np.float32).reshape(-1, 2)
        rec.send_columns(NODE_MARKS, indexes=times, columns=rr.Points2D.columns(
            positions=pts, colors=np.asarray([c for m in ms for c in m.colors], dtype=np.uint32),
            radii=np.asarray([r for m in ms for r in m.radii], dtype=np.float32),
            labels=[t for m in ms for t in m.labels]).partition([len(m.points) for m in ms]))
        strips = [len(m.strips) for m in ms]
        flat = [s for m in ms for s in m.strips]
        rec.send_columns(NODE_DRAGS, indexes=times, columns=rr.LineStrips2D.columns(
            strips=[np.asarray(s, dtype=np.float32) for s in flat], radii=np.full(len(flat), LINE_RADIUS, np.float32),
            colors=np.repeat(_DRAG, len(flat))).partition(strips))


class NodePanels:
    """Collects what each node's panel shows from the events, and makes its rows.

    A node's proposal, judge and reflection are known when its parent's expansion ends (its
    documents are made then, once); its summary and statistics change with every backup and are made
    when asked for (``summary_rows``).
    """

    def __init__(self) -> None:
        self._open: dict[str, _Expansion] = {}
        self._proposal: dict[str, str] = {}  # child -> its plan, ground and narrate calls
        self._judged: dict[str, str] = {}  # child -> the judge's score and reason beside its siblings'
        self._planned: dict[str, str] = {}  # child -> the reflection and alerts it was planned under
        self._facts: dict[str, str] = {}  # child -> the narrator's answer
        self._expansion: dict[str, str] = {}  # node -> its own expansion (reflection, candidates, other calls)
        self._selections: dict[str, list[tuple[int, Any, bool]]] = {}  # node -> (iteration, CandidateStat, won)
        self.systems: dict[str, str] = {}
        self.seen = docs.Shown()
        self.children: dict[str, list[str]] = {}  # node -> its admitted children, in slot order
        self._code: dict[str, list[CodeExecuted]] = {}  # a call_code_agent node -> its code-agent steps

    # ---- collecting ----------------------------------------------------------------------
    def observe(self, event: Event) -> None:
        kind = type(event)
        if kind is CodeExecuted:
            self._code.setdefault(event.node, []).append(event)
        elif kind is LLMCalled and event.purpose == "code":
            return  # the code agent's calls belong to its node's run, shown with its steps, not to an expansion
        elif kind is LLMCalled:
            if event.purpose not in self.systems:
                self.systems.update(docs.system_prompts([event]))
            self._open.setdefault(event.node, _Expansion([])).calls.append(event)
        elif kind is ReflectionMade:
            self._open.setdefault(event.node, _Expansion([])).reflection = event
        elif kind is NodeExpanded:
            self._open.setdefault(event.node, _Expansion([])).expansion = event
        elif kind is NodeEvaluated:
            self._open.setdefault(event.node, _Expansion([])).evaluation = event
        elif kind is NodeSelected:
            for step in event.steps:
                for c in step.candidates:
                    self._selections.setdefault(c.node, []).append((event.iteration, c, c.node == step.winner))

    def pending(self) -> list[str]:
        """The nodes whose expansion has not been written yet."""
        return list(self._open)

    def expansion_ended(self, node_id: str, state: TreeState, index: Mapping[str, int]) -> list[str]:
        """Write the documents of one expansion (backed up, abandoned or cut short); returns its children."""
        ex = self._open.pop(node_id, None)
        if ex is None:
            return []
        slots = {c.slot: c.child for c in ex.expansion.candidates} if ex.expansion is not None else {}
        children = [c for c in slots.values() if c is not None and c in state.nodes]
        self.children[node_id] = children
        slot_of = {c: s for s, c in slots.items() if c is not None}
        owned = {(slot_of[c], p) for c in children for p in _PROPOSING}
        planned = _planned_under(ex.reflection, node_id, index)
        for child in children:
            k = index.get(child, 0)
            calls = [c for c in ex.calls if c.purpose in _PROPOSING and c.sample == slot_of[child]]
            self._proposal[child] = docs.calls_doc(f"#{k} {child}: how it was proposed", calls, self.systems,
                                                   seen=self.seen, doc=f"node #{k} proposal")
            facts = [c.response for c in calls if c.purpose == "narrate" and c.response]
            if facts:
                self._facts[child] = facts[-1]
            self._planned[child] = planned
        if ex.evaluation is not None:
            self._judged.update(_judge_tables(children, ex.evaluation, state, index))
        rest = [c for c in ex.calls if (c.sample, c.purpose) not in owned]
        actions = {c: state.nodes[c].label_action for c in children}
        k = index.get(node_id, 0)
        self._expansion[node_id] = docs.expansion_doc(node_id, reflection=ex.reflection, expansion=ex.expansion,
                                                      evaluation=ex.evaluation, actions=actions, calls=rest,
                                                      systems=self.systems, seen=self.seen,
                                                      doc=f"node #{k} expansion")
        return children

    # ---- rows ----------------------------------------------------------------------------
    def node_rows(self, out: PanelRows, node: NodeView, k: int, state: TreeState, index: Mapping[str, int],
                  images: ImageSource) -> bool:
        """Every entity's row of one node at index ``k``; False when its screenshot is unknown."""
        out.text(NODE_SUMMARY, k, self.summary(node, k, state, index))
        out.text(NODE_STATS, k, self.stats(node, k))
        out.text(NODE_PROPOSAL, k, self._proposal.get(node.id, _none(node, k, "the root was not proposed"
                                                                      if node.parent is None else "no calls recorded")))
        out.text(NODE_EXPANSION, k, self._expansion.get(node.id, _none(node, k, "not expanded")))
        out.marks.append((k, action_marks(node.actions, node.size)))
        got = images(node.screenshot) if node.screenshot else None
        if got is not None:
            out.images.append((k, got[0], got[1]))
        return got is not None

    def summary(self, node: NodeView, k: int, state: TreeState, index: Mapping[str, int]) -> str:
        """The node at a glance: where it is, its action, V, Q, N, the judge, the reflection, the facts."""
        def ref(n: str) -> str:
            return f"#{index.get(n, '?')} `{n}`"

        kids = [state.nodes[c] for c in self.children.get(node.id, ())]
        flags = [f for f, on in (("expanded", node.expanded), ("abandoned", node.abandoned),
                                 ("discarded", node.discarded), ("terminal", node.terminal),
                                 ("invalid action", node.invalid), ("judge unparseable", node.judge_error),
                                 ("on the final path", node.id in state.final_path),
                                 ("on the best path", node.id in state.best_path)) if on]
        alerts = state.alerts.get(node.parent or "", ())
        lines = [f"# #{k} · node `{node.id}`" + (f" — {', '.join(flags)}" if flags else ""), "",
                 f"- parent: {ref(node.parent) if node.parent else '—'} · children: "
                 f"{', '.join(ref(c.id) for c in kids) or '—'}",
                 f"- action: `{node.label_action or '—'}`",
                 f"- V {_num(node.value)} · Q {_num(node.q)} · N {node.n} · Q_max {_num(node.q_max)}",
                 f"- alerts it was planned under: **{', '.join(alerts)}**" if alerts else "- alerts: none"]
        if node.ineffective_steps:
            lines.append(f"- steps that did not change the screen: {node.ineffective_steps}")
        lines += ["", self._judged.get(node.id, "## Judge\n\nnot judged"), "",
                  self._planned.get(node.id, "## Reflection it was planned under\n\nnone"), "",
                  "## Narrator's facts", "", docs.fenced(self._facts[node.id]) if node.id in self._facts else "none"]
        if node.id in self._code:
            lines += ["", code_section(self._code[node.id])]
        return "\n".join(lines) + "\n"

    def stats(self, node: NodeView, k: int) -> str:
        """Q, N, Q_max and Alpha-UCT at every selection that considered the node."""
        rows = self._selections.get(node.id, [])
        out = [f"# #{k} `{node.id}`: selections that considered it ({len(rows)})", "",
               f"now: V {_num(node.value)} · Q {_num(node.q)} · N {node.n} · Q_max {_num(node.q_max)}", ""]
        if rows:
            out += ["| iteration | Q | N | Q_max | Alpha-UCT | selectable | chosen |", "|---|---|---|---|---|---|---|"]
            out += [f"| {it} | {_num(c.q)} | {c.n} | {_num(c.q_max)} | {_num(c.uct)} | {'yes' if c.selectable else 'no'} "
                    f"| {'**yes**' if won else ''} |" for it, c, won in rows]
        return "\n".join(out) + "\n"


def _num(x: float | None) -> str:
    return "—" if x is None else f"{x:+.3f}"


def _none(node: NodeView, k: int, why: str) -> str:
    return f"# #{k} `{node.id}`\n\n{why}\n"


def _planned_under(reflection: ReflectionMade | None, parent: str, index: Mapping[str, int]) -> str:
    head = f"## Reflection it was planned under (on #{index.get(parent, '?')} `{parent}`)"
    if reflection is None:
        return f"{head}\n\nnone recorded"
    alerts = f"\n\nalerts: **{', '.join(reflection.alerts)}**" if reflection.alerts else ""
    return f"{head}\n\n{reflection.case}{alerts}\n\n{reflection.text.strip() or '(empty)'}"


def _judge_tables(children: Sequence[str], ev: NodeEvaluated, state: TreeState,
                  index: Mapping[str, int]) -> dict[str, str]:
    """Each child's judge table: every sibling's score and reason, the child's own row in bold."""
    head = [f"## Judge ({ev.judge}): this node and its siblings", "", "| node | action | score | reason |",
            "|---|---|---|---|"]
    cells = []
    for i, c in enumerate(ev.children):
        score = f"{ev.scores[i]:+.3f}" if i < len(ev.scores) else "—"
        if i < len(ev.errors) and ev.errors[i]:
            score += " ⚠ unparseable"
        reason = ev.reasons[i] if i < len(ev.reasons) else ""
        action = state.nodes[c].label_action if c in state.nodes else ""
        cells.append((c, f"#{index.get(c, '?')} {c}", f"`{docs.cell(action)}`", score, docs.cell(reason)))
    plain = [f"| {name} | {action} | {score} | {reason} |" for _, name, action, score, reason in cells]
    out = {}
    for child in children:
        rows = [f"| **{name}** | {action} | **{score}** | {reason} |" if c == child else line
                for (c, name, action, score, reason), line in zip(cells, plain)]
        out[child] = "\n".join(head + rows)
    return out


def focus_rows(out: PanelRows, k: int) -> None:
    """Copy node ``k``'s rows to index 0, where the recording opens."""
    for rows in out.texts.values():
        rows.extend([(FOCUS_INDEX, t) for i, t in rows if i == k][:1])
    out.images.extend([(FOCUS_INDEX, b, m) for i, b, m in out.images if i == k][:1])
    out.marks.extend([(FOCUS_INDEX, m) for i, m in out.marks if i == k][:1])


def all_rows(panels: NodePanels, state: TreeState, images: ImageSource, focus: str | None,
             order: Sequence[str] | None = None) -> tuple[PanelRows, int]:
    """Every node's rows (and the focus's at index 0); returns them and how many screenshots were missing."""
    index = node_indexes(state)
    out, missing = PanelRows(), 0
    for node_id in order or state.nodes:
        missing += not panels.node_rows(out, state.nodes[node_id], index[node_id], state, index, images)
    if focus is not None and focus in index:
        focus_rows(out, index[focus])
    return out, missing
