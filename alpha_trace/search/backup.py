"""Backpropagation: max or mean, as DESIGN.md's semantics state it."""

from __future__ import annotations

from alpha_trace.events import NodeUpdate
from alpha_trace.tree import Tree

__all__ = ["new_value", "backpropagate"]


def new_value(values: list[float], backup: str) -> float:
    """V_new: the best new child's value (max) or the mean of the new children's values (mean)."""
    if not values:
        raise ValueError("no child values to back up")
    return max(values) if backup == "max" else sum(values) / len(values)


def backpropagate(tree: Tree, node_id: str, values: list[float], backup: str) -> tuple[float, tuple[NodeUpdate, ...]]:
    """Update every node from the root down to the expanded node; the new children keep their own
    values (Q = V, N = 1). Returns V_new and the updates."""
    v_new = new_value(values, backup)
    best_child = max(values)
    updates = []
    for node in tree.path(node_id):
        q0, n0 = node.q, node.n
        node.n = n0 + 1
        if backup == "max":
            node.q = max(q0, v_new)
        else:
            node.q = q0 + (v_new - q0) / node.n
        node.vmax = max(node.vmax, best_child)
        updates.append(NodeUpdate(node=node.id, q_before=q0, n_before=n0, q_after=node.q, n_after=node.n))
    return v_new, tuple(updates)
