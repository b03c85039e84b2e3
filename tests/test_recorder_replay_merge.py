"""benchmarks.recorder_replay.merge: a partial run replaces its six figures of a results file and says so."""

from __future__ import annotations

from benchmarks.recorder_replay import FIGURES, merge


def _figure(value: float) -> dict:
    return {"value": value, "target": 1.0, "op": "<=", "baseline": 1.0, "holds": value <= 1.0}


def test_merge_replaces_only_the_measured_figures_and_lists_the_run():
    results = {w: {name: _figure(9.0) for name in (*FIGURES, "P1", "P5")} for w in ("sim", "osworld")}
    results["meta"] = {"commit": "old", "runs": [{"parts": ["sim"]}]}
    measured = {w: {name: _figure(0.5) for name in FIGURES} for w in ("sim", "osworld")}
    measured["meta"] = {"commit": "new", "figures": list(FIGURES)}
    out = merge(results, measured, note="why")
    for workload in ("sim", "osworld"):
        assert all(out[workload][name]["value"] == 0.5 for name in FIGURES)
        assert out[workload]["P1"]["value"] == out[workload]["P5"]["value"] == 9.0
    assert out["meta"]["commit"] == "old"
    assert out["meta"]["runs"] == [{"parts": ["sim"]}, {"commit": "new", "figures": list(FIGURES), "note": "why"}]
