"""The code agent in replay: the golden trace of a sim files task solved through the code agent replays
identically, serves each program's result by prefix, runs with ``code_agent=false`` from its cache, and
a trace from before the code agent still reads."""

from __future__ import annotations

from pathlib import Path

from typer.testing import CliRunner

from alpha_trace.cli import app
from alpha_trace.code.programs import program_of
from alpha_trace.code.step import OFF
from alpha_trace.events import ActionExecuted, CodeExecuted, LLMCalled, RunStarted
from recorder import TraceReader
from replay import replay_trace

GOLDEN = Path(__file__).resolve().parents[2] / "sample_runs" / "files-rename-code-agent.mcap"
OLD = Path(__file__).resolve().parent / "data" / "before-code-agent.mcap"


def test_the_golden_trace_is_solved_through_the_code_agent_and_replays_identically() -> None:
    reader = TraceReader(GOLDEN)
    assert reader.info.outcome == "success"
    programs = [program_of(a) for a in reader.run_finished.final_actions]
    assert ("sim-shell", "rename '~/Documents/report-draft.txt' 'report-final.txt'") in programs
    steps = [e for e in reader.events() if isinstance(e, CodeExecuted)]
    assert any(s.exit_status == 0 and s.changed for s in steps) and any(s.stop == "done" for s in steps)
    table = reader.code()
    assert len(table) == len(steps) and list(table["node"]) == [s.node for s in steps]
    replayed = replay_trace(GOLDEN, verify=True)
    assert replayed.identical, replayed.first_divergence
    assert replayed.coverage.cached == replayed.coverage.total  # every code call from cache too


def test_with_the_code_agent_off_the_replay_is_served_from_cache_and_refuses_the_call(tmp_path: Path) -> None:
    out = tmp_path / "off.mcap"
    result = replay_trace(GOLDEN, overrides={"code_agent": "false"}, on_miss="skip", output=out)
    assert result.result.error is None and result.outcome != "error"
    cov = result.coverage
    assert cov.cached >= 0.8 * cov.total and cov.live == 0  # the ablated search asks the recording's questions
    events = TraceReader(out).events()
    assert not [e for e in events if isinstance(e, CodeExecuted)]
    assert not [e for e in events if isinstance(e, LLMCalled) and e.purpose == "code"]
    refused = [e for e in events if isinstance(e, ActionExecuted) and e.action.startswith("call_code_agent(")]
    assert refused and all(not e.valid and e.info["invalid_action"] == OFF for e in refused)
    assert next(e for e in events if isinstance(e, RunStarted)).config["code_agent"] is False


def test_table_code_lists_the_steps_and_an_old_trace_still_reads(tmp_path: Path) -> None:
    runner = CliRunner()
    listed = runner.invoke(app, ["table", str(GOLDEN), "code", "--format", "json"])
    assert listed.exit_code == 0 and '"program": "rename' in listed.output
    old = TraceReader(OLD)
    assert old.run_started.code_surface == {} and "code_agent" not in old.run_started.config
    assert old.code().empty and list(old.code().columns)[:4] == ["iteration", "seq", "node", "step"]
    for argv in (["info", str(OLD)], ["table", str(OLD), "code"], ["explain", str(OLD)],
                 ["view", str(OLD), "--save", str(tmp_path / "old.rrd")]):
        done = runner.invoke(app, argv)
        assert done.exit_code == 0, (argv, done.output)


def test_a_sweep_ablates_the_code_agent_from_cache(tmp_path: Path) -> None:
    import pandas as pd

    out = tmp_path / "code.parquet"
    done = CliRunner().invoke(app, ["sweep", str(GOLDEN), "--grid", "code_agent=true,false", "--on-miss", "skip",
                                    "-o", str(out), "-q"])
    assert done.exit_code == 0, done.output
    rows = pd.read_parquet(out).set_index("cell")
    on, off = rows.loc["code_agent=true"], rows.loc["code_agent=false"]
    assert (bool(on["code_agent"]), bool(off["code_agent"])) == (True, False)
    assert on["outcome"] == "success" and on["skipped"] == 0 and on["live"] == 0  # the recording, from cache
    assert off["live"] == 0 and off["cached"] > 0 and off["calls"] < on["calls"]  # no code calls; no live model
