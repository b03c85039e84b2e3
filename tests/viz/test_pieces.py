"""The small parts: fast decoding, documents, overlays, colours, the viewer's choices and URL."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from alpha_trace.errors import UsageError
from alpha_trace.events import RunFinished
from recorder import TraceReader
from tests.viz.planted import planted_events, write_planted
from viz import (action_overlays, choose_view, event_line, value_color, value_colors, visit_radii, visit_radius,
                 web_viewer_url)
from viz._decode import read_events
from viz.documents import calls_doc, cell, fenced
from viz.overlays import LABEL_RADIUS, MARK_RADIUS, action_marks
from viz.palette import packed


def test_fast_decoding_equals_the_readers(small_trace, tmp_path):
    for path in (small_trace, write_planted(tmp_path / "p.mcap", planted_events(abandon=True))):
        reader = TraceReader(path)
        fast = read_events(reader)
        slow = reader.events()
        assert fast == slow and [type(a) for a in fast] == [type(b) for b in slow]


def test_fast_decoding_keeps_integers_beyond_64_bits(tmp_path):
    """orjson reads such an integer as a float, silently: the fast path must give the reader's value."""
    from dataclasses import replace

    from alpha_trace.events import ActionExecuted, LLMCalled, RunStarted

    huge = 2**64 + 1
    events = []
    for e in planted_events():
        if isinstance(e, RunStarted):
            e = replace(e, config={**e.config, "budget": {"tokens": -huge}})
        elif isinstance(e, ActionExecuted):
            e = replace(e, info={"counter": [huge]})
        elif isinstance(e, LLMCalled) and e.sample == 0:
            e = replace(e, params={**e.params, "seed": huge})
        elif isinstance(e, LLMCalled):
            image = {"type": "image", "derived": {"op": "zoom", "from": "ab" * 32, "box": [0, 0, huge, 1]}}
            e = replace(e, messages=({"role": "user", "content": [{"type": "text", "text": "look"}, image]},))
        events.append(e)
    reader = TraceReader(write_planted(tmp_path / "huge.mcap", events))
    fast = read_events(reader)
    assert fast == reader.events()
    assert next(e for e in fast if isinstance(e, RunStarted)).config["budget"]["tokens"] == -huge
    assert next(e for e in fast if isinstance(e, ActionExecuted)).info == {"counter": [huge]}
    calls = [e for e in fast if isinstance(e, LLMCalled)]
    assert calls[0].params["seed"] == huge and type(calls[0].params["seed"]) is int
    assert any(c.messages[0]["content"][1].get("derived", {}).get("box") == [0, 0, huge, 1] for c in calls)


def test_fenced_survives_backticks_and_cells_escape_pipes():
    text = "```python\nclick(1, 2)\n```"
    block = fenced(text)
    assert block.startswith("````") and block.endswith("````") and text in block
    assert cell("a|b\nc") == "a\\|b<br>c"


@given(st.text(alphabet="`ab\n", max_size=40))
def test_a_fence_is_one_backtick_longer_than_the_longest_run_inside(text):
    longest = max((len(run) for run in re.findall("`+", text)), default=0)
    fence = "`" * max(3, longest + 1)
    assert fenced(text, "md") == f"{fence}md\n{text.rstrip()}\n{fence}"


def test_long_prompt_sections_are_shown_once():
    from dataclasses import replace

    from alpha_trace.events import LLMCalled
    elements = "## Screen elements\n" + "button OK (10, 10)\n" * 20
    base = next(e for e in planted_events() if isinstance(e, LLMCalled))
    calls = [replace(base, sample=i, messages=({"role": "user", "content": [
        {"type": "text", "text": f"## Task\nsample {i}\n\n{elements}"}]},)) for i in range(3)]
    text = calls_doc("t", calls, {})
    assert text.count("button OK (10, 10)") == 20  # once, not three times
    assert text.count("## Screen elements — same as in plan · sample 0") == 2
    assert "sample 2" in text


def test_a_repeated_prompt_is_shown_once_and_its_answers_every_time():
    from dataclasses import replace

    from alpha_trace.events import LLMCalled
    from viz.documents import Shown
    base = next(e for e in planted_events() if isinstance(e, LLMCalled))
    task = "## Task\nopen the menu" + " and then the dialog" * 8  # long enough to be shown once
    prompt = ({"role": "user", "content": [{"type": "text", "text": task}, {"type": "image", "sha256": "ab" * 32}]},)
    calls = [replace(base, sample=i, messages=prompt, response=f"answer {i}") for i in range(3)]
    shown = Shown()
    text = calls_doc("t", calls, {}, seen=shown, doc="nodes/1/expansion")
    assert text.count("open the menu") == 1
    assert text.count("**prompt** — same as in nodes/1/expansion, plan · sample 0") == 2
    assert all(f"answer {i}" in text for i in range(3))  # every call's response is still there
    assert text.count(f"images: `{'ab' * 6}`") == 3  # and the images each call was sent
    later = calls_doc("u", calls[:1], {}, seen=shown, doc="nodes/2/expansion")  # the next document refers back
    assert "open the menu" not in later and "same as in nodes/1/expansion, plan · sample 0" in later
    assert "open the menu" in calls_doc("v", calls[:1], {})  # no shared record: shown in full
    short = [replace(c, messages=({"role": "user", "content": "## Task\nok"},)) for c in calls]
    assert calls_doc("w", short, {}, seen=shown).count("## Task\nok") == 3  # a short prompt is shown again


