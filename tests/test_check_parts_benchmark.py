"""benchmarks.check_parts on a sample run: the parts are timed inside real checks and add up to them."""

from __future__ import annotations

from pathlib import Path

import pytest

import alpha_trace.runner as runner
import replay.replayer as replayer
from benchmarks.check_parts import main, measure_check_parts

SAMPLE = sorted((Path(__file__).resolve().parents[1] / "sample_runs").glob("*.mcap"))[0]


def test_the_parts_of_a_check_add_up_and_the_wrapped_functions_are_restored():
    before = (runner.run_search, replayer.first_divergence)
    r = measure_check_parts(SAMPLE, repeats=2)
    assert (runner.run_search, replayer.first_divergence) == before
    assert r["events"] > 0 and r["calls"] > 0 and r["repeats"] == 2
    parts = r["parts_s"]
    assert parts["search"] > 0 and parts["compare"] > 0 and parts["rest"] > 0
    assert sum(parts.values()) == pytest.approx(r["check_s"], rel=0.35)  # medians of sums against sums of medians
    assert r["check_over_decode"] == pytest.approx(r["check_s"] / r["decode_s"], rel=0.1)  # of 4-decimal seconds
    assert r["parts_over_decode"]["search"] == pytest.approx(parts["search"] / r["decode_s"], rel=0.1)


def test_bad_input_is_one_error_line_and_exit_1(tmp_path, capsys):
    assert main([str(tmp_path / "nope.mcap")]) == 1
    assert capsys.readouterr().err == f"error: no trace at {tmp_path / 'nope.mcap'}\n"
    assert main([str(SAMPLE), "--repeats", "0"]) == 1
    assert capsys.readouterr().err == "error: repeats must be at least 1\n"
