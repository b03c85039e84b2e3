"""The sweep DataFrame, its store (journal + Parquet, the lock), the progress bar and the summary tables."""

from __future__ import annotations

import io
import math

import pandas as pd
import pytest

from alpha_trace.config import CONFIG_KEYS
from alpha_trace.errors import UsageError
from replay.sweep.progress import ProgressBar
from replay.sweep.results import COLUMNS, ResultStore, SweepBusyError, results_frame
from replay.sweep.summaries import cell_table, delta_table, domain_table, format_summary, summary_dict


def _row(job: str, cell: str, domain: str, outcome: str, **extra) -> dict:
    return {"job": job, "mode": "replay", "trace": f"{job}.mcap", "task": f"sim/{domain}/t", "domain": domain,
            "feasible": True, "cell": cell, "iterations": 3, "c": 0.5, "backup": "max", "oracle_stop": False,
            "outcome": outcome, "success": outcome == "success", "stop_reason": "budget", "score": None,
            "cached": 10, "live": 0, "skipped": 2, "nodes": 5, "calls": 12, "depth": 3, "wall_s": 0.5, "env": "recorded",
            **extra}


def test_frame_has_every_config_key_and_keeps_its_dtypes_through_parquet(tmp_path):
    assert set(CONFIG_KEYS) <= set(COLUMNS)
    assert {"outcome", "stop_reason", "score", "cached", "live", "skipped", "nodes", "calls", "best_value",
            "wall_s"} <= set(COLUMNS)
    frame = results_frame([_row("a", "x", "chrome", "success"), _row("b", "x", "files", "failure", score=0.5)])
    assert list(frame.columns) == list(COLUMNS)
    assert str(frame["iterations"].dtype) == "int64" and str(frame["c"].dtype) == "float64"
    assert math.isnan(frame["score"][0]) and frame["score"][1] == 0.5
    frame.to_parquet(tmp_path / "f.parquet", index=False)
    pd.testing.assert_frame_equal(pd.read_parquet(tmp_path / "f.parquet"), frame)


def test_store_reuses_parquet_and_journal_rows_and_skips_a_torn_line(tmp_path):
    out = tmp_path / "r.parquet"
    with ResultStore(out) as store:
        store.add(_row("a", "x", "chrome", "success"))
        store.save([_row("a", "x", "chrome", "success")])
        assert not store.journal.read_text()
        store.add(_row("b", "x", "files", "failure"))
    assert store.journal.exists()  # the journal holds what the Parquet file does not yet
    with open(store.journal, "a") as fh:
        fh.write('{"job": "c", "cell": "x", "outc')  # a kill in the middle of a line
    rows = ResultStore(out).load()
    assert sorted(rows) == ["a", "b"]
    assert rows["a"]["outcome"] == "success" and rows["b"]["domain"] == "files"


def test_a_second_sweep_on_one_output_is_refused(tmp_path):
    with ResultStore(tmp_path / "r.parquet"):
        with pytest.raises(SweepBusyError) as info:
            ResultStore(tmp_path / "r.parquet").open()
    assert info.value.exit_code == 2


def test_results_go_to_a_local_path(tmp_path):
    with pytest.raises(UsageError, match="local path"):
        ResultStore("s3://bucket/r.parquet")
    assert ResultStore(f"file://{tmp_path}/r.parquet").output == tmp_path / "r.parquet"


def test_an_unrelated_parquet_file_is_not_overwritten(tmp_path):
    pd.DataFrame({"a": [1]}).to_parquet(tmp_path / "other.parquet")
    with pytest.raises(UsageError, match="not a sweep"):
        ResultStore(tmp_path / "other.parquet").load()


def test_progress_bar_counts_reused_errors_and_time_left():
    now = [0.0]
    stream = io.StringIO()
    bar = ProgressBar(4, reused=1, stream=stream, interval=0.0, width=8, clock=lambda: now[0])
    now[0] = 10.0
    bar.update()
    assert bar.line() == "sweep [####----] 2/4 jobs (1 reused) 00:10 elapsed ~00:20 left"
    bar.update(error=True)
    bar.update()
    assert stream.getvalue().splitlines()[-1] == "sweep [########] 4/4 jobs (1 reused, 1 errors) 00:10 elapsed"
    silent = io.StringIO()
    ProgressBar(2, stream=silent, enabled=False).update()
    assert silent.getvalue() == ""


