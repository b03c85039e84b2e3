"""The tree as Rerun graph entities: nodes coloured by value and sized by visits, and the halos that mark them."""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Any, NamedTuple

import numpy as np
import rerun as rr

from viz.columns import Rows, string_pairs
from viz.entities import NODE_TIMELINE, TREE, TREE_LABELS
from viz.palette import ACCEPTED, BEST, DIVERGED, FAILED, FINDING, PATH, REJECTED, TEXT_LABEL, Rgba, packed, value_colors, visit_radii
from viz.state import NodeView, Rejected, TreeState

__all__ = ["Positions", "LABEL_CHARS", "node_label", "short_label", "HALOS", "Labels", "GraphRow", "GraphRows", "tree_rows",
           "tree_logs"]

Positions = Mapping[str, tuple[float, float]]
LABEL_CHARS = 32  # an action longer than this is shortened in labels
_HALO = 1.9  # a halo's radius relative to its node's


def _short(text: str) -> str:
    return text if len(text) <= LABEL_CHARS else text[:LABEL_CHARS - 1] + "…"


def node_label(node: NodeView) -> str:
    """"1.3.2 click(1228, 107) V=+0.34 N=3" (the root: "1 root N=…")."""
    act = _short(node.label_action) if node.actions else ("root" if node.parent is None else "…")
    value = f" V={node.value:+.2f}" if node.value is not None else ""
    return f"{node.id} {act}{value} N={node.n}"


def short_label(node: NodeView, index: int) -> str:
    """The label drawn beside a node: its index on the node timeline, its action's verb and V ("#12 click +0.34")."""
    verb = node.actions[0].split("(", 1)[0] if node.actions else ("root" if node.parent is None else "…")
    verb = "code" if verb == "call_code_agent" else verb  # a code-agent node: short enough to read beside it
    if len(node.actions) > 1:
        verb += f"+{len(node.actions) - 1}"
    value = f" {node.value:+.2f}" if node.value is not None else ""
    return f"#{index} {verb}{value}"


class GraphRow(NamedTuple):
    """One graph entity of a snapshot as plain values. A node is placed at its ``anchors`` node's
    position plus its ``offsets`` (a rejected duplicate hangs below its parent), so positions can be
    filled in later, when the final layout is known."""

    entity: str
    ids: list[str]
    anchors: list[str]
    offsets: np.ndarray | None  # (n, 2) float32; None: every node sits on its anchor
    colors: np.ndarray  # packed uint32
    radii: np.ndarray  # float32
    labels: list[str]
    edges: list[tuple[str, str]] | None  # None: the entity has no GraphEdges
    graph_type: str = "undirected"
    show_labels: bool = False  # labels drawn (each node then draws as its label's box), or shown on hover

    def positions(self, positions: Positions) -> np.ndarray:
        xy = np.array([positions.get(a, (0.0, 0.0)) for a in self.anchors], dtype=np.float32).reshape(-1, 2)
        if self.offsets is not None and len(self.offsets):
            xy += np.asarray(self.offsets, dtype=np.float32).reshape(-1, 2)
        return xy

    def archetypes(self, positions: Positions) -> list[Any]:
        out: list[Any] = [rr.GraphNodes(self.ids, positions=self.positions(positions), colors=self.colors,
                                        radii=self.radii, labels=self.labels, show_labels=self.show_labels)]
        if self.edges is not None:
            out.append(rr.GraphEdges(string_pairs(self.edges), graph_type=self.graph_type))
        return out


# halos, biggest first so that smaller ones draw over them: (kind, colour, radius relative to the node's)
HALOS = (("diverged", DIVERGED, 3.2), ("finding", FINDING, 2.6), ("failed", FAILED, 2.2), ("accepted", ACCEPTED, 2.2), ("best", BEST, 1.9),
         ("path", PATH, 1.9))
_LABEL_DY = 14.0  # a label box's centre below its node's circle, clear of it


