"""Alpha-UCT selection and backpropagation on hand-built trees, against values computed by hand."""

import math

import pytest

from alpha_trace.search.backup import backpropagate, new_value
from alpha_trace.search.selection import alpha_uct, select
from alpha_trace.tree import Tree


def _tree(children):
    """Root expanded with children given as (value/q, n, terminal)."""
    tree = Tree()
    tree.root.expanded = True
    for q, n, terminal in children:
        node = tree.add_child("1", ("wait()",), "wait()", 1)
        node.q = node.value = node.vmax = q
        node.n, node.terminal = n, terminal
    return tree


def test_alpha_uct_formula_by_hand():
    # Q_max + c * sqrt(sum N / (N + 1))
    assert alpha_uct(0.5, 1, 4, 1.0) == pytest.approx(0.5 + math.sqrt(4 / 2))
    assert alpha_uct(-0.2, 3, 3, 0.5) == pytest.approx(-0.2 + 0.5 * math.sqrt(3 / 4))


def test_selection_picks_hand_computed_argmax_with_n1_children():
    # N = (1, 1, 2): sum 4. UCT: 0.3+1*sqrt(4/2)=1.714, 0.5+1.414=1.914, 0.6+1*sqrt(4/3)=1.755
    tree = _tree([(0.3, 1, False), (0.5, 1, False), (0.6, 2, False)])
    sel = select(tree, c=1.0, backup="max")
    assert sel.leaf == "1.2"
    ucts = [cand.uct for cand in sel.steps[0].candidates]
    assert ucts == pytest.approx([0.3 + math.sqrt(2), 0.5 + math.sqrt(2), 0.6 + math.sqrt(4 / 3)])


def test_terminal_child_is_never_selected_even_with_the_best_value():
    tree = _tree([(0.99, 1, True), (-0.5, 1, False)])
    sel = select(tree, c=0.0, backup="max")
    assert sel.leaf == "1.2"
    assert sel.steps[0].candidates[0].uct is None and not sel.steps[0].candidates[0].selectable


def test_ties_break_to_the_earliest_child():
    tree = _tree([(0.2, 1, False), (0.2, 1, False)])
    assert select(tree, c=0.7, backup="max").leaf == "1.1"


def test_root_with_only_terminal_children_is_exhausted():
    tree = _tree([(0.1, 1, True), (0.2, 1, True)])
    sel = select(tree, c=1.0, backup="max")
    assert sel.leaf is None and tree.root.exhausted


def test_mean_backup_selects_by_running_mean_not_subtree_max():
    tree = _tree([(0.0, 1, False), (0.1, 1, False)])
    a = tree["1.1"]
    a.vmax, a.q = 0.9, 0.0  # one great descendant, poor mean
    assert select(tree, c=0.0, backup="max").leaf == "1.1"
    assert select(tree, c=0.0, backup="mean").leaf == "1.2"


def _chain():
    tree = Tree()
    a = tree.add_child("1", ("click(1, 1)",), "k", 1)
    a.q = a.value = a.vmax = 0.2
    a.n = 1
    tree.root.q, tree.root.n = 0.2, 1
    return tree


def test_max_backup_on_known_tree():
    tree = _chain()
    v_new, updates = backpropagate(tree, "1.1", [0.5, -0.3], "max")
    assert v_new == 0.5
    assert [(u.node, u.q_before, u.n_before, u.q_after, u.n_after) for u in updates] == [
        ("1", 0.2, 1, 0.5, 2), ("1.1", 0.2, 1, 0.5, 2)]
    v_new, _ = backpropagate(tree, "1.1", [0.1], "max")
    assert tree["1.1"].q == 0.5 and tree["1.1"].n == 3  # max never falls


def test_mean_backup_on_known_tree():
    tree = _chain()
    v_new, updates = backpropagate(tree, "1.1", [0.5, -0.3], "mean")
    assert v_new == pytest.approx(0.1)
    # running mean: 0.2 + (0.1 - 0.2) / 2 = 0.15
    assert [u.q_after for u in updates] == pytest.approx([0.15, 0.15])
    assert [u.n_after for u in updates] == [2, 2]


def test_root_starts_so_that_first_backup_sets_its_value():
    tree = Tree()
    backpropagate(tree, "1", [0.4, 0.2], "mean")
    assert tree.root.q == pytest.approx(0.3) and tree.root.n == 1
    tree = Tree()
    backpropagate(tree, "1", [-0.4, -0.6], "max")
    assert tree.root.q == pytest.approx(-0.4)


def test_new_value_rejects_empty():
    with pytest.raises(ValueError):
        new_value([], "max")
