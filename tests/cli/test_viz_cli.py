"""`alpha-trace view`, `explain` and `run --view` through typer's CliRunner."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from alpha_trace.cli import app
from alpha_trace.events import comparable
from recorder import TraceReader
from tests.viz.planted import write_planted
from tests.viz.rrd import rows
from viz.viewer import rerun_script

runner = CliRunner()


@pytest.fixture(scope="module")
def planted(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_planted(tmp_path_factory.mktemp("cli-viz") / "planted.mcap")


@pytest.fixture
def no_display(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)


def test_view_save_writes_a_recording(planted, tmp_path):
    out = tmp_path / "x.rrd"
    res = runner.invoke(app, ["view", str(planted), "--save", str(out)])
    assert res.exit_code == 0, res.output
    assert f"rerun {out}" in res.output
    entities = {r.entity for r in rows(str(out))}
    assert {"tree", "node/screen", "node/summary", "explain"} <= entities


def test_view_without_a_display_saves_beside_the_trace(tmp_path, no_display):
    trace = write_planted(tmp_path / "run.mcap")
    res = runner.invoke(app, ["view", str(trace)])
    assert res.exit_code == 0, res.output
    assert (tmp_path / "run.rrd").is_file()
    assert f"open it with: {rerun_script()} {tmp_path / 'run.rrd'}" in res.output


def test_explain_json_shape(planted):
    res = runner.invoke(app, ["explain", str(planted), "--json"])
    assert res.exit_code == 0, res.output
    data = json.loads(res.output)
    assert data["outcome"] == "failure"
    kinds = {f["kind"]: f["nodes"] for f in data["findings"]}
    assert kinds["ineffective_action"] == ["1.2"] and kinds["judge_overrated"] == ["1.1.1"]
    assert all(set(f) == {"kind", "nodes", "detail"} for f in data["findings"])


def test_explain_human_output_is_one_line_per_finding(planted):
    res = runner.invoke(app, ["explain", str(planted)])
    assert res.exit_code == 0, res.output
    lines = res.output.strip().splitlines()
    assert lines[0].startswith("planted/menu: failure") and len(lines) == 4
    assert [line.split(":")[0] for line in lines[1:]] == ["judge_overrated", "no_accepted_terminal",
                                                          "ineffective_action"]


@pytest.mark.parametrize("command", [["view"], ["view", "--save", "x.rrd"], ["explain"], ["explain", "--json"]])
def test_a_bad_path_is_one_line_and_exit_1(command, tmp_path):
    res = runner.invoke(app, [command[0], str(tmp_path / "missing.mcap"), *command[1:]])
    assert res.exit_code == 1
    assert "Traceback" not in res.output and len(res.output.strip().splitlines()) == 1
    assert res.output.startswith("error:")


def test_a_file_that_is_not_a_trace_is_one_line_and_exit_1(tmp_path):
    bad = tmp_path / "notes.mcap"
    bad.write_text("not a trace")
    for command in (["view", str(bad), "--save", str(tmp_path / "x.rrd")], ["explain", str(bad)]):
        res = runner.invoke(app, command)
        assert res.exit_code == 1 and "Traceback" not in res.output, res.output
        assert len(res.output.strip().splitlines()) == 1


def test_view_save_into_a_missing_folder_makes_it(planted, tmp_path):
    res = runner.invoke(app, ["view", str(planted), "--save", str(tmp_path / "no" / "x.rrd")])
    assert res.exit_code == 0, res.output
    assert (tmp_path / "no" / "x.rrd").stat().st_size > 0


def test_serve_and_spawn_together_is_usage_exit_2(planted):
    res = runner.invoke(app, ["view", str(planted), "--serve", "--spawn"])
    assert res.exit_code == 2 and "Traceback" not in res.output


def test_run_view_streams_beside_the_trace_and_changes_no_event(tmp_path, no_display):
    args = ["run", "sim/chrome/bing-default-search", "--iterations", "1", "--expansion", "2"]
    viewed, plain = tmp_path / "viewed.mcap", tmp_path / "plain.mcap"
    res = runner.invoke(app, [*args, "-o", str(viewed), "--view"])
    assert res.exit_code == 0, res.output
    assert f"rerun {tmp_path / 'viewed.rrd'}" in res.output
    assert runner.invoke(app, [*args, "-o", str(plain)]).exit_code == 0
    a, b = TraceReader(viewed), TraceReader(plain)
    assert a.run_started.options["view"] is True and b.run_started.options["view"] is False
    assert [comparable(e) for e in a.events()] == [comparable(e) for e in b.events()]
    entities = {r.entity for r in rows(str(tmp_path / "viewed.rrd"))}
    assert {"tree", "node/screen", "trajectory/screen"} <= entities


def test_view_serve_prints_the_url_serves_and_stops_on_sigterm(planted, tmp_path):
    import re
    import signal
    import socket
    import subprocess
    import sys
    import time
    import urllib.request

    proc = subprocess.Popen([sys.executable, "-m", "alpha_trace.cli", "view", str(planted), "--save",
                             str(tmp_path / "s.rrd"), "--serve"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True)
    try:
        lines = [proc.stdout.readline(), proc.stdout.readline()]
        match = re.search(r"(http://127\.0\.0\.1:(\d+)\S*)", lines[1])
        assert match, lines
        with urllib.request.urlopen(match[1], timeout=10) as page:
            assert page.status == 200 and b"<html" in page.read(2048).lower()
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(20) == 0
        time.sleep(0.5)
        with socket.socket() as s:  # the viewer went down with the command
            assert s.connect_ex(("127.0.0.1", int(match[2]))) != 0
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        proc.stdout.close()


@pytest.fixture(scope="module")
def ablated(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """A recorded search and its replay with max backup changed to mean (a real ablation, from the cache)."""
    folder = tmp_path_factory.mktemp("cli-compare")
    trace, replayed = folder / "run.mcap", folder / "mean.mcap"
    args = ["run", "sim/chrome/bing-default-search", "--iterations", "4", "--expansion", "3", "--set", "backup=max"]
    assert runner.invoke(app, [*args, "-o", str(trace)]).exit_code == 0
    res = runner.invoke(app, ["replay", str(trace), "--set", "backup=mean", "--on-miss", "live", "--llm", "scripted",
                              "-o", str(replayed)])
    assert res.exit_code == 0, res.output
    return trace, replayed


def test_view_a_b_marks_the_first_divergence_diff_prints_on_both_trees(ablated, no_display):
    from replay.diff import diff_traces
    from tests.viz.panels import indexes
    from tests.viz.rrd import latest
    from viz import NODE_TIMELINE, TREE
    from viz.compare import COMPARE

    trace, replayed = ablated
    diff = runner.invoke(app, ["diff", str(trace), str(replayed)])
    assert diff.exit_code == 1, diff.output
    found = diff_traces(trace, replayed)
    first = found.search_divergence or found.first_divergence
    assert first is not None and first.node is not None
    assert f"first divergence in the search: {first.describe()}" in diff.output  # what diff prints

    res = runner.invoke(app, ["view", str(trace), str(replayed)])
    assert res.exit_code == 0, res.output
    assert f"first divergence from {replayed.name}: {first.describe()}" in res.output
    assert f"open it with: {rerun_script()} {trace.with_suffix('.rrd')} {replayed.with_suffix('.rrd')}" in res.output
    for path in (trace, replayed):
        got = rows(str(path.with_suffix(".rrd")))
        tree = latest(got, TREE, "GraphNodes:node_ids", NODE_TIMELINE, 0)
        ringed = [i for i in tree.values("GraphNodes:node_ids") if i.endswith(" diverged")]
        assert ringed == [f"{first.node} diverged"], path  # the same node ringed on both trees
        (doc,) = [r for r in got if r.entity == COMPARE]
        text = doc.values("TextDocument:text")[0]
        assert first.describe() in text and f"#{indexes(TraceReader(path))[first.node]}" in text


def test_view_node_opens_on_that_node_and_an_unknown_node_is_one_line(planted, tmp_path):
    from tests.viz.panels import text
    from viz import FOCUS_INDEX, NODE_SUMMARY

    out = tmp_path / "x.rrd"
    res = runner.invoke(app, ["view", str(planted), "--save", str(out), "--node", "1.1"])
    assert res.exit_code == 0, res.output
    assert "opens on node 1.1" in res.output
    assert "· node `1.1`" in text(rows(str(out)), NODE_SUMMARY, FOCUS_INDEX).splitlines()[0]
    bad = runner.invoke(app, ["view", str(planted), "--save", str(tmp_path / "y.rrd"), "--node", "9.9"])
    assert bad.exit_code == 2 and "--node 9.9: no such node" in bad.output
    assert bad.output.count("\n") == 1 and not (tmp_path / "y.rrd").exists()
