"""Median wall time of SimEnvironment.reset + one step, the cost of one node of a tree search."""

from __future__ import annotations

# Run: ``.venv/bin/python benchmarks/sim_step.py [--repeats 50]``. The headline figure is "cold":
# each repetition builds a fresh environment (so no frame or PNG of it is cached) with a new seed
# (so the window position differs); only the process-wide text-tile cache is warm, as it is in any
# long-running search. The "warm" figure reuses one environment on one seed, as restore() does
# when the search revisits a node. The stepped action opens the browser's app menu, a real
# screen change, found by name in the accessibility tree before the clock starts.

import argparse
import os
import platform
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from alpha_trace.a11y import parse_tree  # noqa: E402
from alpha_trace.envs.sim import SimEnvironment, get_sim_task, sim_tasks  # noqa: E402

__all__ = ["measure_sim_step_ms", "main"]

TASK = "sim/chrome/bing-default-search"
TARGET = "Customize and control Google Chrome"


def _action_for(task_id: str, seed: int, resolution: tuple[int, int]) -> str:
    obs = SimEnvironment(resolution).reset(get_sim_task(task_id), seed)
    nodes = parse_tree(obs.a11y_tree)
    pick = next((n for n in nodes if n.name == TARGET), None)
    if pick is None:  # other tasks: press the first enabled push-button inside the window
        pick = next(n for n in nodes if n.role == "push-button" and "enabled" in n.states and n.y > 40)
    x, y = pick.center
    return f"click({x}, {y})"


def measure_sim_step_ms(repeats: int = 50, *, task_id: str = TASK, resolution: tuple[int, int] = (1280, 800),
                        warm: bool = False) -> float:
    """Median milliseconds of ``reset(task, seed)`` followed by one ``step``."""
    task = get_sim_task(task_id)
    seeds = [0] * repeats if warm else list(range(repeats))
    actions = {seed: _action_for(task_id, seed, resolution) for seed in set(seeds)}
    shared = SimEnvironment(resolution)
    times = []
    for seed in seeds:
        env = shared if warm else SimEnvironment(resolution)
        start = time.perf_counter()
        env.reset(task, seed)
        env.step(actions[seed])
        times.append((time.perf_counter() - start) * 1000.0)
    return statistics.median(times)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=50)
    args = parser.parse_args(argv)
    measure_sim_step_ms(5)  # first-use costs (font loading, text tiles) are not the figure
    cpu = platform.processor() or platform.machine()
    print(f"machine: {cpu}, {os.cpu_count()} CPUs, Python {platform.python_version()}, {platform.system()}")
    cold = measure_sim_step_ms(args.repeats)
    print(f"sim_step_ms (cold, 1280x800, {TASK}, median of {args.repeats}): {cold:.2f}")
    warm = measure_sim_step_ms(args.repeats, warm=True)
    print(f"sim_step_ms (warm, same env and seed): {warm:.2f}")
    big = measure_sim_step_ms(args.repeats, resolution=(1920, 1080))
    print(f"sim_step_ms (cold, 1920x1080): {big:.2f}")
    per_task = {tid: measure_sim_step_ms(max(5, args.repeats // 5), task_id=tid) for tid in sim_tasks()}
    for tid, ms in per_task.items():
        print(f"  {tid:42s} {ms:6.2f} ms (cold)")
    print(f"median over tasks (cold): {statistics.median(per_task.values()):.2f} ms")


if __name__ == "__main__":
    main()
