"""The tree as Rerun graph entities: nodes coloured by value and sized by visits, and the halos that mark them."""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Any, NamedTuple

import numpy as np
import rerun as rr

from viz.columns import Rows
from viz.entities import TREE, TREE_FINDINGS, TREE_MARKS, TREE_PATH, TREE_REJECTED
from viz.palette import ACCEPTED, FAILED, FINDING, PATH, REJECTED, Rgba, packed, value_colors, visit_radii
from viz.state import NodeView, TreeState

__all__ = ["Positions", "LABEL_CHARS", "node_label", "Labels", "GraphRow", "GraphRows", "tree_rows", "finding_row", "tree_logs",
           "finding_logs"]

Positions = Mapping[str, tuple[float, float]]
LABEL_CHARS = 32  # an action longer than this is shortened in labels
_HALO = 1.9  # a halo's radius relative to its node's
_NO_EDGES = np.empty((0, 2), dtype=str)


def _short(text: str) -> str:
    return text if len(text) <= LABEL_CHARS else text[:LABEL_CHARS - 1] + "…"


def node_label(node: NodeView) -> str:
    """"1.3.2 click(1228, 107) V=+0.34 N=3" (the root: "1 root N=…")."""
    act = _short(node.label_action) if node.actions else ("root" if node.parent is None else "…")
    value = f" V={node.value:+.2f}" if node.value is not None else ""
    return f"{node.id} {act}{value} N={node.n}"


def _edges(pairs: Sequence[tuple[str, str]]) -> np.ndarray:
    return np.array(pairs, dtype=str).reshape(-1, 2) if pairs else _NO_EDGES


class GraphRow(NamedTuple):
    """One graph entity of a snapshot as plain values. A node is placed at its ``anchors`` node's
    position plus its ``offsets`` (a rejected duplicate hangs below its parent), so positions can be
    filled in later, when the final layout is known."""

    entity: str
    ids: list[str]
    anchors: list[str]
    offsets: list[tuple[float, float]] | None  # None: every node sits on its anchor
    colors: np.ndarray  # packed uint32
    radii: np.ndarray  # float32
    labels: list[str]
    edges: list[tuple[str, str]] | None  # None: the entity has no GraphEdges
    graph_type: str = "undirected"

    def positions(self, positions: Positions) -> np.ndarray:
        xy = np.array([positions.get(a, (0.0, 0.0)) for a in self.anchors], dtype=np.float32).reshape(-1, 2)
        if self.offsets:
            xy += np.array(self.offsets, dtype=np.float32).reshape(-1, 2)
        return xy

    def archetypes(self, positions: Positions) -> list[Any]:
        out: list[Any] = [rr.GraphNodes(self.ids, positions=self.positions(positions), colors=self.colors,
                                        radii=self.radii, labels=self.labels, show_labels=False)]
        if self.edges is not None:
            out.append(rr.GraphEdges(_edges(self.edges), graph_type=self.graph_type))
        return out


def _halo_row(entity: str, nodes: Sequence[NodeView], colours: Sequence[Rgba] | Rgba, labels: Sequence[str],
              edges: list[tuple[str, str]] | None = None) -> GraphRow:
    """Translucent circles larger than the nodes they sit on (same ids, in their own entity)."""
    if colours and isinstance(colours[0], int):
        colours = [colours] * len(nodes)  # type: ignore[list-item]
    ids = [n.id for n in nodes]
    return GraphRow(entity, ids, ids, None, packed(colours), visit_radii([n.n for n in nodes]) * _HALO,
                    list(labels), edges)


class Labels:
    """Node labels remembered between snapshots: most nodes keep their value, visits and actions from
    one iteration to the next, so their label is made once, not at every snapshot."""

    __slots__ = ("_made",)

    def __init__(self) -> None:
        self._made: dict[str, tuple[float | None, int, int, str]] = {}

    def __call__(self, node: NodeView) -> str:
        made = self._made.get(node.id)
        if made is not None and made[0] == node.value and made[1] == node.n and made[2] == len(node.actions):
            return made[3]
        label = node_label(node)
        self._made[node.id] = (node.value, node.n, len(node.actions), label)
        return label