class Labels:
    """Node labels and parent edges remembered between snapshots: most nodes keep their value, visits
    and actions from one iteration to the next, so their labels are made once, not at every snapshot.

    ``update`` keeps them in the tree's node order (nodes are only ever added, at the end, so a node's
    index is its place): it remakes the labels of the nodes whose value, visits or actions changed
    since the last call and appends the new nodes'."""

    __slots__ = ("_made", "_keys", "short", "hover", "edges", "label_ids", "_seen_rejected", "rejected",
                 "rejected_ids")

    def __init__(self) -> None:
        self._made: dict[str, tuple[float | None, int, int, int, tuple[str, str]]] = {}
        self._keys: list[tuple[float | None, int, int]] = []
        self.short: list[str] = []  # drawn label of each node, in node order
        self.hover: list[str] = []  # hover text of each node, in node order
        self.edges: list[tuple[str, str]] = []  # (parent, node) of every node but the root, in node order
        self.label_ids: list[str] = []  # each node's label box ("1.2 label"), in node order
        self._seen_rejected = 0
        self.rejected: list[Rejected] = []  # the rejected duplicates whose parent is in the tree
        self.rejected_ids: list[str] = []  # their ids ("1.2~3"), in the same order

    def __call__(self, node: NodeView, index: int) -> tuple[str, str]:
        """The drawn label and the hover text ("#12 1.3.2 click(1228, 107) V=+0.34 N=3")."""
        made = self._made.get(node.id)
        key = (node.value, index, len(node.actions), node.n)
        if made is not None and made[:4] == key:
            return made[4]
        labels = _labels(node, index)
        self._made[node.id] = (*key, labels)
        return labels

    def update(self, nodes: Sequence[NodeView], rejected: Sequence[Rejected] = (), known: Iterable[str] = ()) -> None:
        """Bring ``short``, ``hover`` and ``edges`` to ``nodes`` (the tree's nodes in order, a superset
        of the last call's), and ``rejected`` to the duplicates (a list that only grows) hung on a node
        of ``known``."""
        known = known if isinstance(known, (set, dict)) else set(known)
        new = [r for r in rejected[self._seen_rejected:] if r.parent in known]
        self.rejected += new
        self.rejected_ids += [r.id for r in new]
        self._seen_rejected = len(rejected)
        keys = [(n.value, n.n, len(n.actions)) for n in nodes]
        short, hover = self.short, self.hover
        for i in [i for i, (k, old) in enumerate(zip(keys, self._keys)) if k != old]:
            short[i], hover[i] = _labels(nodes[i], i + 1)
        for i in range(len(self._keys), len(nodes)):
            node = nodes[i]
            made = _labels(node, i + 1)
            short.append(made[0]), hover.append(made[1]), self.label_ids.append(f"{node.id} label")
            if node.parent is not None:
                self.edges.append((node.parent, node.id))
        self._keys = keys


def _labels(node: NodeView, index: int) -> tuple[str, str]:
    return short_label(node, index), f"#{index} {node_label(node)}"


def _marked(state: TreeState, findings: Iterable[Any], diverged: str | None) -> dict[str, list[str]]:
    """kind -> the nodes with that halo."""
    final, best = set(state.final_path), [n for n in state.best_path if n in state.nodes]
    found = dict.fromkeys(n for f in findings for n in f.nodes if n in state.nodes)
    return {"diverged": [diverged] if diverged in state.nodes else [], "finding": list(found),
            "failed": [n.id for n in state.nodes.values() if n.abandoned or n.invalid or n.discarded],
            "accepted": [state.accepted] if state.accepted else [],
            "best": [n for n in best if n not in final] if final else [],  # where the best path differs
            "path": [n for n in (state.final_path or best) if n in state.nodes]}


