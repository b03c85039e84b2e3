"""The entity paths of an alpha-trace recording, in one place (the logger, blueprint and tests share them)."""

from __future__ import annotations

__all__ = ["APPLICATION_ID", "TIMELINES", "TREE", "TREE_PATH", "TREE_REJECTED", "TREE_MARKS", "TREE_FINDINGS", "NODES",
           "TRAJECTORY", "TRAJECTORY_SCREEN", "TRAJECTORY_ACTION", "TRAJECTORY_STEP", "METRICS", "SELECTION_UCT",
           "SELECTION_Q", "LOG", "RUN", "EXPLAIN", "PROMPTS", "node_entity", "node_screen", "node_action",
           "node_doc"]

APPLICATION_ID = "alpha-trace"
TIMELINES = ("iteration", "seq", "step")  # step: the final trajectory's action index

TREE = "tree"  # GraphNodes + GraphEdges of every node
TREE_PATH = "tree/path"  # halo over the best path (the final path once the run ends)
TREE_REJECTED = "tree/rejected"  # candidates φ rejected as duplicates, hung off their parents
TREE_MARKS = "tree/marks"  # halos: abandoned or invalid (red), the accepted terminal (blue)
TREE_FINDINGS = "tree/findings"  # halos over the nodes `explain` names
NODES = "nodes"
TRAJECTORY = "trajectory"
TRAJECTORY_SCREEN = "trajectory/screen"
TRAJECTORY_ACTION = "trajectory/action"
TRAJECTORY_STEP = "trajectory/step"
METRICS = "metrics"  # best_value, root_q, tree_size
SELECTION_UCT = "selection/uct"  # one series per child: its Alpha-UCT value when its parent was descended
SELECTION_Q = "selection/q"
LOG = "log"
RUN = "run"
EXPLAIN = "explain"
PROMPTS = "prompts"  # the system prompt of each purpose, once


def node_entity(node_id: str) -> str:
    return f"{NODES}/{node_id}"


def node_screen(node_id: str) -> str:
    return f"{NODES}/{node_id}/screen"


def node_action(node_id: str) -> str:
    return f"{NODES}/{node_id}/action"


def node_doc(node_id: str, which: str) -> str:
    """which: "expansion" (the reflection on the node, its candidates and their scores, every call)."""
    return f"{NODES}/{node_id}/{which}"
