"""export_rrd on a real trace, read back with rerun.chunk and pyarrow: the counts must match the trace's."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from alpha_trace.events import NodeExpanded
from recorder import TraceReader
from tests.viz.panels import assert_every_node_reachable, indexes, shown, text
from tests.viz.rrd import blueprint_views, latest, of, rows, visual_bounds
from viz import (EXPLAIN, NODE_EXPANSION, NODE_MARKS, NODE_PROPOSAL, NODE_SCREEN, NODE_STATS, NODE_SUMMARY,
                 NODE_TIMELINE, TRAJECTORY_SCREEN, TRAJECTORY_STEP, TREE, TREE_LABELS, OutputError, export_rrd,
                 tree_layout)

IDS = "GraphNodes:node_ids"


@pytest.fixture(scope="module")
def trace(small_trace: Path) -> TraceReader:
    return TraceReader(small_trace)


@pytest.fixture(scope="module")
def all_rows(small_rrd: tuple[Path, dict]) -> list:
    return rows(str(small_rrd[0]))


def _nodes(ids: list[str]) -> list[str]:
    """The tree's node instances (not its halos, "1.2 path", nor its rejected duplicates, "1.2~1")."""
    return [i for i in ids if " " not in i and "~" not in i]


def test_graph_nodes_at_each_iteration_are_the_nodes_created_so_far(trace, all_rows):
    nodes = trace.nodes()
    last = int(nodes.iteration.max())
    assert last >= 2
    for i in range(0, last + 1):
        row = latest(all_rows, TREE, IDS, "iteration", i)
        assert row is not None, f"no tree at iteration {i}"
        expected = set(nodes.id[nodes.iteration <= i])
        assert set(_nodes(row.values(IDS))) == expected, f"iteration {i}"
    edges = latest(all_rows, TREE, "GraphEdges:edges", "iteration", last).values("GraphEdges:edges")
    edges = [e for e in edges if "~" not in e["second"]]  # not the rejected duplicates' edges
    assert len(edges) == len(nodes) - 1  # a tree: every node but the root has its parent edge
    assert {(e["first"], e["second"]) for e in edges} == {(p, c) for c, p in zip(nodes.id, nodes.parent) if p}


def test_nodes_keep_their_positions_while_the_tree_grows(trace, all_rows):
    trees = list(of(all_rows, TREE, IDS))
    assert len(trees) >= 3
    final = {n: tuple(p) for n, p in zip(trees[-1].values(IDS), trees[-1].values("GraphNodes:positions"))
             if n in _nodes([n])}
    for row in trees:
        for n, p in zip(row.values(IDS), row.values("GraphNodes:positions")):
            anchor = n.split(" ")[0]
            if "~" not in n:
                assert tuple(p) == final[anchor]  # a node, and each halo on it, stays put
    root = final["1"]
    children = [final[n] for n in final if n.count(".") == 1]
    assert all(y > root[1] for _, y in children)  # depth runs down
    assert len({x for x, _ in children}) == len(children)  # siblings run across
    assert sorted(children) == [final[n] for n in sorted((n for n in final if n.count(".") == 1),
                                                          key=lambda n: int(n.split(".")[1]))]


def test_every_node_panel_is_at_its_index_on_the_node_timeline(trace, all_rows, small_rrd):
    """One fixed entity per panel, one row per node (plus the focus at index 0): each node's screenshot
    once, with its bytes untouched, and its marks, summary, proposal and selections at the same index."""
    assert assert_every_node_reachable(all_rows, trace, focus=trace.run_finished.final_path[-1]) == len(trace.nodes())
    images = list(of(all_rows, NODE_SCREEN, "EncodedImage:blob"))
    assert len(images) == len(trace.nodes()) + 1 == small_rrd[1]["images"] + 1  # the focus again at #0
    assert not [r for r in all_rows if r.entity.startswith("nodes/")]  # no entity per node
    for entity in (NODE_SUMMARY, NODE_PROPOSAL, NODE_STATS, NODE_EXPANSION):
        assert sorted(r.times[NODE_TIMELINE] for r in of(all_rows, entity)) == list(range(len(trace.nodes()) + 1))


def test_a_node_without_an_action_clears_the_marks_of_the_one_before(trace, all_rows):
    index = indexes(trace)
    assert shown(all_rows, NODE_MARKS, "Points2D:positions", index["1"]).values("Points2D:positions") == []
    clicks = [(n, a[0]) for n, a in zip(trace.nodes().id, trace.nodes().actions) if len(a) and a[0].startswith("click(")]
    for n, act in clicks:
        x, y = (int(v) for v in act[len("click("):-1].split(","))
        row = shown(all_rows, NODE_MARKS, "Points2D:positions", index[n])
        assert tuple(row.values("Points2D:positions")[0]) == (x, y) and row.values("Points2D:labels")[0] == act


