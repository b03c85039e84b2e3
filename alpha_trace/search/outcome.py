"""The final path and the outcome: chosen after the search, evaluated once."""

from __future__ import annotations

from alpha_trace.tree import Node, Tree

__all__ = ["final_leaf", "best_value"]


def final_leaf(tree: Tree) -> Node:
    """The accepted terminal; failing that the best terminal; failing that the leaf reached by
    following the highest Q from the root (ties to the earliest child)."""
    terminals = [n for n in tree.nodes.values() if n.terminal and n.n > 0]
    if terminals:
        return max(terminals, key=lambda n: n.value)  # an accepted one has the top value; ties keep the first
    node = tree.root
    while node.children:
        evaluated = [c for c in tree.children(node.id) if c.n > 0]
        if not evaluated:
            break
        node = max(evaluated, key=lambda c: c.q)
    return node


def best_value(tree: Tree) -> float:
    values = [n.value for n in tree.nodes.values() if n.parent is not None and n.n > 0]
    return max(values) if values else 0.0
