"""P3, P4v and P4w alone, on both workloads, measured as ``python -m benchmarks`` measures them, optionally merged into results.json.

    .venv/bin/python -m benchmarks.recorder_replay [--merge benchmarks/results.json] [--json PATH]

The recorder's and the replay's figures without the rest of the suite (about 4 minutes instead of 11):

- sim: P3 by benchmarks.recorder_figures.measure_p3 on runner's full-size recipe (20 iterations, K=5,
  the dive), P4v and P4w by benchmarks.replay_split on suite's sim P4 trace;
- osworld: the generated OSWorld-sized trace (benchmarks.osworld_trace), P3 as osworld_figures
  measures it (the render cache warm) and P4v/P4w by replay_split on the trace.

``--merge`` replaces those six entries of a results file (the other figures stay as they were) and
adds a ``meta.runs`` entry saying what was measured, at which commit and load.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

__all__ = ["FIGURES", "measure", "merge"]

FIGURES = ("P3", "P4v", "P4w")


def _sim(tmp: Path) -> dict[str, Any]:
    from alpha_trace.config import SearchConfig
    from benchmarks import recorder_figures as rf
    from benchmarks.replay_split import measure_p4_split, record_sim_trace
    from benchmarks.runner import P4_TASK, SIZES

    sizes = SIZES["full"]
    config = SearchConfig(iterations=sizes.iterations, expansion=sizes.expansion, seed=0, dive=True)
    run = rf.record_run(tmp, config=config)
    p3 = rf.measure_p3(run.task, config, tmp, repeats=sizes.repeats)
    p3.pop("figure", None)
    trace = record_sim_trace(tmp / "p4-split.mcap", task=P4_TASK, iterations=sizes.iterations,
                             expansion=sizes.expansion, dive=True)
    return {"P3": p3, **measure_p4_split(trace, repeats=sizes.repeats)}


def _osworld(tmp: Path) -> dict[str, Any]:
    from benchmarks.osworld_figures import _p3, _record
    from benchmarks.osworld_trace import OSWORLD
    from benchmarks.replay_split import measure_p4_split

    run = _record(OSWORLD, tmp)
    return {"P3": _p3(OSWORLD, tmp, 3), **measure_p4_split(run.path, repeats=3)}


def measure() -> dict[str, Any]:
    """``{"sim": {...}, "osworld": {...}, "meta": {...}}`` with the three figures of each workload."""
    from benchmarks.suite import _commit, _load

    out: dict[str, Any] = {}
    load: dict[str, list[float]] = {}
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="alpha-trace-recorder-replay-") as root:
        for name, part in (("sim", _sim), ("osworld", _osworld)):
            before, start = _load(), time.perf_counter()
            folder = Path(root) / name
            folder.mkdir()
            out[name] = part(folder)
            load[name] = [before, _load(), round(time.perf_counter() - start, 1)]
    out["meta"] = {"parts": ["sim", "osworld"], "figures": list(FIGURES), "commit": _commit(),
                   "command": "python -m benchmarks.recorder_replay --merge benchmarks/results.json",
                   "wall_s": round(time.perf_counter() - t0, 1), "load_average_1min": load,
                   "finished": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
    return out


def merge(results: dict[str, Any], measured: dict[str, Any], note: str = "") -> dict[str, Any]:
    """``results`` with the measured figures in place of its own, and the run listed in ``meta.runs``."""
    for workload in ("sim", "osworld"):
        for name in FIGURES:
            results.setdefault(workload, {})[name] = measured[workload][name]
    run = dict(measured["meta"])
    if note:
        run["note"] = note
    results.setdefault("meta", {}).setdefault("runs", []).append(run)
    return results


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.recorder_replay", description=__doc__.splitlines()[0])
    ap.add_argument("--merge", default=None, help="a results.json whose P3, P4v and P4w entries to replace")
    ap.add_argument("--note", default="", help="said in the merged run's meta entry")
    ap.add_argument("--json", dest="json_path", default=None, help="write what was measured here")
    args = ap.parse_args(argv)
    measured = measure()
    for workload in ("sim", "osworld"):
        for name in FIGURES:
            f = measured[workload][name]
            print(f"{workload:8s} {name:4s} {f['value']} (target {f['op']} {f['target']}; baseline {f['baseline']} s): "
                  f"{'holds' if f['holds'] else 'MISSES'}")
    print(f"load average (1 min) per part [before, after, s]: {measured['meta']['load_average_1min']}")
    if args.json_path:
        Path(args.json_path).write_text(json.dumps(measured, indent=1, default=str) + "\n")
    if args.merge:
        path = Path(args.merge)
        path.write_text(json.dumps(merge(json.loads(path.read_text()), measured, args.note), indent=1, default=str) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
