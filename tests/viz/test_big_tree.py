"""Big trees in an export, read back with rerun.chunk: every node and edge of a 5,000-node tree is in the
recording, the tree snapshots stay a bounded multiple of the final tree, and scrubbing the iteration
timeline shows a tree the search really had then."""

from __future__ import annotations

import warnings
from pathlib import Path

import pyarrow.compute as pc
import pytest
import rerun as rr
from rerun.chunk import RrdReader

from recorder import TraceReader
from tests.recorder.trace_factory import synthetic_run
from tests.viz.rrd import latest, of, rows
from viz import NODE_TIMELINE, TREE, export_rrd
from viz.columns import Rows
from viz.state import TreeState
from viz.treeview import Labels, _placer, tree_rows

IDS = "GraphNodes:node_ids"
EDGES = "GraphEdges:edges"


def _nodes(ids: list[str]) -> set[str]:
    """The tree's node instances (not its halos, "1.2 path", nor its rejected duplicates, "1.2~1")."""
    return {i for i in ids if " " not in i and "~" not in i}


def _export(path: Path, out: Path) -> list:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        export_rrd(path, out)
    assert not [w for w in caught if "Rerun" in type(w.message).__name__], [str(w.message) for w in caught]
    return rows(str(out))


def assert_snapshots_follow_the_search(got: list, reader: TraceReader, growth: int) -> None:
    """At every iteration the tree shown is one the search had by then (only nodes created by then), at
    most 1/(growth + 1) smaller than the tree of that iteration; the node timeline's tree is the whole
    tree with every parent edge; all snapshots together hold at most growth + 2 times its nodes."""
    nodes = reader.nodes()
    everything = set(nodes.id)
    for i in range(int(nodes.iteration.max()) + 1):
        made = set(nodes.id[nodes.iteration <= i])
        shown = _nodes(latest(got, TREE, IDS, "iteration", i).values(IDS))
        assert shown <= made, f"iteration {i}: nodes from later iterations"
        assert len(shown) * (growth + 1) >= len(made) * growth, f"iteration {i}: {len(shown)} of {len(made)}"
    whole = latest(got, TREE, IDS, NODE_TIMELINE, 0)
    assert _nodes(whole.values(IDS)) == everything
    edges = {(e["first"], e["second"]) for e in latest(got, TREE, EDGES, NODE_TIMELINE, 0).values(EDGES)
             if "~" not in e["second"]}
    assert edges == {(p, c) for c, p in zip(nodes.id, nodes.parent) if p}
    held = sum(len(_nodes(r.values(IDS))) for r in of(got, TREE, IDS))
    assert held <= (growth + 2) * len(everything)


def test_an_export_skips_snapshots_while_the_tree_has_hardly_grown(tmp_path, monkeypatch):
    """With a growth step of 1/2 a 20-iteration run leaves some iterations' snapshots out, and what the
    iteration timeline shows still follows the search."""
    import viz.logger

    monkeypatch.setattr(viz.logger, "TREE_GROWTH", 2)
    trace = synthetic_run(iterations=20, expansion=3).write(tmp_path / "t.mcap")
    counts = export_rrd(trace, tmp_path / "t.rrd")
    assert counts["tree_snapshots"] < 20  # one per iteration, the root and the end would be 22
    assert_snapshots_follow_the_search(rows(str(tmp_path / "t.rrd")), TraceReader(trace), growth=2)


def test_remembered_labels_and_edges_give_the_snapshots_made_afresh(small_trace):
    """A snapshot made with the labels kept since the last one equals one made from nothing, at every
    event of a real trace; and the rows placed from one layout array sit where each row's own lookup puts them."""
    state, kept = TreeState(), Labels()
    for event in TraceReader(small_trace).events():
        state.apply(event)
        if not state.nodes:
            continue
        for a, b in zip(tree_rows(state, kept), tree_rows(state)):
            assert (a.entity, a.ids, a.anchors, a.labels, a.edges) == (b.entity, b.ids, b.anchors, b.labels, b.edges)
            for x, y in ((a.offsets, b.offsets), (a.colors, b.colors), (a.radii, b.radii)):
                assert (x == y).all()
    positions = {n: (float(i), float(-i)) for i, n in enumerate(state.nodes)}
    place = _placer(positions)
    for row in tree_rows(state):
        assert (place(row) == row.positions(positions)).all()
    partial = dict(list(positions.items())[1:])  # a layout without the root: the general lookup, at (0, 0)
    for row in tree_rows(state):
        assert (_placer(partial)(row) == row.positions(partial)).all()


def test_string_pairs_beyond_pyarrow_chunk_size_all_reach_the_recording(tmp_path):
    """Edges whose strings pass 2**24 bytes in one column (where pyarrow splits numpy unicode into chunks
    that Rerun's string pairs refuse) arrive whole."""
    per_row, ids = 300_000, 3  # 900,000 pairs of about 25 and 17 characters
    edges = Rows(rr.GraphEdges, ("edges",), graph_type="directed")
    for r in range(ids):
        edges.add("tree", (r, r), per_row,
                  edges=[(f"1.2.3.4.5.6.7.8.{r}", f"1.2.3.4.5.6.7.8.{r}.{k:07d}") for k in range(per_row)])
    rec = rr.RecordingStream("alpha-trace-test")
    rec.save(tmp_path / "edges.rrd")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        edges.send(rec)
    rec.flush()
    rec.disconnect()
    assert not caught, [str(w.message) for w in caught]
    lengths, last = [], None
    for chunk in RrdReader(tmp_path / "edges.rrd").stream():
        batch = chunk.to_record_batch()
        if EDGES in batch.schema.names:
            column = batch.column(EDGES)
            lengths += pc.list_value_length(column).to_pylist()
            last = column[len(column) - 1].values[per_row - 1].as_py()
    assert lengths == [per_row] * ids
    assert last == {"first": f"1.2.3.4.5.6.7.8.{ids - 1}", "second": f"1.2.3.4.5.6.7.8.{ids - 1}.{per_row - 1:07d}"}


@pytest.mark.slow
def test_a_five_thousand_node_tree_is_whole_in_the_recording(tmp_path):
    """700 iterations at K = 8 (about 5,300 nodes): the whole tree, every node and edge, beside every node,
    and every iteration's tree, from snapshots at most TREE_GROWTH + 2 times the tree."""
    from viz.logger import TREE_GROWTH

    trace = synthetic_run(iterations=700, expansion=8).write(tmp_path / "big.mcap")
    reader = TraceReader(trace)
    assert len(reader.nodes()) >= 5000
    assert_snapshots_follow_the_search(_export(trace, tmp_path / "big.rrd"), reader, TREE_GROWTH)
