"""The search's Scoreboard gives what walking the whole tree gives (outcome.final_leaf, best_value)
after every step of random searches: expansions scored and backed up (max and mean), abandoned ones,
dead ends, terminals of equal values and the oracle's raised values."""

from __future__ import annotations

import random

import pytest

from alpha_trace.search.backup import backpropagate
from alpha_trace.search.outcome import Scoreboard, best_value, final_leaf
from alpha_trace.tree import Tree

VALUES = (-0.5, 0.0, 0.1, 0.4, 0.4, 0.7, 0.9, 0.95)  # few, so that ties are common


def _search(seed: int, backup: str) -> tuple[int, int]:
    """One random search, checked after each expansion; returns (expansions, final leaves that were terminals)."""
    rng = random.Random(seed)
    tree, board, accept = Tree(), Scoreboard(), 0.9
    expansions = terminal_finals = 0
    for _ in range(rng.randrange(1, 40)):
        leaves = [n for n in tree.nodes.values() if not n.children and not n.terminal and not n.abandoned]
        if not leaves:
            break
        leaf = rng.choice(leaves)
        leaf.expanded = True
        children = [tree.add_child(leaf.id, ("click(1, 1)",), f"k{i}", 1) for i in range(rng.randrange(1, 4))]
        if rng.random() < 0.15:  # abandoned: the unscored children go, the leaf is open again
            for child in children:
                del tree.nodes[child.id]
            leaf.children.clear()
            leaf.expanded, leaf.abandoned = False, True
        else:
            values = []
            for child in children:
                child.terminal = rng.random() < 0.3
                v = rng.choice(VALUES)
                child.value, child.q, child.n, child.vmax = v, v, 1, v
                board.scored(child)
                values.append(v)
            backpropagate(tree, leaf.id, values, backup)
            terminal = next((c for c in children if c.terminal), None)
            if terminal is not None and rng.random() < 0.1:  # the oracle raises a terminal to accept
                terminal.value = max(terminal.value, accept)
                board.scored(terminal)
        expansions += 1
        expected = final_leaf(tree, accept)
        assert board.final_leaf(tree, accept) is expected, (seed, expansions)
        assert board.best_value() == best_value(tree)
        terminal_finals += expected.terminal
    return expansions, terminal_finals


@pytest.mark.parametrize("backup", ["max", "mean"])
def test_scoreboard_agrees_with_walking_the_tree(backup):
    runs = [_search(seed, backup) for seed in range(300)]
    assert sum(e for e, _ in runs) > 3000
    assert sum(t for _, t in runs) > 100  # the terminal rules were exercised, not only the Q descent


def test_scoreboard_before_any_node_is_scored():
    tree, board = Tree(), Scoreboard()
    assert board.best_value() == best_value(tree) == 0.0
    assert board.final_leaf(tree, 0.9) is final_leaf(tree, 0.9) is tree.root