def test_overlays_for_every_kind_of_action():
    subs = {o.sub for o in action_overlays(["moveTo(1, 2)", "dragTo(30, 40)", "write('hi')"], (100, 80))}
    assert subs == {"points", "lines"}
    m = action_marks(["moveTo(1, 2)", "dragTo(30, 40)", "write('hi')"], (100, 80))
    assert m.points[:2] == [(1.0, 2.0), (30.0, 40.0)] and m.strips == [[(1.0, 2.0), (30.0, 40.0)]]
    assert m.labels == ["moveTo(1, 2)", "dragTo(30, 40)", "write('hi')"]  # the typed text folded in as a label
    assert m.radii == [MARK_RADIUS, MARK_RADIUS, LABEL_RADIUS] and len(m.colors) == 3
    (points,) = action_overlays(["double_click(5, 6)"])
    assert points.sub == "points"
    (label,) = action_overlays(["press('enter')"])
    assert label.sub == "points" and action_marks(["press('enter')"]).labels == ["press('enter')"]
    assert action_overlays([]) == [] and action_marks([]) == ([], [], [], [], [])


def test_rows_send_each_entity_its_rows_at_its_times(tmp_path):
    import rerun as rr

    from tests.viz.rrd import of, rows
    from viz.columns import Rows

    points = Rows(rr.Points2D, ("positions", "labels"), show_labels=True)
    points.add("a/one", (1, 10), 1, positions=[(1.0, 2.0)], labels=["x"])
    points.add("b/many", (1, 11), 2, positions=[(3.0, 4.0), (5.0, 6.0)], labels=["y", "z"])
    points.add("b/many", (2, 20), 0, positions=[], labels=[])  # an empty row clears
    points.add("b/many", (3, 30), 1, positions=[(7.0, 8.0)], labels=["w"])
    points.add("c/empty", (3, 31), 0, positions=[], labels=[])  # one empty row after others: clears too
    rec = rr.RecordingStream("rows-test")
    rec.set_log_time_enabled(False)
    rec.save(tmp_path / "rows.rrd")
    assert points.send(rec) == 5 and len(points) == 0
    rec.flush()
    rec.disconnect()
    got = rows(str(tmp_path / "rows.rrd"))
    (one,) = of(got, "a/one", "Points2D:positions")
    assert one.times == {"iteration": 1, "seq": 10} and one.values("Points2D:labels") == ["x"]
    assert one.values("Points2D:show_labels") == [True]
    many = sorted(of(got, "b/many"), key=lambda r: r.times["seq"])
    assert [r.times["seq"] for r in many] == [11, 20, 30]
    assert [[tuple(p) for p in r.values("Points2D:positions")] for r in many] == [[(3, 4), (5, 6)], [], [(7, 8)]]
    assert [r.values("Points2D:labels") for r in many] == [["y", "z"], [], ["w"]]
    assert all(r.values("Points2D:show_labels") == [True] for r in many)
    (empty,) = of(got, "c/empty")
    assert empty.times == {"iteration": 3, "seq": 31} and empty.values("Points2D:positions") == []


def test_colours_and_sizes():
    assert value_color(-1.0)[:3] == (215, 48, 39) and value_color(1.0)[:3] == (26, 152, 80)
    assert value_color(None) == value_color(float("nan"))
    vals = [None, -1.0, -0.3, 0.0, 0.5, 1.0, 7.0]
    assert list(value_colors(vals)) == list(packed([value_color(v) for v in vals]))
    assert visit_radius(0) < visit_radius(4) < visit_radius(10_000) == 30.0
    assert list(visit_radii([0, 4, 10_000])) == [visit_radius(0), visit_radius(4), visit_radius(10_000)]


def test_every_event_has_a_log_line():
    for e in planted_events(abandon=True):
        text, level = event_line(e)
        assert text and level in ("DEBUG", "INFO", "WARN", "ERROR")
    finished = next(e for e in planted_events() if isinstance(e, RunFinished))
    assert event_line(finished)[1] == "ERROR"


