"""The CLI helpers: info, tables, stats, recover and the Foxglove export."""

from __future__ import annotations

import base64
import dataclasses
import importlib
import io
import json
import pkgutil
from pathlib import Path

import pandas as pd
import pytest
from mcap.reader import make_reader

import recorder
from alpha_trace.errors import UsageError
from alpha_trace.events import ObservationCaptured, RunFinished, RunStarted
from recorder import TraceReader, TruncatedTraceWarning
from recorder.commands import (export_foxglove, format_info, info_dict, recover_file, stats_dict, stats_frame,
                               write_table)
from recorder.errors import NoReadableTracesError, NotMcapError
from recorder.stats import Unreadable
from tests.recorder.trace_factory import Run, synthetic_run


@pytest.fixture(scope="module")
def traces(tmp_path_factory):
    """Three runs: two in 'chrome' (one success), one in 'sim'."""
    tmp = tmp_path_factory.mktemp("commands")
    paths = []
    for i, (domain, outcome) in enumerate([("chrome", "success"), ("chrome", "failure"), ("sim", "failure")]):
        run = synthetic_run(iterations=3 + i, seed=i)
        events = [dataclasses.replace(e, task={**e.task, "domain": domain, "id": f"{domain}-{i}"})
                  if isinstance(e, RunStarted) else
                  dataclasses.replace(e, outcome=outcome, totals={"prompt_tokens": 1000 * (i + 1),
                                                                   "completion_tokens": 10, "wall_s": 10.0 * (i + 1)})
                  if isinstance(e, RunFinished) else e for e in run.events]
        paths.append(Run(events=events, images=run.images).write(tmp / f"run{i}.mcap"))
    return paths


def test_info_dict_and_text(traces):
    data = info_dict(traces[0])
    assert json.loads(json.dumps(data)) == data
    assert {"schema_version", "task", "config", "outcome", "stop_reason", "counts", "bytes"} <= set(data)
    assert data["outcome"] == "success" and data["counts"]["iterations"] == 3
    assert data["bytes"]["total"] > data["bytes"]["screenshots"] > data["bytes"]["events"] > 0
    text = format_info(data)
    assert "chrome-0 [chrome]" in text and "success (budget)" in text and "3 iterations" in text


@pytest.mark.parametrize("which", ["nodes", "calls", "iterations", "selections"])
def test_write_table_round_trips_in_each_format(traces, tmp_path, which):
    expected = getattr(TraceReader(traces[2]), which)()
    csv_text = write_table(traces[2], which, "csv")
    assert len(pd.read_csv(io.StringIO(csv_text))) == len(expected)
    records = json.loads(write_table(traces[2], which, "json"))
    assert [r[expected.columns[0]] for r in records] == expected.iloc[:, 0].tolist()
    out = tmp_path / f"{which}.parquet"
    assert write_table(traces[2], which, "parquet", out) is None
    back = pd.read_parquet(out)
    assert list(back.columns) == list(expected.columns) and len(back) == len(expected)


def test_sequences_are_json_arrays_in_csv(traces):
    nodes = pd.read_csv(io.StringIO(write_table(traces[0], "nodes", "csv")))
    assert json.loads(nodes.loc[1, "actions"]) == list(TraceReader(traces[0]).nodes().loc[1, "actions"])


def test_the_table_format_follows_the_output_suffix_unless_given(traces, tmp_path):
    assert write_table(traces[0], "nodes", None, tmp_path / "n.parquet") is None
    assert list(pd.read_parquet(tmp_path / "n.parquet").columns) == list(TraceReader(traces[0]).nodes().columns)
    write_table(traces[0], "nodes", None, tmp_path / "n.JSON")
    assert isinstance(json.loads((tmp_path / "n.JSON").read_text()), list)
    write_table(traces[0], "nodes", None, tmp_path / "n.txt")  # no known suffix: csv
    assert (tmp_path / "n.txt").read_text().startswith("id,parent,")
    assert write_table(traces[0], "nodes").startswith("id,parent,")  # stdout: csv
    write_table(traces[0], "nodes", "json", tmp_path / "n.out")  # a format given for an unknown suffix
    assert isinstance(json.loads((tmp_path / "n.out").read_text()), list)
    with pytest.raises(UsageError, match="--format csv but -o .*names parquet"):
        write_table(traces[0], "nodes", "csv", tmp_path / "m.parquet")
    assert not (tmp_path / "m.parquet").exists()  # refused before anything is written


def test_write_table_rejects_bad_arguments(traces):
    with pytest.raises(UsageError, match="valid tables: nodes, calls"):
        write_table(traces[0], "edges", "csv")
    with pytest.raises(UsageError, match="valid formats"):
        write_table(traces[0], "nodes", "xlsx")
    with pytest.raises(UsageError, match="output file"):
        write_table(traces[0], "nodes", "parquet")


def test_stats_per_domain(traces):
    per_domain, means = stats_frame(traces)
    assert per_domain.to_dict(orient="list") == {"domain": ["chrome", "sim", "all"], "tasks": [2, 1, 3],
                                                 "successes": [1, 0, 1], "success_rate": [50.0, 0.0, 33.33]}
    assert means["iterations"].tolist() == [3.5, 5.0, 4.0]
    assert means["tokens"].tolist() == [1510.0, 3010.0, 2010.0] and means["time_s"].tolist() == [15.0, 30.0, 20.0]
    data = stats_dict([traces[0].parent])  # a folder of traces
    assert data["runs"] == 3 and data["incomplete"] == 0 and data["domains"][-1]["success_rate"] == 33.33
    with pytest.raises(UsageError):
        stats_frame([])