def test_an_expansion_shows_its_reflection_candidates_and_other_calls(trace, all_rows):
    index = indexes(trace)
    root = text(all_rows, NODE_EXPANSION, index["1"])
    judged = next(e for e in trace.events() if type(e).__name__ == "NodeEvaluated" and e.node == "1")
    for child, score in zip(judged.children, judged.scores):
        assert f"node {child} | {score:+.3f}" in root  # the judge's score beside the candidate it scored
    reflected = next(e for e in trace.events() if type(e).__name__ == "ReflectionMade")
    assert f"## Reflection: {reflected.case}" in text(all_rows, NODE_EXPANSION, index[reflected.node])
    child = next(c for c in trace.nodes().id if c.startswith(reflected.node + ".") and c.count(".") == reflected.node.count(".") + 1)
    planned = text(all_rows, NODE_SUMMARY, index[child])  # the reflection its child was planned under
    assert f"(on #{index[reflected.node]} `{reflected.node}`)" in planned and reflected.case in planned


_REFERENCE = re.compile(r"^(?P<what>\*\*prompt\*\*|[^\n]*?) — same as (?:“(?P<as>[^”\n]+)” )?in (?P<doc>[^,\n]+), "
                        r"(?P<where>[^\n]+)$")
_HEADING = re.compile(r"^### (?P<where>.+?)(?: · attempt \d+)? · \w+$", re.M)
_FENCE = re.compile(r"^(`{3,})text\n(.*?)\n\1$", re.M | re.S)
_PLACE = re.compile(r"^node #(?P<k>\d+) (?P<which>proposal|expansion)$")


class _Docs:
    """The proposal and expansion documents of a recording, read the way a user reads them: a reference
    to where a prompt or a prompt section was shown ("node #12 proposal, plan · sample 0") is followed
    there, at that index of the node timeline."""

    def __init__(self, all_rows: list) -> None:
        self.rows = all_rows
        self.followed = {"prompt": 0, "section": 0}

    def doc(self, place: str) -> str:
        m = _PLACE.match(place)
        assert m is not None, place
        return text(self.rows, NODE_PROPOSAL if m["which"] == "proposal" else NODE_EXPANSION, int(m["k"]))

    def calls(self, place: str) -> list[tuple[str, str]]:
        """(where, block) of every call in the document, in order."""
        body = self.doc(place)
        heads = list(_HEADING.finditer(body))
        return [(m["where"], body[m.start():heads[i + 1].start() if i + 1 < len(heads) else len(body)])
                for i, m in enumerate(heads)]

    def prompt(self, block: str) -> str:
        """A call's prompt in full, every reference in it followed."""
        ref = re.search(r"^\*\*prompt\*\* — same as .*$", block, re.M)
        if ref is not None:
            self.followed["prompt"] += 1
            return self._at(_REFERENCE.match(ref[0]))
        shown_text = _FENCE.search(block, block.index("**prompt**")).group(2)
        parts = shown_text.split("\n## ")
        for i, part in enumerate(parts):
            head, _, rest = part.partition("\n")
            ref = _REFERENCE.match(head)
            if ref is not None and not rest:
                self.followed["section"] += 1
                target = self._at(ref).split("\n## ")
                name = ref["as"] or (ref["what"] if i == 0 else "## " + ref["what"])
                bodies = [p.partition("\n")[2] for j, p in enumerate(target)
                          if (p.partition("\n")[0] if j == 0 else "## " + p.partition("\n")[0]) == name]
                assert bodies, f"{ref[0]}: no section {name!r} there"
                parts[i] = f"{ref['what']}\n{bodies[0]}"
        return "\n## ".join(parts)

    def _at(self, ref: re.Match) -> str:
        where, block = next(c for c in self.calls(ref["doc"]) if c[0] == ref["where"])
        return self.prompt(block)


def test_every_call_prompt_and_answer_can_be_read_from_a_node_panel(trace, all_rows):
    """Each call is in one document: a child's proposal (its plan, ground and narrate calls) or the
    expanded node's expansion (reflect, judge, and the calls of rejected candidates). A repeated prompt
    or long prompt section is shown in full once; a later occurrence names the document (a node's index)
    and the call in it. Following those references gives back every call's prompt exactly."""
    index = indexes(trace)
    docs = _Docs(all_rows)
    slot = {(e.node, c.slot): c.child for e in trace.iter_events([NodeExpanded]) for c in e.candidates if c.child}
    seen = 0
    for call in trace.iter_events(["LLMCalled"]):
        child = slot.get((call.node, call.sample)) if call.purpose in ("plan", "ground", "narrate") else None
        place = f"node #{index[child]} proposal" if child else f"node #{index[call.node]} expansion"
        blocks = [b for w, b in docs.calls(place) if w.startswith(f"{call.purpose} · sample {call.sample}")
                  and (not call.chunk_step or f"step {call.chunk_step}" in w)]
        assert blocks, (place, call.purpose, call.sample)
        user = "\n\n".join(_texts(m) for m in call.messages if m["role"] != "system")
        assert any(docs.prompt(b) == user.rstrip() and call.response.strip() in b for b in blocks), (place, call.purpose)
        seen += 1
    assert seen and docs.followed["prompt"] > 0 and docs.followed["section"] > 0, docs.followed