def tree_rows(state: TreeState, labels: Labels | None = None) -> list[GraphRow]:
    """The whole tree as it stands, one row per entity: every node, the best (or final) path, the
    rejected duplicates and the failed and accepted marks. Each entity is logged whole, so the latest
    snapshot at a time is the tree at that time. ``labels`` keeps node labels from one snapshot to
    the next."""
    nodes = list(state.nodes.values())
    ids = [n.id for n in nodes]
    label = labels or node_label
    out = [GraphRow(TREE, ids, ids, None, value_colors([n.value for n in nodes]),
                    visit_radii([n.n for n in nodes]), [label(n) for n in nodes],
                    [(n.parent, n.id) for n in nodes if n.parent is not None], "directed")]
    path = [state.nodes[i] for i in state.best_path if i in state.nodes]
    out.append(_halo_row(TREE_PATH, path, PATH, [f"path: {node_label(n)}" for n in path],
                         [(a.id, b.id) for a, b in zip(path, path[1:])]))
    rejected = state.rejected
    anchors = sorted({r.parent for r in rejected if r.parent in state.nodes})
    out.append(GraphRow(
        TREE_REJECTED, [*anchors, *(r.id for r in rejected)], [*anchors, *(r.parent for r in rejected)],
        [(0.0, 0.0)] * len(anchors) + [(14.0 * (r.slot + 1), 34.0) for r in rejected],
        packed([(0, 0, 0, 0)] * len(anchors) + [REJECTED] * len(rejected)),
        np.array([0.5] * len(anchors) + [3.0] * len(rejected), dtype=np.float32),
        [""] * len(anchors) + [f"{r.id} duplicate of slot {r.duplicate_of}{' (' + r.twin + ')' if r.twin else ''}: "
                               f"{r.action}" for r in rejected],
        [(r.parent, r.id) for r in rejected if r.parent in state.nodes]))
    failed = [n for n in nodes if n.abandoned or n.invalid or n.discarded]
    accepted = [state.nodes[state.accepted]] if state.accepted else []
    why = [("abandoned" if n.abandoned else "invalid action" if n.invalid else "discarded") for n in failed]
    out.append(_halo_row(TREE_MARKS, failed + accepted, [FAILED] * len(failed) + [ACCEPTED] * len(accepted),
                         [f"{w}: {n.id}" for w, n in zip(why, failed)] + [f"accepted terminal: {n.id}" for n in accepted]))
    return out


def finding_row(state: TreeState, findings: Iterable[Any]) -> GraphRow:
    """Orange halos over every node an explain finding names, labelled with the findings' kinds."""
    kinds: dict[str, list[str]] = {}
    for f in findings:
        for n in f.nodes:
            if n in state.nodes:
                kinds.setdefault(n, []).append(f.kind)
    nodes = [state.nodes[n] for n in kinds]
    return _halo_row(TREE_FINDINGS, nodes, FINDING, [f"{n.id}: {', '.join(dict.fromkeys(kinds[n.id]))}" for n in nodes])


def tree_logs(state: TreeState, positions: Positions) -> list[tuple[str, list[Any]]]:
    """``tree_rows`` as (entity, archetypes) pairs at the given positions."""
    return [(row.entity, row.archetypes(positions)) for row in tree_rows(state)]


def finding_logs(state: TreeState, findings: Iterable[Any], positions: Positions) -> tuple[str, list[Any]]:
    """``finding_row`` as an (entity, archetypes) pair at the given positions."""
    row = finding_row(state, findings)
    return row.entity, row.archetypes(positions)


class GraphRows:
    """Tree snapshots kept as rows and sent together, their positions filled in when sent: an export
    sends them at the end, placed where the final tree puts its nodes; a live run sends each at once."""

    _NODES = ("node_ids", "positions", "colors", "radii", "labels")

    def __init__(self) -> None:
        self.pending: list[tuple[tuple[int, int], GraphRow]] = []

    def add(self, at: tuple[int, int], rows: Iterable[GraphRow]) -> None:
        self.pending.extend((at, r) for r in rows)

    def send(self, rec: rr.RecordingStream, positions: Positions) -> int:
        """Send every pending row; returns how many entity rows were sent."""
        nodes = Rows(rr.GraphNodes, self._NODES, show_labels=False)
        edges = {t: Rows(rr.GraphEdges, ("edges",), graph_type=t) for t in ("directed", "undirected")}
        for at, row in self.pending:
            nodes.add(row.entity, at, len(row.ids), node_ids=row.ids, positions=row.positions(positions),
                      colors=row.colors, radii=row.radii, labels=row.labels)
            if row.edges is not None:
                edges[row.graph_type].add(row.entity, at, len(row.edges), edges=row.edges)
        self.pending = []
        return nodes.send(rec) + sum(e.send(rec) for e in edges.values())
