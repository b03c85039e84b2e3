"""The search-must-matter sweep: greedy vs full search over the sim suite, scripted model.

    python -m benchmarks.quality [--seeds 3] [--workers 2] [--markdown]

Counts (task, seed) pairs: greedy (iterations 1, K=1) should solve 15-50%; full (iterations 20,
K=5) at least twice as many and at least 70% of the feasible pairs.
"""

from __future__ import annotations

import argparse
import json
import time
from concurrent.futures import ProcessPoolExecutor

CONFIGS = {"greedy": {"iterations": 1, "expansion": 1}, "full": {"iterations": 20, "expansion": 5}}


def _one(job: tuple[str, str, int]) -> dict:
    from alpha_trace.config import SearchConfig
    from alpha_trace.llm.scripted import ScriptedModel
    from alpha_trace.runner import run_search
    from alpha_trace.sink import NullSink
    from alpha_trace.tasks import resolve_task

    task_id, name, seed = job
    spec = resolve_task(task_id)
    t0 = time.perf_counter()
    r = run_search(spec, SearchConfig(seed=seed, **CONFIGS[name]), ScriptedModel(), NullSink())
    return {"task": task_id, "feasible": spec.feasible, "config": name, "seed": seed, "outcome": r.outcome,
            "stop_reason": r.stop_reason, "nodes": r.nodes, "calls": r.llm_calls, "wall_s": round(time.perf_counter() - t0, 1)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--tasks", default="sim/")
    ap.add_argument("--markdown", action="store_true", help="print the README table")
    ap.add_argument("--json", dest="json_path", default=None)
    args = ap.parse_args()
    from alpha_trace.tasks import list_tasks

    jobs = [(t.id, name, s) for t in list_tasks(args.tasks) for name in CONFIGS for s in range(args.seeds)]
    with ProcessPoolExecutor(args.workers) as pool:
        rows = []
        for row in pool.map(_one, jobs):
            rows.append(row)
            print(json.dumps(row), flush=True)
    summary = {}
    for name in CONFIGS:
        mine = [r for r in rows if r["config"] == name]
        feas = [r for r in mine if r["feasible"]]
        summary[name] = {"solved": sum(r["outcome"] == "success" for r in mine), "pairs": len(mine),
                         "feasible_solved": sum(r["outcome"] == "success" for r in feas), "feasible_pairs": len(feas)}
    print(json.dumps(summary))
    if args.json_path:
        with open(args.json_path, "w") as fh:
            json.dump({"rows": rows, "summary": summary}, fh, indent=1)
    if args.markdown:
        seeds = range(args.seeds)
        print("| task | " + " | ".join(f"{n} s{s}" for n in CONFIGS for s in seeds) + " |")
        print("|---|" + "---|" * (len(CONFIGS) * args.seeds))
        for t in sorted({r["task"] for r in rows}):
            cells = []
            for n in CONFIGS:
                for s in seeds:
                    r = next(r for r in rows if r["task"] == t and r["config"] == n and r["seed"] == s)
                    cells.append(f"{'✓' if r['outcome'] == 'success' else '✗'} {r['stop_reason']}")
            print(f"| {t} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