def _texts(message: dict) -> str:
    content = message["content"]
    return content if isinstance(content, str) else "\n".join(p["text"] for p in content if p["type"] == "text")


def test_trajectory_is_an_image_sequence_on_the_step_timeline(trace, all_rows):
    finished = trace.run_finished
    frames = list(of(all_rows, TRAJECTORY_SCREEN, "EncodedImage:blob"))
    assert sorted(r.times["step"] for r in frames) == list(range(len(finished.final_actions) + 1))
    assert len(list(of(all_rows, TRAJECTORY_STEP))) == len(frames)
    final_node_shot = dict(zip(trace.nodes().id, trace.nodes().screenshot))[finished.final_path[-1]]
    last = max(frames, key=lambda r: r.times["step"])
    assert last.blob() == trace.screenshot(final_node_shot)


def test_one_tree_entity_marks_the_path_and_hangs_the_rejected_duplicates(trace, all_rows):
    finished = trace.run_finished
    tree = latest(all_rows, TREE, IDS, NODE_TIMELINE, 0)
    ids = tree.values(IDS)
    assert [i.split(" ")[0] for i in ids if i.endswith(" path")] == list(finished.final_path)
    rejected = [(e.node, c.slot) for e in trace.iter_events([NodeExpanded]) for c in e.candidates
                if c.duplicate_of is not None]
    assert {i for i in ids if "~" in i} == {f"{n}~{s}" for n, s in rejected}
    labels = latest(all_rows, TREE_LABELS, IDS, NODE_TIMELINE, 0)
    index = indexes(trace)
    assert dict(zip(labels.values(IDS), labels.values("GraphNodes:labels"))).get("1 label", "").startswith("#1 root")
    for n in finished.final_path[1:]:
        label = dict(zip(labels.values(IDS), labels.values("GraphNodes:labels")))[f"{n} label"]
        assert label.startswith(f"#{index[n]} ")
    assert {r.entity for r in all_rows if r.entity.startswith("tree")} == {TREE, TREE_LABELS}  # no box over the tree


def test_series_and_log(trace, all_rows):
    best = [r for r in all_rows if r.entity == "metrics/best_value" and r.has("Scalars:scalars")]
    assert [r.values("Scalars:scalars")[0] for r in sorted(best, key=lambda r: r.times["iteration"])] == \
        pytest.approx(list(trace.iterations().best_value))
    sel = trace.selections()
    uct = [r for r in all_rows if r.entity.startswith("selection/uct/")]
    assert len(uct) == int(sel.uct.notna().sum())
    logs = [r for r in all_rows if r.entity == "log"]
    assert len(logs) == len(trace.events())


def test_default_blueprint_puts_the_tree_beside_the_node_panel(small_rrd):
    views = blueprint_views(str(small_rrd[0]))
    kinds = {(k, o) for k, o, _ in views}
    assert ("Graph", TREE) in kinds and ("2D", NODE_SCREEN) in kinds
    assert {("TextDocument", e) for e in (NODE_SUMMARY, NODE_PROPOSAL, NODE_STATS, NODE_EXPANSION, EXPLAIN)} <= kinds
    assert ("2D", "trajectory") in kinds and ("TextLog", "log") in kinds
    assert visual_bounds(str(small_rrd[0])) == []  # a small tree opens whole


def test_layout_is_deterministic_and_tidy():
    parents = {"1": None, "1.1": "1", "1.2": "1", "1.10": "1", "1.1.1": "1.1", "1.1.2": "1.1"}
    pos = tree_layout(parents)
    assert pos == tree_layout(dict(reversed(list(parents.items()))))
    assert pos["1.1.1"][0] < pos["1.1.2"][0] < pos["1.2"][0] < pos["1.10"][0]  # 1.10 after 1.2
    assert pos["1.1"][0] == (pos["1.1.1"][0] + pos["1.1.2"][0]) / 2
    assert pos["1"][1] < pos["1.1"][1] < pos["1.1.1"][1]
    wide = tree_layout({"1": None, **{f"1.{i}": "1" for i in range(1, 41)}}, aspect=2.0)
    xs, ys = [p[0] for p in wide.values()], [p[1] for p in wide.values()]
    assert (max(xs) - min(xs)) / (max(ys) - min(ys)) == pytest.approx(2.0)


