"""The final path and the stop reason when nothing is selectable: read off the tree after the search."""

from __future__ import annotations

import heapq
import itertools
import math

from alpha_trace.tree import Node, Tree

__all__ = ["final_leaf", "best_value", "open_leaves", "stuck_reason", "Scoreboard"]


def open_leaves(tree: Tree) -> list[Node]:
    """The evaluated states the search could still have gone on from: non-terminal nodes without
    children (dead ends at ``max_depth`` and abandoned expansions included)."""
    return [n for n in tree.nodes.values() if n.parent is not None and n.n > 0 and not n.terminal and not n.children]


def final_leaf(tree: Tree, accept: float) -> Node:
    """The search's best belief, as DESIGN.md states it.

    1. An accepted terminal (value >= ``accept``), the highest one.
    2. Failing that the best terminal, but only if its value is at least the highest Q among the
       open leaves.
    3. Failing that the node reached from the root by following the highest Q among the evaluated
       non-terminal children (a terminal has lost to an open leaf by then).
    Ties go to the earliest node (creation order, then child order).
    """
    terminals = [n for n in tree.nodes.values() if n.terminal and n.n > 0]
    if terminals:
        best = max(terminals, key=lambda n: n.value)  # max keeps the first of equal values
        if best.value >= accept or best.value >= max((n.q for n in open_leaves(tree)), default=-math.inf):
            return best
    return _highest_q_descent(tree)


def _highest_q_descent(tree: Tree) -> Node:
    node = tree.root
    while True:
        ahead = [c for c in tree.children(node.id) if c.n > 0 and not c.terminal]
        if not ahead:
            return node
        node = max(ahead, key=lambda c: c.q)


def stuck_reason(tree: Tree, max_depth: int) -> str:
    """Why nothing is selectable: ``depth_limit`` when every open leaf sits at ``max_depth``,
    ``exhausted`` otherwise (terminals, abandoned expansions, or a mix)."""
    leaves = open_leaves(tree)
    return "depth_limit" if leaves and all(n.depth >= max_depth for n in leaves) else "exhausted"


def best_value(tree: Tree) -> float:
    values = [n.value for n in tree.nodes.values() if n.parent is not None and n.n > 0]
    return max(values) if values else 0.0


class Scoreboard:
    """``final_leaf`` and ``best_value`` kept up as the search scores nodes, so that asking after every
    iteration does not walk the whole tree (which made a long search quadratic in its nodes).

    The search tells it of every node it scores (``scored``: Q, N and V set, N > 0 from then on) and of
    a value raised afterwards (the oracle's). What it relies on, as the search runs: a scored node is
    never removed (an abandoned expansion removes only unscored children); nodes are scored in the
    order they were created, so the first of equal values is the one ``final_leaf`` keeps; and an open
    leaf's Q does not change while it is one (a backup updates the expanded node's path, whose nodes
    all have children by then). The heap's entries are checked when read, so a leaf that got children,
    or one whose Q moved, is passed over, and an abandoned expansion's node, open again, is found.
    """

    __slots__ = ("_best", "_terminal", "_leaves", "_order")

    def __init__(self) -> None:
        self._best: float | None = None
        self._terminal: Node | None = None  # the highest-valued scored terminal, first of equals
        self._leaves: list[tuple[float, int, Node]] = []  # (-Q, order, node) of scored non-terminals
        self._order = itertools.count()

    def scored(self, node: Node) -> None:
        """``node`` (not the root) now has N > 0 and its value, or its value was raised."""
        if self._best is None or node.value > self._best:
            self._best = node.value
        if node.terminal:
            if self._terminal is None or node.value > self._terminal.value:
                self._terminal = node
        else:
            heapq.heappush(self._leaves, (-node.q, next(self._order), node))

    def best_value(self) -> float:
        """``best_value(tree)``: the highest value among scored nodes (0.0 before any)."""
        return 0.0 if self._best is None else self._best

    def _open_q(self, tree: Tree) -> float:
        """The highest Q among the open leaves (``open_leaves``), -inf when there are none."""
        heap = self._leaves
        while heap:
            neg_q, _order, node = heap[0]
            alive = tree.nodes.get(node.id) is node
            if alive and not node.children and -neg_q == node.q:
                return node.q
            heapq.heappop(heap)
            if alive and node.q != -neg_q:  # its Q moved: keep it at the new one
                heapq.heappush(heap, (-node.q, next(self._order), node))
        return -math.inf

    def final_leaf(self, tree: Tree, accept: float) -> Node:
        """``final_leaf(tree, accept)``, without walking every node."""
        best = self._terminal
        if best is not None and (best.value >= accept or best.value >= self._open_q(tree)):
            return best
        return _highest_q_descent(tree)
