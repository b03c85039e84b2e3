"""The scripted search on the non-flight MiniWoB++ tasks (iterations 5, K=3): how many it solves.

    PYTHONPATH=. .venv/bin/python -m benchmarks.miniwob_search 0[,1,...]

A check of the scripted model on tasks nobody here wrote (it needs the `miniwob` extra and Debian's
chromium and chromium-driver). Prints one JSON row per (task, seed), then the count.
"""

from __future__ import annotations

import json
import sys
import time


def main(argv: list[str]) -> None:
    from alpha_trace.config import SearchConfig
    from alpha_trace.errors import AlphaTraceError
    from alpha_trace.llm.scripted import ScriptedModel
    from alpha_trace.runner import run_search
    from alpha_trace.sink import NullSink
    from alpha_trace.tasks import list_tasks

    seeds = [int(s) for s in (argv[0] if argv else "0").split(",")]
    solved = total = 0
    for task in list_tasks("miniwob/"):
        if "flight" in task.id:
            continue
        for seed in seeds:
            t0 = time.perf_counter()
            try:
                result = run_search(task.id, SearchConfig(seed=seed, iterations=5, expansion=3), ScriptedModel(),
                                    NullSink())
                outcome = result.outcome if result.outcome != "error" else f"error: {result.error}"
            except AlphaTraceError as exc:
                outcome = f"error: {exc}"
            total += 1
            solved += outcome == "success"
            print(json.dumps({"task": task.id, "seed": seed, "outcome": outcome,
                              "wall_s": round(time.perf_counter() - t0, 1)}), flush=True)
    print(f"{solved} of {total} solved")


if __name__ == "__main__":
    main(sys.argv[1:])
