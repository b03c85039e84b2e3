"""DataFrames on a hand-built two-iteration tree whose Q, N and selection values are known."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from alpha_trace.events import (ActionExecuted, Backpropagated, Candidate, CandidateStat, IterationFinished, LLMCalled,
                                NodeEvaluated, NodeExpanded, NodeSelected, NodeUpdate, ObservationCaptured,
                                RunFinished, RunStarted, SelectionStep)
from recorder import McapRecorder, Redactor, TraceReader
from recorder.frames import NODE_COLUMNS, SELECTION_COLUMNS, columns_frame

H = {name: name * 64 for name in "abcdef"}  # fake hashes: frames never look at the bytes


def _call(seq, it, purpose, node, sample=0, tokens=(100, 10), source="live", error=None):
    return LLMCalled(seq=seq, iteration=it, key=f"{seq:064d}", purpose=purpose, source=source, model="m", node=node,
                     sample=sample, chunk_step=0, attempt=0, messages=(), params={}, response="", latency_s=0.5,
                     usage={"prompt_tokens": tokens[0], "completion_tokens": tokens[1]}, finish_reason="stop",
                     error=error)


def _act(seq, it, node, step, action, before, after):
    return ActionExecuted(seq=seq, iteration=it, node=node, step=step, action=action, valid=True, obs_before=before,
                          obs_after=after, reward=0.0, done=False, info={}, duration_s=0.1)


def _obs(seq, it, node, shot):
    return ObservationCaptured(seq=seq, iteration=it, node=node, prefix=(), screenshot=shot, size=1, width=1,
                               height=1, a11y_digest="", a11y_text="")


def _cand(slot, action, key, child, dup=None):
    return Candidate(slot=slot, action=action, key=key, plan="", duplicate_of=dup, child=child)


def tree_events():
    """Iteration 1 expands the root into 1.1 (0.2) and 1.2 (0.6), rejecting a duplicate of 1.1;
    iteration 2 selects 1.2 and expands it into 1.2.1 (a two-action chunk, 0.9) and 1.2.2 (done(), -0.4)."""
    return [
        RunStarted(seq=0, iteration=0, run_id="r", task={"id": "t", "domain": "sim"}, config={"backup": "max"},
                   options={}, seed=0, versions={}),
        _obs(1, 0, "1", H["a"]),
        NodeSelected(seq=2, iteration=1, path=("1",), leaf="1", steps=()),
        _call(3, 1, "plan", "1", 0), _call(4, 1, "plan", "1", 1), _call(5, 1, "plan", "1", 2),
        NodeExpanded(seq=6, iteration=1, node="1", candidates=(
            _cand(0, "click(10, 10)", "click(10,10)", "1.1"), _cand(1, "click(11, 12)", "click(10,10)", None, dup=0),
            _cand(2, "write('x')", "write('x')", "1.2"))),
        _act(7, 1, "1.1", 0, "click(10, 10)", H["a"], H["b"]), _obs(8, 1, "1.1", H["b"]),
        _act(9, 1, "1.2", 0, "write('x')", H["a"], H["c"]), _obs(10, 1, "1.2", H["c"]),
        _call(11, 1, "judge", "1", tokens=(300, 30)),
        NodeEvaluated(seq=12, iteration=1, node="1", judge="comparative", children=("1.1", "1.2"), scores=(0.2, 0.6),
                      reasons=("", ""), errors=(False, False)),
        Backpropagated(seq=13, iteration=1, node="1", value=0.6,
                       updates=(NodeUpdate(node="1", q_before=0.0, n_before=1, q_after=0.6, n_after=2),)),
        IterationFinished(seq=14, iteration=1, tree_size=3, best_value=0.6, best_path=("1", "1.2")),
        NodeSelected(seq=15, iteration=2, path=("1", "1.2"), leaf="1.2", steps=(SelectionStep(node="1", winner="1.2",
            candidates=(CandidateStat(node="1.1", q=0.2, n=1, q_max=0.2, uct=0.789, selectable=True),
                        CandidateStat(node="1.2", q=0.6, n=1, q_max=0.6, uct=1.189, selectable=True))),)),
        _call(16, 2, "plan", "1.2", 0), _call(17, 2, "plan", "1.2", 1, source="skipped", error="skipped"),
        NodeExpanded(seq=18, iteration=2, node="1.2", candidates=(
            _cand(0, "press('enter')", "press('enter')", "1.2.1"), _cand(1, "done()", "done()", "1.2.2"))),
        _act(19, 2, "1.2.1", 0, "press('enter')", H["c"], H["d"]),
        _act(20, 2, "1.2.1", 1, "wait()", H["d"], H["e"]), _obs(21, 2, "1.2.1", H["e"]),
        _act(22, 2, "1.2.2", 0, "done()", H["c"], H["c"]),
        _call(23, 2, "judge", "1.2"),
        NodeEvaluated(seq=24, iteration=2, node="1.2", judge="comparative", children=("1.2.1", "1.2.2"),
                      scores=(0.9, -0.4), reasons=("", ""), errors=(False, False)),
        Backpropagated(seq=25, iteration=2, node="1.2", value=0.9,
                       updates=(NodeUpdate(node="1", q_before=0.6, n_before=2, q_after=0.9, n_after=3),
                                NodeUpdate(node="1.2", q_before=0.6, n_before=1, q_after=0.9, n_after=2))),
        IterationFinished(seq=26, iteration=2, tree_size=5, best_value=0.9, best_path=("1", "1.2", "1.2.1")),
        RunFinished(seq=27, iteration=2, outcome="success", stop_reason="budget", score=1.0,
                    final_path=("1", "1.2", "1.2.1"), final_actions=("write('x')", "press('enter')", "wait()"),
                    totals={}),
    ]


@pytest.fixture(scope="module")
def reader(tmp_path_factory):
    path = tmp_path_factory.mktemp("frames") / "tree.mcap"
    with McapRecorder(path, redact=Redactor()) as rec:
        for e in tree_events():
            rec.emit(e)
    return TraceReader(path)


def test_nodes(reader):
    df = reader.nodes().set_index("id")
    assert list(df.index) == ["1", "1.1", "1.2", "1.2.1", "1.2.2"]
    assert df.loc["1", "parent"] is None and math.isnan(df.loc["1", "value"])
    assert df["parent"].tolist()[1:] == ["1", "1", "1.2", "1.2"]
    assert df["depth"].tolist() == [0, 1, 1, 2, 2] and df["iteration"].tolist() == [0, 1, 1, 2, 2]
    assert df["q"].tolist() == [0.9, 0.2, 0.9, 0.9, -0.4]  # Q = V, then the backups
    assert df["n"].tolist() == [3, 1, 2, 1, 1]
    assert df["value"].tolist()[1:] == [0.2, 0.6, 0.9, -0.4]
    assert df.loc["1.2.1", "actions"] == ("press('enter')", "wait()")
    assert df.loc["1.1", "key"] == "click(10,10)" and df.loc["1", "key"] is None
    assert df["screenshot"].tolist() == [H["a"], H["b"], H["c"], H["e"], H["c"]]  # 1.2.2: its last obs_after
    assert df["terminal"].tolist() == [False, False, False, False, True]
    assert df["on_final_path"].tolist() == [True, False, True, True, False]


def test_calls(reader):
    df = reader.calls()
    assert df["seq"].tolist() == [3, 4, 5, 11, 16, 17, 23]
    assert df["purpose"].tolist() == ["plan", "plan", "plan", "judge", "plan", "plan", "judge"]
    assert df["sample"].tolist() == [0, 1, 2, 0, 0, 1, 0] and df["iteration"].tolist() == [1, 1, 1, 1, 2, 2, 2]
    judge = df[df.purpose == "judge"]
    assert judge["node"].tolist() == ["1", "1.2"] and judge["prompt_tokens"].tolist() == [300, 100]
    assert judge["completion_tokens"].tolist() == [30, 10]
    skipped = df[df.source == "skipped"]
    assert skipped[["seq", "error"]].values.tolist() == [[17, "skipped"]]
    assert df["error"].isna().sum() == 6 and df["latency_s"].sum() == pytest.approx(3.5)


def test_iterations(reader):
    df = reader.iterations()
    assert df.to_dict(orient="list") == {
        "iteration": [1, 2], "tree_size": [3, 5], "best_value": [0.6, 0.9],
        "best_path": [("1", "1.2"), ("1", "1.2", "1.2.1")], "calls": [4, 3], "nodes_created": [2, 2]}


def test_selections(reader):
    df = reader.selections()
    assert df.to_dict(orient="list") == {
        "iteration": [2, 2], "seq": [15, 15], "depth": [0, 0], "parent": ["1", "1"], "child": ["1.1", "1.2"],
        "q": [0.2, 0.6], "n": [1, 1], "q_max": [0.2, 0.6], "uct": [0.789, 1.189], "selectable": [True, True],
        "winner": [False, True]}


def test_info_counts(reader):
    info = reader.info
    assert info.counts == {"events": 28, "nodes": 5, "llm_calls": 7, "iterations": 2, "screenshots": 14,
                           "unique_screenshots": 0}
    assert (info.outcome, info.stop_reason, info.task["domain"]) == ("success", "budget", "sim")


# columns_frame builds each column as a numpy array; the frame must be the one a Series per column gave.
def _series_per_column(data, columns):
    import math

    from recorder.frames import TUPLE_COLUMNS

    out = {}
    for name, dtype in columns.items():
        values = data[name]
        if dtype == "float64":
            values = [math.nan if v is None else v for v in values]
        elif name in TUPLE_COLUMNS:
            values = [tuple(v) if isinstance(v, list) else v for v in values]
        out[name] = pd.Series(values, dtype=dtype)
    return pd.DataFrame(out, columns=list(columns))


MIXED = {"id": "int64", "name": object, "path": object, "uct": "float64", "flag": bool}


def _mixed(rows):
    return {"id": [r[0] for r in rows], "name": [r[1] for r in rows], "path": [r[2] for r in rows],
            "uct": [r[3] for r in rows], "flag": [r[4] for r in rows]}


def test_columns_frame_keeps_objects_as_objects_and_none_as_nan_only_in_floats(monkeypatch):
    import recorder.frames as frames_module

    monkeypatch.setattr(frames_module, "TUPLE_COLUMNS", frozenset({"path"}))
    data = _mixed([(1, "1.2", ["a", "b"], None, True), (2, None, ("c",), 0.5, False), (3, "x", None, 2.0, True)])
    frame = frames_module.columns_frame(data, MIXED)
    assert frame.equals(_series_per_column(data, MIXED))
    assert frame.dtypes.tolist() == [np.dtype("int64"), np.dtype(object), np.dtype(object), np.dtype("float64"),
                                     np.dtype(bool)]
    assert frame["name"].tolist() == ["1.2", None, "x"]  # None, not NaN, and not pandas' string dtype
    assert frame["path"].tolist() == [("a", "b"), ("c",), None]
    assert math.isnan(frame["uct"][0]) and frame["uct"][1] == 0.5


def test_columns_frame_of_no_rows_has_every_column_and_dtype():
    frame = columns_frame({name: [] for name in NODE_COLUMNS}, NODE_COLUMNS)
    assert list(frame.columns) == list(NODE_COLUMNS) and len(frame) == 0
    assert frame.dtypes.tolist() == _series_per_column({n: [] for n in NODE_COLUMNS}, NODE_COLUMNS).dtypes.tolist()


@pytest.mark.parametrize("bad, error", [(1.5, ValueError), (None, (TypeError, ValueError)), ("7", ValueError),
                                        (2**63, ValueError)])
def test_an_integer_column_refuses_what_is_not_an_int64(bad, error):
    with pytest.raises(error):
        columns_frame(_mixed([(1, "a", None, 0.0, True), (bad, "b", None, 0.0, True)]), MIXED)


@pytest.mark.parametrize("name", ["nodes", "calls", "iterations", "selections", "code"])
def test_every_sample_runs_table_is_the_frame_a_series_per_column_gives(name):
    from recorder._tables import TABLES
    from recorder.code_table import CODE_COLUMNS

    columns = {**TABLES, "selections": SELECTION_COLUMNS, "code": CODE_COLUMNS}[name]
    for path in sorted((Path(__file__).parents[2] / "sample_runs").glob("*.mcap")):
        frame = getattr(TraceReader(path), name)()
        data = {c: [list(v) if isinstance(v, tuple) else (None if isinstance(v, float) and math.isnan(v) else v)
                    for v in frame[c].tolist()] for c in columns}
        assert frame.equals(_series_per_column(data, columns)), path.name
        assert frame.dtypes.tolist() == _series_per_column(data, columns).dtypes.tolist()