def tree_rows(state: TreeState, labels: Labels | None = None, findings: Iterable[Any] = (),
              diverged: str | None = None) -> list[GraphRow]:
    """The whole tree as it stands, in one graph entity (so that nothing draws a box over it): halos
    first (where another trace first differs, the nodes a finding names, failed and accepted nodes,
    where the best path differs from the final path, the final path), then the rejected duplicates hung below their parents, the nodes coloured by value and
    sized by visits, and a label below each node ("#index verb V"). Each snapshot is logged whole, so
    the latest at a time is the tree at that time."""
    nodes = list(state.nodes.values())
    made = labels if labels is not None else Labels()
    made.update(nodes, state.rejected, state.nodes)
    visits = visit_radii([n.n for n in nodes])
    radius = dict(zip(state.nodes, visits.tolist()))
    ids: list[str] = []  # halos first, then the rejected duplicates, each naming itself on hover
    anchors: list[str] = []
    colours: list[Rgba] = []
    radii: list[float] = []
    marked = _marked(state, findings, diverged)
    for kind, colour, scale in HALOS:
        on = marked[kind]
        ids += [f"{n} {kind}" for n in on]
        anchors += on
        colours += [colour] * len(on)
        radii += [radius[n] * scale for n in on]
    rejected = made.rejected
    halos = len(ids)
    ids += made.rejected_ids
    anchors += [r.parent for r in rejected]
    colours += [REJECTED] * len(rejected)
    radii += [3.0] * len(rejected)
    offsets = np.zeros((len(ids), 2), dtype=np.float32)
    offsets[halos:] = [(14.0 * (r.slot + 1), 34.0) for r in rejected] if rejected else 0.0
    texts = ids
    node_ids = list(state.nodes)
    edges = made.edges + [(r.parent, i) for r, i in zip(rejected, made.rejected_ids)]
    value_rgba = value_colors([n.value for n in nodes])
    node_offsets = np.zeros((len(nodes), 2), dtype=np.float32)
    tree = GraphRow(TREE, ids + node_ids, anchors + node_ids, np.concatenate([offsets, node_offsets]),
                    np.concatenate([packed(colours), value_rgba]) if ids else value_rgba,
                    np.concatenate([np.asarray(radii, dtype=np.float32), visits]).astype(np.float32),
                    texts + made.hover, edges, "directed")
    node_offsets[:, 1] = visits + _LABEL_DY
    labels_row = GraphRow(TREE_LABELS, list(made.label_ids), node_ids, node_offsets,
                          np.repeat(packed([TEXT_LABEL]), len(nodes)), np.zeros(len(nodes), dtype=np.float32), list(made.short),
                          None, show_labels=True)
    return [tree, labels_row]


def tree_logs(state: TreeState, positions: Positions, findings: Iterable[Any] = ()) -> list[tuple[str, list[Any]]]:
    """``tree_rows`` as (entity, archetypes) pairs at the given positions."""
    return [(row.entity, row.archetypes(positions)) for row in tree_rows(state, findings=findings)]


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
        pinned = {NODE_TIMELINE: 0}  # the latest tree beside whichever node is chosen
        place = _placer(positions)
        nodes = {shown: Rows(rr.GraphNodes, self._NODES, pinned=pinned, show_labels=shown) for shown in (False, True)}
        edges = {t: Rows(rr.GraphEdges, ("edges",), pinned=pinned, graph_type=t) for t in ("directed", "undirected")}
        for at, row in self.pending:
            nodes[row.show_labels].add(row.entity, at, len(row.ids), node_ids=row.ids, positions=place(row),
                      colors=row.colors, radii=row.radii, labels=row.labels)
            if row.edges is not None:
                edges[row.graph_type].add(row.entity, at, len(row.edges), edges=row.edges)
        self.pending = []
        return sum(n.send(rec) for n in nodes.values()) + sum(e.send(rec) for e in edges.values())


def _placer(positions: Positions) -> Any:
    """``GraphRow.positions`` for many rows at one layout: the layout as one array, each row's anchors
    looked up by index (a row naming a node the layout lacks is placed the general way)."""
    row_of = {node: i for i, node in enumerate(positions)}
    table = np.array(list(positions.values()), dtype=np.float32).reshape(-1, 2)

    def place(row: GraphRow) -> np.ndarray:
        try:
            ix = np.fromiter(map(row_of.__getitem__, row.anchors), dtype=np.intp, count=len(row.anchors))
        except KeyError:
            return row.positions(positions)
        xy = table[ix]
        if row.offsets is not None and len(row.offsets):
            xy += np.asarray(row.offsets, dtype=np.float32).reshape(-1, 2)
        return xy
    return place