def _sweep_frame() -> pd.DataFrame:
    rows = [_row("1", "base", "chrome", "success"), _row("2", "base", "chrome", "failure"),
            _row("3", "base", "files", "success"), _row("4", "base", "files", "unknown"),
            _row("5", "mean", "chrome", "failure"), _row("6", "mean", "chrome", "failure"),
            _row("7", "mean", "files", "success"), _row("8", "mean", "files", "error")]
    return results_frame(rows)


def test_cell_table_rates_over_evaluated_runs_with_the_delta_against_the_base():
    table = cell_table(_sweep_frame()).set_index("cell")
    assert table.loc["base", "runs"] == 4 and table.loc["base", "unknown"] == 1
    assert table.loc["base", "success_rate"] == pytest.approx(66.67)  # 2 of the 3 evaluated
    assert table.loc["mean", "success_rate"] == 25.0 and table.loc["mean", "errors"] == 1  # an error fails
    assert table.loc["mean", "delta"] == pytest.approx(-41.67) and table.loc["base", "delta"] == 0
    assert table.loc["base", "cached_pct"] == pytest.approx(100 * 40 / 48, abs=0.1)
    assert cell_table(_sweep_frame(), base="mean").set_index("cell").loc["base", "delta"] == pytest.approx(41.67)


def test_a_file_that_is_no_trace_is_no_run_the_tables_leave_it_out_and_name_it():
    from replay.sweep.plots import curve

    stray = {**_row("9", "base", "chrome", "error"), "task": None, "domain": None, "nodes": None, "calls": None,
             "depth": None, "trace": "runs/killed.mcap", "error": "NotMcapError: runs/killed.mcap is not an MCAP file"}
    frame = results_frame([_row("1", "base", "chrome", "success"), _row("2", "base", "files", "success"), stray])
    table = cell_table(frame).set_index("cell")
    assert (table.loc["base", "runs"], table.loc["base", "errors"], table.loc["base", "success_rate"]) == (2, 0, 100.0)
    assert list(domain_table(frame).columns) == ["cell", "chrome", "files", "all"]  # no "unknown" domain
    assert domain_table(frame).set_index("cell").loc["base", "all"] == 100.0
    assert summary_dict(frame)["unreadable"] == ["runs/killed.mcap"]
    text = format_summary(frame)
    assert "note: 1 of 3 rows left out of the tables: their file could not be read as a trace (runs/killed.mcap)" in text
    assert curve(frame, "c", {"c": 0.5}).set_index("c").loc[0.5, "runs"] == 2
    assert summary_dict(_sweep_frame())["unreadable"] == [] and "could not be read" not in format_summary(_sweep_frame())


def test_domain_and_delta_tables_have_the_papers_shape():
    domains = domain_table(_sweep_frame()).set_index("cell")
    assert list(domains.columns) == ["chrome", "files", "all"]
    assert domains.loc["base", "chrome"] == 50.0 and domains.loc["base", "files"] == 100.0
    assert domains.loc["mean", "chrome"] == 0.0 and domains.loc["mean", "files"] == 50.0
    deltas = delta_table(_sweep_frame()).set_index("cell")
    assert deltas.loc["mean", "chrome"] == -50.0 and deltas.loc["base"].eq(0).all()
    summary = summary_dict(_sweep_frame())
    assert summary["base"] == "base" and [c["cell"] for c in summary["cells"]] == ["base", "mean"]
    text = format_summary(_sweep_frame())
    assert "success rate per domain" in text and "difference against 'base'" in text
    assert "note: 1 of 8 runs ended 'unknown'" in text and "--env live" in text  # row 4, replayed on recorded
    live = results_frame([_row(str(i), "base", "files", "unknown", env="live") for i in range(2)])
    assert "note:" not in format_summary(live)  # a live environment scored what it could: nothing to suggest
    with pytest.raises(UsageError, match="not a cell"):
        cell_table(_sweep_frame(), base="nope")
