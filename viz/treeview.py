"""The tree as Rerun graph entities: nodes coloured by value and sized by visits, and the halos that mark them."""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np
import rerun as rr

from viz.entities import TREE, TREE_FINDINGS, TREE_MARKS, TREE_PATH, TREE_REJECTED
from viz.palette import ACCEPTED, FAILED, FINDING, PATH, REJECTED, Rgba, packed, value_colors, visit_radii
from viz.state import NodeView, TreeState

__all__ = ["Positions", "LABEL_CHARS", "node_label", "tree_logs", "finding_logs"]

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


def _pos(positions: Positions, node_id: str) -> tuple[float, float]:
    return positions.get(node_id, (0.0, 0.0))


def _halos(nodes: Sequence[NodeView], positions: Positions, colours: Sequence[Rgba] | Rgba,
           labels: Sequence[str]) -> rr.GraphNodes:
    """Translucent circles larger than the nodes they sit on (same ids, in their own entity)."""
    if colours and isinstance(colours[0], int):
        colours = [colours] * len(nodes)  # type: ignore[list-item]
    return rr.GraphNodes([n.id for n in nodes],
                         positions=np.array([_pos(positions, n.id) for n in nodes], dtype=np.float32).reshape(-1, 2),
                         colors=packed(colours),
                         radii=visit_radii([n.n for n in nodes]) * _HALO, labels=list(labels),
                         show_labels=False)


def tree_logs(state: TreeState, positions: Positions) -> list[tuple[str, list[Any]]]:
    """(entity, archetypes) pairs for the whole tree as it stands: every node, the best (or final) path,
    the rejected duplicates and the failed and accepted marks. Each entity is logged whole, so the
    latest snapshot at a time is the tree at that time."""
    nodes = list(state.nodes.values())
    ids = [n.id for n in nodes]
    xy = np.array([_pos(positions, i) for i in ids], dtype=np.float32).reshape(-1, 2)
    out: list[tuple[str, list[Any]]] = [(TREE, [
        rr.GraphNodes(ids, positions=xy, colors=value_colors([n.value for n in nodes]),
                      radii=visit_radii([n.n for n in nodes]), labels=[node_label(n) for n in nodes],
                      show_labels=False),
        rr.GraphEdges(_edges([(n.parent, n.id) for n in nodes if n.parent is not None]), graph_type="directed"),
    ])]
    path = [state.nodes[i] for i in state.best_path if i in state.nodes]
    out.append((TREE_PATH, [
        _halos(path, positions, PATH, [f"path: {node_label(n)}" for n in path]),
        rr.GraphEdges(_edges([(a.id, b.id) for a, b in zip(path, path[1:])]), graph_type="undirected"),
    ]))
    rejected = state.rejected
    anchors = sorted({r.parent for r in rejected if r.parent in state.nodes})
    rej_xy = []
    for r in rejected:
        x, y = _pos(positions, r.parent)
        rej_xy.append((x + 14.0 * (r.slot + 1), y + 34.0))
    out.append((TREE_REJECTED, [
        rr.GraphNodes([*anchors, *(r.id for r in rejected)],
                      positions=np.array([*(_pos(positions, a) for a in anchors), *rej_xy],
                                         dtype=np.float32).reshape(-1, 2),
                      colors=packed([(0, 0, 0, 0)] * len(anchors) + [REJECTED] * len(rejected)),
                      radii=np.array([0.5] * len(anchors) + [3.0] * len(rejected), dtype=np.float32),
                      labels=[""] * len(anchors) + [f"{r.id} duplicate of slot {r.duplicate_of}"
                                                     f"{' (' + r.twin + ')' if r.twin else ''}: {r.action}"
                                                     for r in rejected],
                      show_labels=False),
        rr.GraphEdges(_edges([(r.parent, r.id) for r in rejected if r.parent in state.nodes]),
                      graph_type="undirected"),
    ]))
    failed = [n for n in nodes if n.abandoned or n.invalid or n.discarded]
    accepted = [state.nodes[state.accepted]] if state.accepted else []
    why = [("abandoned" if n.abandoned else "invalid action" if n.invalid else "discarded") for n in failed]
    out.append((TREE_MARKS, [_halos(failed + accepted, positions, [FAILED] * len(failed) + [ACCEPTED] * len(accepted),
                                    [f"{w}: {n.id}" for w, n in zip(why, failed)]
                                    + [f"accepted terminal: {n.id}" for n in accepted])]))
    return out


def finding_logs(state: TreeState, findings: Iterable[Any], positions: Positions) -> tuple[str, list[Any]]:
    """Orange halos over every node an explain finding names, labelled with the findings' kinds."""
    kinds: dict[str, list[str]] = {}
    for f in findings:
        for n in f.nodes:
            if n in state.nodes:
                kinds.setdefault(n, []).append(f.kind)
    nodes = [state.nodes[n] for n in kinds]
    return (TREE_FINDINGS, [_halos(nodes, positions, FINDING,
                                   [f"{n.id}: {', '.join(dict.fromkeys(kinds[n.id]))}" for n in nodes])])