def test_unwritable_output_is_an_output_error(small_trace, tmp_path):
    (tmp_path / "notes.txt").write_text("")
    with pytest.raises(OutputError, match="is a file, not a folder"):
        export_rrd(small_trace, tmp_path / "notes.txt" / "x.rrd")
    with pytest.raises(OutputError, match="is a folder"):
        export_rrd(small_trace, tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt"]


def test_a_missing_folder_is_made(small_trace, tmp_path):
    export_rrd(small_trace, tmp_path / "new" / "x.rrd")
    assert (tmp_path / "new" / "x.rrd").stat().st_size > 0


def test_an_export_leaves_the_collector_alone(small_trace, tmp_path, monkeypatch):
    """A library call: the collector runs as the caller's process has it while the export logs each
    event, and its switch is not touched."""
    import gc

    from viz.logger import TraceLogger

    running: list[bool] = []
    log = TraceLogger.log

    def spied(self, event):
        running.append(gc.isenabled())
        return log(self, event)

    monkeypatch.setattr(TraceLogger, "log", spied)
    try:
        assert gc.isenabled()
        export_rrd(small_trace, tmp_path / "a.rrd")
        assert running and all(running) and gc.isenabled()  # on inside, for every event, and after
        gc.disable()  # a caller that turned it off keeps it off
        with pytest.raises(OutputError):
            export_rrd(small_trace, tmp_path)  # a folder
        assert not gc.isenabled()
    finally:
        gc.enable()


@pytest.mark.slow
def test_a_thousand_node_trace_keeps_every_node_reachable(tmp_path):
    """28 iterations, K = 8, dive: about 1,000 nodes, each one's panel at its index, the tree whole beside it."""
    from alpha_trace.config import SearchConfig
    from tests.viz.conftest import record

    trace = record(tmp_path / "big.mcap", "sim/writer/landscape-page", SearchConfig(iterations=28, expansion=8, dive=True))
    reader = TraceReader(trace)
    assert len(reader.nodes()) >= 900
    export_rrd(trace, tmp_path / "big.rrd")
    got = rows(str(tmp_path / "big.rrd"))
    assert assert_every_node_reachable(got, reader, focus=reader.run_finished.final_path[-1]) == len(reader.nodes())
    tree = latest(got, TREE, IDS, NODE_TIMELINE, 0)
    assert set(_nodes(tree.values(IDS))) == set(reader.nodes().id)
    labels = latest(got, TREE_LABELS, IDS, NODE_TIMELINE, 0).values("GraphNodes:labels")
    assert len(labels) == len(reader.nodes()) and all(len(t) <= 24 for t in labels)  # short: no label runs over
    (bounds,) = visual_bounds(str(tmp_path / "big.rrd"))  # it opens on a readable window around the final node
    x, y = dict(zip(tree.values(IDS), map(tuple, tree.values("GraphNodes:positions"))))[reader.run_finished.final_path[-1]]
    assert bounds["x_range"][0] < x < bounds["x_range"][1] and bounds["y_range"][0] < y < bounds["y_range"][1]


def test_the_step_timeline_walks_the_path_the_user_picks(trace, tmp_path):
    """``walk`` (view --path NODE): the trajectory is the path to that node, frame by frame, its last frame
    that node's screenshot; a node that is not in the trace is a usage error before anything is written."""
    from alpha_trace.errors import UsageError

    final = set(trace.run_finished.final_path)
    nodes = trace.nodes()
    node = max((n for n in nodes.id if n not in final), key=lambda n: (n.count("."), n))
    out = tmp_path / "walk.rrd"
    export_rrd(trace.path, out, walk=node)
    got = rows(str(out))
    frames = sorted(of(got, TRAJECTORY_SCREEN, "EncodedImage:blob"), key=lambda r: r.times["step"])
    steps = sum(len(a) for n, a in zip(nodes.id, nodes.actions) if node == n or node.startswith(n + "."))
    assert [r.times["step"] for r in frames] == list(range(steps + 1))
    assert frames[-1].blob() == trace.screenshot(dict(zip(nodes.id, nodes.screenshot))[node])
    assert f"(the path to {node})" in latest(got, TRAJECTORY_STEP, "TextDocument:text", "step", steps).values(
        "TextDocument:text")[0]
    with pytest.raises(UsageError, match="--path 9.9: no such node"):
        export_rrd(trace.path, tmp_path / "no.rrd", walk="9.9")
    assert not (tmp_path / "no.rrd").exists()