def test_recover_file_on_a_truncated_trace(traces, tmp_path):
    data = traces[1].read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[:len(data) // 2])
    report = recover_file(cut, tmp_path / "fixed.mcap")
    assert json.loads(json.dumps(report)) == report
    assert report["complete"] is False and report["lost_bytes"] > 0 and report["events"] > 0
    with pytest.warns(TruncatedTraceWarning):
        broken = TraceReader(cut).events()
    assert TraceReader(tmp_path / "fixed.mcap").events() == broken


def test_export_foxglove(traces, tmp_path):
    out = tmp_path / "fox.mcap"
    summary = export_foxglove(traces[0], out)
    original = TraceReader(traces[0])
    observations = [e for e in original.events() if isinstance(e, ObservationCaptured)]
    with open(out, "rb") as f:
        reader = make_reader(f, validate_crcs=True)
        channels = {c.topic: c for c in reader.get_summary().channels.values()}
        schema = reader.get_summary().schemas[channels["/screenshots"].schema_id]
        assert (schema.name, schema.encoding, channels["/screenshots"].message_encoding) == (
            "foxglove.CompressedImage", "jsonschema", "json")
        assert set(json.loads(schema.data)["properties"]) == {"timestamp", "frame_id", "data", "format"}
        shots = [json.loads(m.data) for _, _, m in reader.iter_messages(topics=["/screenshots"])]
    assert summary["screenshot_messages"] == len(shots) >= len(observations)
    by_frame = [s for s in shots[:len(observations) + 5] if s["frame_id"]]
    for obs in observations[:3]:
        match = next(s for s in by_frame if s["frame_id"] == obs.node)
        assert base64.b64decode(match["data"]) == original.screenshot(obs.screenshot) and match["format"] == "png"
        assert set(match["timestamp"]) == {"sec", "nsec"}
    copy = TraceReader(out)  # still a whole trace
    assert copy.events() == original.events() and set(copy.screenshots) == set(original.screenshots)


def test_every_public_module_is_exported():
    for info in pkgutil.iter_modules(recorder.__path__):
        if info.name.startswith("_"):
            continue
        module = importlib.import_module(f"recorder.{info.name}")
        assert module.__doc__ and len(module.__doc__.strip().splitlines()[0]) < 120, info.name
        missing = [n for n in module.__all__ if getattr(recorder, n, None) is not getattr(module, n)]
        assert not missing, (info.name, missing)  # importable from the package (its __all__ is the short list)
    assert all(hasattr(recorder, n) for n in recorder.__all__)


@pytest.mark.parametrize("command", [["info"], ["table", "{trace}", "nodes"], ["explain"]])  # stats counts it as incomplete, silently
def test_a_damaged_trace_warns_in_one_line_from_the_cli(traces, tmp_path, command):
    """The real CLI process (default warning filters): the warning is one `warning: ...` line, no
    Python `file:line: Category:` form and no source line under it; the command still succeeds."""
    import subprocess
    import sys

    data = traces[0].read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) * 3 // 4])
    args = [a.replace("{trace}", str(cut)) for a in command]
    if "{trace}" not in " ".join(command):
        args.append(str(cut))
    done = subprocess.run([sys.executable, "-m", "alpha_trace.cli", *args], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    lines = done.stderr.splitlines()
    assert lines and all(line.startswith("warning: trace ") and "recover" in line for line in lines), lines
    assert "Warning:" not in done.stderr and ".py:" not in done.stderr


@pytest.fixture
def corpus_with_strays(traces, tmp_path):
    """The three runs and, among them, an empty file, a text file and a folder, all named .mcap."""
    folder = tmp_path / "corpus"
    folder.mkdir()
    for t in traces:
        (folder / t.name).write_bytes(t.read_bytes())
    (folder / "a-empty.mcap").write_bytes(b"")
    (folder / "b-notes.mcap").write_text("not a trace\n")
    (folder / "c-folder.mcap").mkdir()
    return folder


def test_stats_leaves_unreadable_files_out_when_asked_and_names_them(corpus_with_strays):
    unreadable: list[Unreadable] = []
    shown: list[list[str]] = []

    def progress(files):
        shown.append([f.name for f in files])
        return files

    per_domain, _ = stats_frame([corpus_with_strays], unreadable=unreadable, progress=progress)
    assert per_domain["tasks"].tolist() == [2, 1, 3]  # the three runs, as without the strays
    assert [Path(u.path).name for u in unreadable] == ["a-empty.mcap", "b-notes.mcap", "c-folder.mcap"]
    assert "empty file" in unreadable[0].error and "MCAP magic" in unreadable[1].error
    assert "is a directory" in unreadable[2].error
    assert shown == [["a-empty.mcap", "b-notes.mcap", "c-folder.mcap", "run0.mcap", "run1.mcap", "run2.mcap"]]
    data = stats_dict([corpus_with_strays], unreadable=[])
    assert data["runs"] == 3 and [Path(u["path"]).name for u in data["unreadable"]] == [
        "a-empty.mcap", "b-notes.mcap", "c-folder.mcap"]
    assert "unreadable" not in stats_dict([corpus_with_strays / "run0.mcap"])


def test_stats_without_the_list_stops_at_the_first_unreadable_file(corpus_with_strays):
    with pytest.raises(NotMcapError, match="empty file"):
        stats_frame([corpus_with_strays])


def test_stats_when_no_file_is_a_trace(corpus_with_strays):
    strays = [corpus_with_strays / "a-empty.mcap", corpus_with_strays / "b-notes.mcap"]
    unreadable: list[Unreadable] = []
    with pytest.raises(NoReadableTracesError, match="none of the 2 files is a readable trace; the first: .*empty file"):
        stats_frame(strays, unreadable=unreadable)
    assert len(unreadable) == 2