@pytest.mark.parametrize("kw,env,action,rrd", [
    ({}, {}, "save", "t.rrd"),
    ({}, {"DISPLAY": ":0"}, "spawn", "t.rrd"),
    ({}, {"WAYLAND_DISPLAY": "w"}, "spawn", "t.rrd"),
    ({"save": "o.rrd"}, {"DISPLAY": ":0"}, "save", "o.rrd"),
    ({"serve": True}, {"DISPLAY": ":0"}, "serve", "t.rrd"),
    ({"spawn": True}, {}, "spawn", "t.rrd"),
])
def test_view_choices(kw, env, action, rrd):
    choice = choose_view(Path("t.mcap"), environ=env, **kw)
    assert choice.action == action and choice.rrd == Path(rrd)


def test_serve_and_spawn_together_is_a_usage_error():
    with pytest.raises(UsageError):
        choose_view("t.mcap", serve=True, spawn=True)


def test_the_printed_rerun_command_is_the_one_beside_this_python_unless_path_finds_it(tmp_path, monkeypatch):
    import sys

    from viz.viewer import open_command, rerun_script

    bin_dir = tmp_path / "venv" / "bin"
    bin_dir.mkdir(parents=True)
    (bin_dir / "rerun").write_text("#!/bin/sh\n")
    (bin_dir / "rerun").chmod(0o755)
    monkeypatch.setattr(sys, "executable", str(bin_dir / "python"))
    monkeypatch.chdir(tmp_path)
    # not activated: PATH has another folder, so the hint names the venv's script, relative to here
    assert rerun_script({"PATH": str(tmp_path)}) == "venv/bin/rerun"
    # activated: PATH finds that same script, so plain `rerun` works
    assert rerun_script({"PATH": str(bin_dir)}) == "rerun"
    # run from elsewhere: the absolute path, not a ../.. walk
    elsewhere = tmp_path / "a" / "b"
    elsewhere.mkdir(parents=True)
    monkeypatch.chdir(elsewhere)
    assert rerun_script({"PATH": "/nonexistent"}) == str(bin_dir / "rerun")
    monkeypatch.setenv("PATH", "/nonexistent")
    assert open_command("x.rrd", "y.rrd") == f"{bin_dir / 'rerun'} x.rrd y.rrd"
    # no script beside this Python (a system install): plain `rerun`
    monkeypatch.setattr(sys, "executable", str(tmp_path / "python"))
    assert rerun_script({"PATH": "/nonexistent"}) == "rerun"


def test_web_viewer_url_points_at_the_grpc_proxy():
    assert web_viewer_url(9090, 9876) == "http://127.0.0.1:9090?url=rerun%2Bhttp%3A%2F%2F127.0.0.1%3A9876%2Fproxy"


def test_remembered_labels_follow_a_node_as_it_changes():
    from viz.state import NodeView
    from viz.treeview import Labels, node_label, short_label

    labels = Labels()
    node = NodeView(id="1.2", parent="1", depth=1, created=1, actions=["click(1, 2)"])
    assert labels(node, 3) == (short_label(node, 3), f"#3 {node_label(node)}") == ("#3 click", "#3 1.2 click(1, 2) N=0")
    node.value, node.n = 0.5, 1
    assert labels(node, 3) == ("#3 click +0.50", "#3 1.2 click(1, 2) V=+0.50 N=1")
    node.n = 3
    assert labels(node, 3)[1] == "#3 1.2 click(1, 2) V=+0.50 N=3"
    assert labels(node, 4)[0] == "#4 click +0.50"
    node.actions.append("write('x')")
    assert labels(node, 4)[0] == short_label(node, 4) == "#4 click+1 +0.50" and "write('x')" in labels(node, 4)[1]
    root = NodeView(id="1", parent=None, depth=0, created=0)
    assert short_label(root, 1) == "#1 root"


def test_a_big_tree_opens_on_a_window_around_a_node_and_a_small_one_whole():
    from viz.layout import BIG_TREE_COLUMNS, X_STEP, Y_STEP, focus_window, tree_aspect, tree_layout

    small = {"1": None, **{f"1.{i}": "1" for i in range(1, BIG_TREE_COLUMNS)}}
    assert tree_aspect(small) == 2.0 and focus_window(tree_layout(small, aspect=2.0), "1.3") is None
    big = {"1": None, **{f"1.{i}": "1" for i in range(1, 3 * BIG_TREE_COLUMNS)}, "1.7.1": "1.7"}
    assert tree_aspect(big) is None  # depths keep their spacing
    pos = tree_layout(big, aspect=tree_aspect(big))
    (x0, x1), (y0, y1) = focus_window(pos, "1.7.1")
    assert x0 < pos["1.7.1"][0] < x1 and y0 < pos["1.7.1"][1] < y1
    assert x1 - x0 == 10 * X_STEP and y1 - y0 == 5 * Y_STEP  # ten columns, five depths: labels readable
    assert not (x0 < pos["1.100"][0] < x1)  # far columns are outside
    assert focus_window(pos, "9.9") is None
