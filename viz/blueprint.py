"""The default viewer layout for debugging a failed task: the tree big, a screenshot beside it, the text below."""

from __future__ import annotations

from collections.abc import Sequence

import rerun.blueprint as rrb
from rerun.blueprint import archetypes as bpa

from viz.entities import (EXPLAIN, LOG, METRICS, RUN, SELECTION_UCT, TRAJECTORY, TREE, node_doc, node_entity)
from viz.state import ROOT

__all__ = ["default_blueprint", "tree_view"]


def tree_view(name: str = "search tree") -> rrb.GraphView:
    """The tree at its logged positions: every force of the graph layout is off, so nothing drifts."""
    return rrb.GraphView(origin=TREE, name=name,
                         force_link=bpa.ForceLink(enabled=False), force_many_body=bpa.ForceManyBody(enabled=False),
                         force_position=bpa.ForcePosition(enabled=False),
                         force_collision_radius=bpa.ForceCollisionRadius(enabled=False),
                         force_center=bpa.ForceCenter(enabled=False))


def default_blueprint(focus: str = ROOT, *, findings: Sequence[tuple[str, str]] = (),
                      timeline: str = "iteration") -> rrb.Blueprint:
    """The layout a recording opens with.

    Args:
        focus: the node shown beside the tree (the final path's end, where a failed run stopped).
        findings: (title, node) pairs, each given its own screenshot tab after the focus and trajectory.
        timeline: the timeline the time panel starts on.
    """
    parent = focus.rsplit(".", 1)[0] if "." in focus else None
    screens = [rrb.Spatial2DView(origin=node_entity(focus), name=f"node {focus}"),
               rrb.Spatial2DView(origin=TRAJECTORY, name="final trajectory (step)")]
    screens += [rrb.Spatial2DView(origin=node_entity(node), name=title) for title, node in findings[:4]]
    texts = [rrb.TextDocumentView(origin=EXPLAIN, name="explain")]
    if parent is not None:  # how the focus was proposed, and what the judge said of it
        texts.append(rrb.TextDocumentView(origin=node_doc(parent, "expansion"), name=f"expansion of {parent}"))
    texts += [rrb.TextDocumentView(origin=node_doc(focus, "expansion"), name=f"expansion of {focus}"),
              rrb.TextDocumentView(origin=f"{TRAJECTORY}/step", name="trajectory step"),
              rrb.TextDocumentView(origin=RUN, name="run")]
    lower = [rrb.TextLogView(origin=LOG, name="events"),
             rrb.TimeSeriesView(origin=METRICS, name="best value · root Q"),
             rrb.TimeSeriesView(origin=SELECTION_UCT, name="Alpha-UCT at selection")]
    layout = rrb.Vertical(
        rrb.Horizontal(tree_view(), rrb.Tabs(*screens, active_tab=0), column_shares=[3, 2]),
        rrb.Horizontal(rrb.Tabs(*texts, active_tab=0), rrb.Tabs(*lower, active_tab=0), column_shares=[3, 2]),
        row_shares=[3, 2])
    return rrb.Blueprint(layout, rrb.TimePanel(timeline=timeline, state="collapsed"), rrb.BlueprintPanel(state="collapsed"),
                         rrb.SelectionPanel(state="collapsed"), auto_views=False)
