"""Scaling with node count up to 5,000 nodes: trace size, record, replay, node table and .rrd export, each as an exponent.

    .venv/bin/python -m benchmarks.node_scaling [--iterations 50,150,450,1400] [--repeats 3] [--json PATH]
                                                [--merge benchmarks/results.json]

Each point is one scripted-model run of an infeasible sim task (it never stops early: every
iteration of the budget expands, K=5), recorded with McapRecorder; then, on its trace, ``repeats``
replays (``replay_trace``, no output) and ``TraceReader(path).nodes()`` reads, each measure the median
of its timings, and one ``viz.export_rrd``. The replay and the export are timed as the commands run
them (``alpha-trace replay`` from the trace alone and ``alpha-trace view --save`` pause the cyclic
collector: alpha_trace/cli), and again as a library call in a process that leaves the collector on
(``replay_collector_on_s``, ``rrd_collector_on_s``, reported beside them with their own exponents). Every timing starts after a full garbage collection
(outside the timing), so the recording's garbage is not collected inside the first replay. The
exponent of each measure is the least-squares slope of log(measure) against log(nodes); a cost that
grows no faster than the work has one of at most 1.1. ``--merge`` puts the result in a results file's
``scaling`` entry and lists the run (commit, load) in its ``meta.runs``. With one replay per point, on a machine shared
with other work, the slope of ``replay_s`` between two budgets moved by 0.1 from one run to the next.
"""

from __future__ import annotations

import argparse
import contextlib
import gc
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from benchmarks.corpus_figures import exponent

__all__ = ["measure_node_scaling", "LIMIT", "TASK", "GRIDS", "METRICS", "DIAGNOSTICS"]

LIMIT = 1.1
TASK = "sim/vlc/trim-video"  # infeasible: the scripted model spends the whole budget
GRIDS = {"full": (50, 150, 450, 1400), "quick": (5, 15, 45), "tiny": (1, 3)}
METRICS = ("trace_bytes", "record_s", "replay_s", "nodes_s", "rrd_s")
DIAGNOSTICS = ("replay_collector_on_s", "rrd_collector_on_s")  # the library calls with the collector left on


def _timed(fn: Any, *args: Any, repeats: int = 1, paused: bool = False) -> float:
    """The median of ``repeats`` timings of ``fn(*args)``, each after a full garbage collection
    (``paused``: inside ``collector_paused``, as the CLI runs it)."""
    from alpha_trace.gcpause import collector_paused

    seconds = []
    for _ in range(repeats):
        gc.collect()
        with collector_paused() if paused else contextlib.nullcontext():
            t0 = time.perf_counter()
            fn(*args)
            seconds.append(time.perf_counter() - t0)
    return statistics.median(seconds)


def measure_node_scaling(directory: str | Path, iterations: tuple[int, ...] = GRIDS["full"], *, expansion: int = 5,
                         task: str = TASK, repeats: int = 3) -> dict[str, Any]:
    """One row per budget (nodes and every measure) and each measure's exponent against nodes."""
    from benchmarks.runner import record_trace
    from recorder import TraceReader
    from replay import replay_trace
    from viz import export_rrd

    rows = []
    for n in iterations:
        path, result, record_s = record_trace(Path(directory) / f"nodes-{n}.mcap", task, n, expansion)
        rrd = Path(directory) / f"nodes-{n}.rrd"
        rows.append({"iterations": n, "K": expansion, "nodes": result.nodes, "trace_bytes": path.stat().st_size,
                     "record_s": round(record_s, 4),
                     "replay_s": round(_timed(replay_trace, path, repeats=repeats, paused=True), 4),
                     "nodes_s": round(_timed(lambda: TraceReader(path).nodes(), repeats=repeats), 4),
                     "rrd_s": round(_timed(export_rrd, str(path), str(rrd), paused=True), 4),
                     "replay_collector_on_s": round(_timed(replay_trace, path, repeats=repeats), 4),
                     "rrd_collector_on_s": round(_timed(export_rrd, str(path), str(rrd)), 4)})
        path.unlink()
        rrd.unlink()
    counts = [r["nodes"] for r in rows]
    exponents = {m: exponent(counts, [r[m] for r in rows]) for m in METRICS}
    return {"task": task, "limit": LIMIT, "repeats": repeats, "rows": rows, "exponents": exponents,
            "holds": {m: None if e is None else e <= LIMIT for m, e in exponents.items()},
            "diagnostics": {m: exponent(counts, [r[m] for r in rows]) for m in DIAGNOSTICS}}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.node_scaling", description=__doc__.splitlines()[0])
    ap.add_argument("--iterations", default=",".join(map(str, GRIDS["full"])))
    ap.add_argument("--repeats", type=int, default=3, help="replays and node-table reads per point (their median)")
    ap.add_argument("--json", dest="json_path", default=None)
    ap.add_argument("--merge", default=None, help="a results.json whose scaling entry to replace")
    args = ap.parse_args(argv)
    if args.repeats < 1:
        ap.error("--repeats must be at least 1")
    from benchmarks.suite import _commit, _load

    before, t0 = _load(), time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="alpha-trace-nodes-") as tmp:
        out = measure_node_scaling(tmp, tuple(int(x) for x in args.iterations.split(",")), repeats=args.repeats)
    command = " ".join(["python -m benchmarks.node_scaling", *(sys.argv[1:] if argv is None else argv)])
    run = {"parts": ["scaling"], "commit": _commit(), "command": command, "repeats": args.repeats,
           "wall_s": round(time.perf_counter() - t0, 1), "load_average_1min": [before, _load()],
           "finished": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
    for r in out["rows"]:
        print(json.dumps(r))
    for m, e in out["exponents"].items():
        verdict = {True: "holds", False: "MISSES", None: "n/a (one point)"}[out["holds"][m]]
        print(f"{m:12s} exponent {e}: {verdict} (limit {LIMIT})")
    for m, e in out["diagnostics"].items():
        print(f"{m:12s} exponent {e} (diagnostic: the library call with the collector on)")
    print(f"load average (1 min) before and after: {run['load_average_1min']}")
    if args.json_path:
        Path(args.json_path).write_text(json.dumps(out, indent=1) + "\n")
    if args.merge:
        path = Path(args.merge)
        results = json.loads(path.read_text())
        results["scaling"] = out
        results.setdefault("meta", {}).setdefault("runs", []).append(run)
        path.write_text(json.dumps(results, indent=1, default=str) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
