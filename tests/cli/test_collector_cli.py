"""The commands that own their process pause the cyclic collector around a replay from the trace alone and
an .rrd export, and give it back as they found it; a replay that asks a live model keeps it running."""

from __future__ import annotations

import gc
from pathlib import Path

import pytest
from typer.testing import CliRunner

from alpha_trace.cli import app

runner = CliRunner()
TRACE = Path(__file__).resolve().parents[2] / "sample_runs" / "writer-landscape-dive.mcap"


def _spy(monkeypatch: pytest.MonkeyPatch, module: object, name: str) -> list[bool]:
    """Record whether the collector runs each time ``module.name`` is called (the call itself goes on)."""
    seen: list[bool] = []
    original = getattr(module, name)

    def spied(*args, **kwargs):
        seen.append(gc.isenabled())
        return original(*args, **kwargs)

    monkeypatch.setattr(module, name, spied)
    return seen


def test_check_runs_with_the_collector_paused_and_restores_it(monkeypatch):
    import replay.check

    seen = _spy(monkeypatch, replay.check, "check_traces")
    assert gc.isenabled()
    res = runner.invoke(app, ["check", str(TRACE), "-q"])
    assert res.exit_code == 0, res.output
    assert "1 of 1 traces replay identically" in res.output
    assert seen == [False] and gc.isenabled()


@pytest.mark.parametrize("extra,paused", [([], True), (["--on-miss", "skip"], True),
                                          (["--on-miss", "live", "--llm", "scripted"], False),
                                          (["--on-miss", "LIVE", "--llm", "scripted"], False),
                                          (["--env", "live"], False)])
def test_replay_pauses_only_when_it_runs_from_the_trace_alone(monkeypatch, tmp_path, extra, paused):
    import replay.replayer

    seen = _spy(monkeypatch, replay.replayer, "replay_trace")
    res = runner.invoke(app, ["replay", str(TRACE), "-o", str(tmp_path / "r.mcap"), "-q", *extra])
    assert res.exit_code == 0, res.output
    assert seen == [not paused] and gc.isenabled()


def test_a_failing_command_gives_the_collector_back(monkeypatch, tmp_path):
    res = runner.invoke(app, ["check", str(tmp_path / "missing.mcap"), "-q"])
    assert res.exit_code != 0 and "missing.mcap" in res.output
    assert gc.isenabled()


def test_view_save_exports_with_the_collector_paused(monkeypatch, tmp_path):
    import viz.export

    seen = _spy(monkeypatch, viz.export, "export_rrd")
    rrd = tmp_path / "v.rrd"
    res = runner.invoke(app, ["view", str(TRACE), "--save", str(rrd)])
    assert res.exit_code == 0, res.output
    assert seen == [False] and gc.isenabled() and rrd.stat().st_size > 0


def test_a_collector_switched_off_by_the_caller_stays_off(monkeypatch):
    gc.disable()
    try:
        res = runner.invoke(app, ["check", str(TRACE), "-q"])
        assert res.exit_code == 0, res.output
        assert not gc.isenabled()
    finally:
        gc.enable()
