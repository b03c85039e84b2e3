"""`check -j 2` against `check -j 1` on a folder of golden traces, over the machine's ceiling, interleaved.

    .venv/bin/python -m benchmarks.check_jobs [--traces DIR] [--count 8] [--rounds 3] [--json PATH]

A regression suite checks many traces, and each check is a replay in one thread. ``check_traces(jobs=N)``
checks N at once, each in a process of its own. Each round here measures:
- the machine's ceiling (``benchmarks.sweep_scaling.machine_ceiling``: a pure-Python loop alone and
  twice at once);
- checking every trace one after another, then two at a time, with the side that goes first
  alternating by round;
- the ceiling again.

Both checks run with the cyclic collector paused, as ``alpha-trace check`` runs them. Reported: the
median speed-up, and the median of each round's speed-up over its ceiling (the mean of the two
ceilings around it). The traces are ``count`` sim runs recorded here (``sweep_scaling.record_traces``:
8 iterations at K=3 with the dive, at least 120 nodes each), or the ``*.mcap`` files under ``--traces``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

__all__ = ["measure_check_jobs"]


def _timed_check(traces: list[Path], jobs: int) -> tuple[float, list[Any]]:
    from alpha_trace.gcpause import collector_paused
    from replay.check import check_traces

    with collector_paused():
        t0 = time.perf_counter()
        results = check_traces(traces, jobs=jobs)
        return time.perf_counter() - t0, results


def measure_check_jobs(traces: list[Path], *, rounds: int = 3, jobs: int = 2) -> dict[str, Any]:
    """The rounds' timings, speed-ups and ceilings (see the module's docstring)."""
    from benchmarks.sweep_scaling import machine_ceiling

    if rounds < 1 or len(traces) < 2:
        raise ValueError(f"it takes at least one round and two traces ({rounds} rounds, {len(traces)} traces given)")
    _, reference = _timed_check(traces, 1)  # imports and the page cache are not the figure
    out = []
    for k in range(rounds):
        before = machine_ceiling(jobs)
        times: dict[int, float] = {}
        for n in ((1, jobs) if k % 2 == 0 else (jobs, 1)):
            times[n], results = _timed_check(traces, n)
            if results != reference:
                raise RuntimeError(f"check with {n} jobs gave other verdicts than one by one")
        ceiling = (before + machine_ceiling(jobs)) / 2
        speedup = times[1] / times[jobs]
        out.append({"one_s": round(times[1], 3), f"jobs_{jobs}_s": round(times[jobs], 3), "speedup": round(speedup, 3),
                    "ceiling": round(ceiling, 3), "over_ceiling": round(speedup / ceiling, 3),
                    "load_average": round(os.getloadavg()[0], 2)})
    identical = sum(r.identical for r in reference)
    return {"jobs": jobs, "traces": len(traces), "identical": identical, "rounds": out,
            "speedup": statistics.median(r["speedup"] for r in out),
            "over_ceiling": statistics.median(r["over_ceiling"] for r in out),
            "bytes": sum(p.stat().st_size for p in traces), "cpus": os.cpu_count()}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.check_jobs", description=__doc__.splitlines()[0])
    ap.add_argument("--traces", default=None, help="a folder of traces (default: record --count sim runs)")
    ap.add_argument("--count", type=int, default=8)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--json", dest="json_path", default=None)
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="alpha-trace-check-jobs-") as tmp:
        if args.traces:
            traces = sorted(Path(args.traces).rglob("*.mcap"))
        else:
            from benchmarks.sweep_scaling import record_traces

            traces = record_traces(tmp, count=args.count)
        try:
            r = measure_check_jobs(traces, rounds=args.rounds)
        except (ValueError, RuntimeError) as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 1
    for k, row in enumerate(r["rounds"], 1):
        print(f"round {k}: one by one {row['one_s']:.3f} s, {r['jobs']} at once {row['jobs_2_s']:.3f} s: "
              f"{row['speedup']:.2f}x; machine ceiling {row['ceiling']:.2f}x ({row['over_ceiling']:.2f} of it); "
              f"load {row['load_average']}")
    print(f"check -j {r['jobs']} over -j 1: {r['speedup']:.2f}x, {r['over_ceiling']:.2f} of the machine's ceiling "
          f"(medians of {len(r['rounds'])} rounds; {r['traces']} traces, {r['identical']} identical, "
          f"{r['bytes'] / 1e6:.0f} MB)")
    if args.json_path:
        Path(args.json_path).write_text(json.dumps(r, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
