"""The search-quality report: the sim suite over the paper's ablation grid, and full against greedy on MiniWoB++.

    PYTHONPATH=. .venv/bin/python -m benchmarks.quality [--seeds 3] [--workers 2] [--executor local|ray]
                        [--miniwob [--no-sim]] [--report-only] [--out runs/quality] [--docs docs]

Every run is a job of a ``--live`` sweep (the scripted model on the sim suite; full and greedy on the MiniWoB++
tasks in headless Chromium), written to ``runs/quality/*.parquet`` as it finishes. Interrupt it (Ctrl-C) whenever
you like and run the same command again, in this session or a later one, and it goes on where it stopped. After
every call (and on an interrupt) it rewrites ``docs/quality.md`` and the plots in ``docs/quality/`` from the runs
finished so far; ``--report-only`` only rewrites them. The targets are counted over (task, seed) pairs.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

from benchmarks.quality_code import CODE_VARIANTS, code_agent_lines

__all__ = ["Grid", "PAPER", "TINY", "MINIWOB_MIN_TASKS", "MINIWOB_TASKS", "run_report", "targets", "write_report", "main"]

MINIWOB_MIN_TASKS = 8
# eight MiniWoB++ tasks of different kinds (buttons, links, checkboxes, radios, tabs, dialogs, typing)
MINIWOB_TASKS = ("miniwob/click-button", "miniwob/click-link", "miniwob/click-checkboxes", "miniwob/click-option",
                 "miniwob/click-tab", "miniwob/click-dialog-2", "miniwob/enter-text", "miniwob/enter-password")


@dataclass(frozen=True, slots=True, kw_only=True)
class Grid:
    """The report's cells: the full config, named variants of it, and one axis per swept key (each
    value with every other key at full's)."""

    full: dict[str, Any]
    variants: dict[str, dict[str, Any]]
    axes: dict[str, tuple[Any, ...]] = field(default_factory=dict)

    def reference(self) -> dict[str, Any]:
        """Full's whole config but the seed: a curve's rows match it on every key but the one it varies
        (so a variant that sets a key full leaves at its default, such as dive, is no point of a curve)."""
        from alpha_trace.config import SearchConfig

        config = SearchConfig(**self.full).to_dict()
        config.pop("seed")
        return config

    def cells(self) -> tuple[Any, ...]:
        """Every distinct cell, full first; a cell equal to full (K=5, iterations=20, chunk=1) is full."""
        from replay.sweep import cell_of, grid_cells

        named = [cell_of(self.full, name="full")]
        named += [cell_of({**self.full, **changes}, name=name) for name, changes in self.variants.items()]
        label = {"expansion": "K", "iterations": "iterations", "chunk": "chunk"}
        named += [cell_of({**self.full, key: value}, name=f"{label.get(key, key)}={value}")
                  for key, values in self.axes.items() for value in values]
        return grid_cells(cells=named)


# greedy is K=1 at full's budget: one iteration is one expansion, so it is a single chain of up to 20 steps
# (the K axis's K=1 is the same cell and is dropped)
# "dive" is the first versions' iteration (expand on down the best new child), for comparison only
PAPER = Grid(full={"iterations": 20, "expansion": 5, "chunk": 1, "backup": "max", "judge": "comparative"},
             variants={"greedy": {"expansion": 1}, "mean backup": {"backup": "mean"},
                       "independent judge": {"judge": "independent"}, "dive": {"dive": True}, **CODE_VARIANTS},
             axes={"expansion": (1, 3, 5, 8), "iterations": (5, 10, 20, 40), "chunk": (1, 3, 5)})
TINY = Grid(full={"iterations": 4, "expansion": 2, "chunk": 1, "backup": "max", "judge": "comparative", "max_depth": 4},
            variants={"greedy": {"expansion": 1}, "mean backup": {"backup": "mean"},
                      "independent judge": {"judge": "independent"}},
            axes={"expansion": (1, 2, 3), "iterations": (2, 4, 6), "chunk": (1, 2)})
MINIWOB_CELLS = ("full", "greedy")


def _sweep(jobs: list[Any], output: Path, *, executor: str, workers: int, address: str | None, progress: bool,
           run: bool) -> pd.DataFrame:
    """Run (or, with ``run=False``, only read) a resumable sweep; the rows finished so far, in job order."""
    from replay.sweep import ResultStore, make_executor, results_frame, run_sweep

    if run:
        return run_sweep(jobs, output, executor=make_executor(executor, workers, address=address),
                         progress=progress).frame
    rows = ResultStore(output).load()
    mine = []
    for job in jobs:
        if job.id in rows:
            mine.append({**rows[job.id], "cell": job.cell.name})
    return results_frame(mine)


def _rate(frame: pd.DataFrame, cell: str) -> tuple[int, int, float]:
    rows = frame[frame["cell"] == cell]
    n, s = len(rows), int(rows["success"].sum())
    return s, n, (100.0 * s / n if n else math.nan)


def targets(frame: pd.DataFrame, expected: int) -> list[dict[str, Any]]:
    """The issue's three targets on the sim rows; each holds only once both of its cells are complete."""
    out = []
    for name, a, b, check in (("full >= 2 x greedy", "full", "greedy", lambda x, y: x > 0 and x >= 2 * y),
                              ("max backup > mean backup", "full", "mean backup", lambda x, y: x > y),
                              ("comparative judge > independent judge", "full", "independent judge",
                               lambda x, y: x > y)):
        sa, na, ra = _rate(frame, a)
        sb, nb, rb = _rate(frame, b)
        complete = na == expected and nb == expected
        out.append({"target": name, "a": a, "b": b, "a_solved": sa, "a_runs": na, "a_rate": ra, "b_solved": sb,
                    "b_runs": nb, "b_rate": rb, "holds": check(ra, rb) if complete else None})
    return out


def run_report(*, seeds: int = 3, workers: int = 2, executor: str = "local", address: str | None = None,
               out: Path = Path("runs/quality"), docs: Path = Path("docs"), grid: Grid = PAPER, tasks: str = "sim/",
               miniwob: bool = False, miniwob_tasks: Sequence[str] = MINIWOB_TASKS, report_only: bool = False,
               sim_runs: bool = True, progress: bool = True) -> dict[str, Any]:
    """Run (resume) the sweeps, then write the report from every finished run; returns what it wrote."""
    from alpha_trace.tasks import list_tasks
    from replay.sweep import SweepInterrupted, live_jobs

    cells = grid.cells()
    # cell-major (full, greedy, mean backup, independent judge, then the axes): an unfinished report has
    # whole cells, the targets' cells first
    order = {c.name: i for i, c in enumerate(cells)}
    sim_jobs = sorted(live_jobs([tasks], tuple(range(seeds)), cells), key=lambda j: order[j.cell.name])
    known = {t.id for t in list_tasks("miniwob/")}
    mini_ids = [t for t in miniwob_tasks if t in known]
    mini_cells = [c for c in cells if c.name in MINIWOB_CELLS]
    mini_jobs = live_jobs(mini_ids, tuple(range(seeds)), mini_cells) if mini_ids else []
    options = {"executor": executor, "workers": workers, "address": address, "progress": progress}
    interrupted: SweepInterrupted | None = None
    sim = mini = None
    try:
        sim = _sweep(sim_jobs, out / "sim.parquet", run=sim_runs and not report_only, **options)
        if mini_jobs:  # earlier calls' MiniWoB++ rows are reported even when this call does not run them
            mini = _sweep(mini_jobs, out / "miniwob.parquet", run=miniwob and not report_only, **options)
    except SweepInterrupted as exc:
        interrupted = exc
    if sim is None:
        sim = _sweep(sim_jobs, out / "sim.parquet", run=False, **options)
    if mini_jobs and mini is None:
        mini = _sweep(mini_jobs, out / "miniwob.parquet", run=False, **options)
    written = write_report(sim, grid, docs, expected_sim=len(sim_jobs), seeds=seeds,
                           miniwob=mini, expected_miniwob=len(mini_jobs), miniwob_asked=miniwob,
                           miniwob_tasks=mini_ids)
    if interrupted is not None:
        raise interrupted
    return written


# ---------------------------------------------------------------------------------------------- writing


def _md(frame: pd.DataFrame, formats: Mapping[str, str] | None = None) -> str:
    """A DataFrame as a GitHub markdown table (NaN as —)."""
    formats = formats or {}
    lines = ["| " + " | ".join(str(c) for c in frame.columns) + " |", "|" + "---|" * len(frame.columns)]
    for record in frame.to_dict("records"):
        cells = []
        for column, value in record.items():
            if value is None or (isinstance(value, float) and math.isnan(value)) or value is pd.NA:
                cells.append("—")
            elif column in formats:
                cells.append(format(value, formats[column]))
            else:
                cells.append(str(value))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _seeds(seeds: int) -> str:
    return "0" if seeds == 1 else f"0-{seeds - 1}"


def _pct(solved: int, runs: int, rate: float) -> str:
    return f"{rate:.1f}% ({solved}/{runs})" if runs else "no runs yet"


def _verdict(holds: bool | None) -> str:
    return {True: "✓ holds", False: "✗ misses", None: "pending (cells incomplete)"}[holds]


def _pairs_table(frame: pd.DataFrame, cells: Sequence[str], seeds: int) -> pd.DataFrame:
    """One row per task: ✓/✗ and the stop reason of each (cell, seed)."""
    rows = []
    for task, group in frame.groupby("task", sort=True):
        row: dict[str, Any] = {"task": task}
        for cell in cells:
            for seed in range(seeds):
                hit = group[(group["cell"] == cell) & (group["seed"] == seed)]
                row[f"{cell} s{seed}"] = ("✓ " if bool(hit["success"].iloc[0]) else "✗ ") + str(
                    hit["stop_reason"].iloc[0]) if len(hit) else "…"
        rows.append(row)
    return pd.DataFrame(rows)


def write_report(sim: pd.DataFrame, grid: Grid, docs: Path, *, expected_sim: int, seeds: int,
                 miniwob: pd.DataFrame | None = None, expected_miniwob: int = 0, miniwob_asked: bool = False,
                 miniwob_tasks: Sequence[str] = ()) -> dict[str, Any]:
    """docs/quality.md and docs/quality/*.png from the finished rows."""
    from replay.sweep import cell_table, domain_table
    from replay.sweep.plots import HYPERPARAMETER_PLOTS, curve, depth_curve, plot_hyperparameters

    plots_dir = docs / "quality"
    lines = ["# Search quality", "",
             "Made (and resumed: interrupt it and run it again) by this command, from the repository root:", "",
             f"    PYTHONPATH=. .venv/bin/python -m benchmarks.quality --seeds {seeds} --miniwob", "",
             f"The scripted model on the sim suite (seeds {_seeds(seeds)}), every cell a fresh `--live` run; the "
             "numbers are counted over (task, seed) pairs. See `benchmarks/quality.py` for the grid.", "",
             f"**Status:** {len(sim)} of {expected_sim} sim runs finished"
             + (" (complete)." if len(sim) == expected_sim else
                "; run the command above to make them." if not len(sim) else "; run the command again to go on."),
             ""]
    lines += _versions_warning(sim, "sim")
    lines += ABOUT
    result: dict[str, Any] = {"sim_runs": len(sim), "sim_expected": expected_sim, "plots": {}}
    checks = targets(sim, expected_sim // max(len(grid.cells()), 1))
    result["targets"] = checks
    lines += ["## Targets", "", "Pairs: (task, seed) pairs solved by the first cell only / by the second only.", "",
              "| target | measured | pairs | verdict |", "|---|---|---|---|"]
    for t in checks:
        only_a, only_b = _paired(sim, t["a"], t["b"])
        lines.append(f"| {t['target']} | {t['a']} {_pct(t['a_solved'], t['a_runs'], t['a_rate'])}; "
                     f"{t['b']} {_pct(t['b_solved'], t['b_runs'], t['b_rate'])} | {only_a} / {only_b} | "
                     f"{_verdict(t['holds'])} |")
    lines.append("")
    lines += _findings(docs)
    if len(sim):
        feasible = sim[(sim["cell"] == "full") & sim["feasible"].fillna(True).astype(bool)]
        lines += [f"Full search solves {int(feasible['success'].sum())} of {len(feasible)} feasible pairs."]
        lines += _infeasible(sim)
        cells = cell_table(sim, base="full")
        cells.insert(1, "config", [_describe(c, grid) for c in cells["cell"]])
        lines += ["", *code_agent_lines(sim), "## Success per cell", "", "Success rate in %, delta in points against full; means per run.", "",
                  _md(cells[["cell", "config", "runs", "successes", "success_rate", "delta", "nodes", "calls", "depth",
                             "wall_s"]], {"success_rate": ".1f", "delta": "+.1f", "nodes": ".1f", "calls": ".0f",
                                          "depth": ".1f", "wall_s": ".1f"}),
                  "", "## Success per domain (%)", "", _md(domain_table(sim), {c: ".1f" for c in domain_table(sim)
                                                                                if c != "cell"})]
        lines += ["", "## Hyperparameters", "",
                  "Each curve varies one key with every other key at full's "
                  f"({', '.join(f'{k}={v}' for k, v in grid.full.items())}), like the paper's figure "
                  "(depth: mean length of the final trajectory of the successful runs, and of all runs).", ""]
        try:
            paths = plot_hyperparameters(sim, grid.reference(), plots_dir, title="sim suite, scripted model")
        except ImportError as exc:  # MissingDependencyError: matplotlib
            lines.append(f"(plots not drawn: {exc})")
            paths = {}
        for stem, path in paths.items():
            key, metric, _, _ = HYPERPARAMETER_PLOTS[stem]
            data = (depth_curve if metric == "depth" else curve)(sim, key, grid.reference())
            lines += [f"![{stem}](quality/{path.name})", "", _md(data, {"success_rate": ".1f",
                                                                        "depth_successful": ".2f",
                                                                        "depth_all": ".2f"}), ""]
            result["plots"][stem] = str(path)
        lines += ["## Full and greedy per task", "", "✓ success, ✗ failure, then the stop reason.", "",
                  _md(_pairs_table(sim, ("greedy", "full"), seeds)), ""]
    lines += _miniwob_section(miniwob, expected_miniwob, miniwob_asked, miniwob_tasks, seeds)
    docs.mkdir(parents=True, exist_ok=True)
    (docs / "quality.md").write_text("\n".join(lines).rstrip() + "\n", encoding="utf-8")
    result["report"] = str(docs / "quality.md")
    return result


ABOUT = [
    "## What these numbers are", "",
    "- **The scripted model stands in for an LLM.** It is a deterministic reader of the prompts "
    "(`alpha_trace/llm/scripted/`), so these numbers test the search machinery (selection, backup, the "
    "judges, de-duplication, the final-path rule) under one fixed kind of model noise. They say nothing "
    "about how well Agent Alpha does with a real model.",
    "- **The search is the paper's iteration**: one selection, one expansion, one backup, so "
    "`iterations=20` is 20 expansions. greedy is K=1 at the same budget (one chain of up to 20 steps).",
    "- **The scripted model was changed after results were seen**, and the sim tasks were written by the "
    "same people. Version 2 replaced version 1 because the sim suite's bar failed under v1 (greedy 0/42, "
    "full 3/42); version 3 (these runs) removed the lexicon entries that echoed the sim tasks' wording and "
    "gave both judges one noise model, before these runs, and nothing was changed after them. What is still "
    "v2's (the planning priors and rates, the readings of the instruction, a confirmed dialog scoring 0.9 "
    "before noise) and the whole history: docs/decisions.md, \"The scripted model's history\".",
    "- The MiniWoB++ tasks (below) are the check nobody here wrote: their pages, tasks and rewards are "
    "MiniWoB++'s own.", ""]


def _paired(frame: pd.DataFrame, a: str, b: str) -> tuple[int, int]:
    """(task, seed) pairs solved by cell a and not by b, and the other way round (pairs both cells ran)."""
    won = {cell: {(r.task, r.seed): bool(r.success) for r in frame[frame["cell"] == cell].itertuples()}
           for cell in (a, b)}
    shared = set(won[a]) & set(won[b])
    return (sum(won[a][p] and not won[b][p] for p in shared), sum(won[b][p] and not won[a][p] for p in shared))


FINDINGS = "quality/findings.md"


def _findings(docs: Path) -> list[str]:
    """The hand-written reading of the targets (docs/quality/findings.md), kept when the tables are rewritten."""
    path = docs / FINDINGS
    if not path.exists():
        return []
    return ["## Why each target holds or misses", "",
            f"(Written by hand from the runs of this report, in `docs/{FINDINGS}`: read it again when they change.)",
            "", path.read_text(encoding="utf-8").strip(), ""]


def _infeasible(frame: pd.DataFrame) -> list[str]:
    """Full search on the infeasible tasks: success means the final action is fail(); at what depth."""
    rows = frame[(frame["cell"] == "full") & ~frame["feasible"].fillna(True).astype(bool)]
    if not len(rows):
        return [""]
    won = rows[rows["success"]]
    depths = ", ".join(str(int(d)) for d in sorted(won["depth"])) or "none"
    limit = int(rows["infeasible_depth"].iloc[0]) if "infeasible_depth" in rows else None
    return ["", f"On the infeasible tasks full search ends with `fail()` in {len(won)} of {len(rows)} pairs "
            f"(final-path depths: {depths}; the infeasible alert starts at depth {limit}).", ""]


def _describe(cell: str, grid: Grid) -> str:
    for c in grid.cells():
        if c.name == cell:
            changed = {k: v for k, v in c.settings.items() if k not in grid.full or str(grid.full[k]) != v}
            return ", ".join(f"{k}={v}" for k, v in changed.items()) or ", ".join(
                f"{k}={v}" for k, v in grid.full.items())
    return ""


def _versions_warning(frame: pd.DataFrame | None, name: str) -> list[str]:
    """A warning when a part of the report mixes rows made by more than one version of the agent's code."""
    agents = sorted(str(a) for a in frame["agent"].dropna().unique()) if frame is not None and len(frame) else []
    if len(agents) <= 1:
        return []
    return [f"**Warning:** these runs were made by {len(agents)} versions of the agent's code "
            f"({', '.join(agents)}); move `runs/quality/{name}.parquet` aside to make them all again.", ""]


def _miniwob_section(frame: pd.DataFrame | None, expected: int, asked: bool, tasks: Sequence[str],
                     seeds: int) -> list[str]:
    lines = ["## MiniWoB++ in headless Chromium: full against greedy", ""]
    if not tasks:
        return lines + ["Not run: none of the MiniWoB++ tasks asked for is registered here (`alpha-trace tasks "
                        "miniwob/`; the MiniWoB++ adapter needs headless Chromium)."]
    done = 0 if frame is None else len(frame)
    if not done and not asked:
        return lines + ["Not run yet (the report runs it with `--miniwob`)."]
    if len(tasks) < MINIWOB_MIN_TASKS:
        lines += [f"Only {len(tasks)} of the MiniWoB++ tasks asked for are registered (the report wants at least "
                  f"{MINIWOB_MIN_TASKS}).", ""]
    lines += [f"Tasks: {', '.join(f'`{t}`' for t in tasks)}; seeds {_seeds(seeds)}; the pages, their tasks and "
              f"their rewards are MiniWoB++'s own. {done} of {expected} runs finished.", ""]
    lines += _versions_warning(frame, "miniwob")
    if done:
        assert frame is not None
        rows = []
        for cell in MINIWOB_CELLS:
            s, n, r = _rate(frame, cell)
            rows.append({"cell": cell, "runs": n, "successes": s, "success_rate": r})
        only_full, only_greedy = _paired(frame, "full", "greedy")
        holds = rows[0]["success_rate"] > rows[1]["success_rate"] if done == expected else None
        lines += [_md(pd.DataFrame(rows), {"success_rate": ".1f"}), "",
                  f"Target full > greedy: {_verdict(holds)} ({only_full} pairs solved by full only, "
                  f"{only_greedy} by greedy only).", "", _md(_pairs_table(frame, MINIWOB_CELLS, seeds))]
    return lines


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.quality", description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=3, help="seeds 0..N-1 (default 3)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--executor", default="local", help="local or ray")
    ap.add_argument("--ray-address", default=None)
    ap.add_argument("--tasks", default="sim/", help="the sim tasks (an id prefix)")
    ap.add_argument("--miniwob", action="store_true", help="also full against greedy on MiniWoB++ tasks")
    ap.add_argument("--miniwob-tasks", nargs="+", default=list(MINIWOB_TASKS), help="the MiniWoB++ task ids")
    ap.add_argument("--report-only", action="store_true", help="rewrite the report from the finished runs only")
    ap.add_argument("--no-sim", action="store_true", help="run only the MiniWoB++ part (with --miniwob)")
    ap.add_argument("--out", type=Path, default=Path("runs/quality"), help="where the sweeps' Parquet files live")
    ap.add_argument("--docs", type=Path, default=Path("docs"), help="where quality.md and quality/*.png go")
    ap.add_argument("--tiny", action="store_true", help="a tiny grid of the same shape (tests; numbers mean nothing)")
    ap.add_argument("--no-progress", action="store_true")
    args = ap.parse_args(argv)
    from alpha_trace.errors import AlphaTraceError

    try:
        written = run_report(seeds=args.seeds, workers=args.workers, executor=args.executor, address=args.ray_address,
                             out=args.out, docs=args.docs, grid=TINY if args.tiny else PAPER, tasks=args.tasks,
                             miniwob=args.miniwob, miniwob_tasks=args.miniwob_tasks, report_only=args.report_only,
                             sim_runs=not args.no_sim, progress=not args.no_progress)
    except AlphaTraceError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return exc.exit_code
    print(f"{written['sim_runs']} of {written['sim_expected']} sim runs; report: {written['report']}")
    for t in written["targets"]:
        print(f"  {t['target']}: {t['a']} {_pct(t['a_solved'], t['a_runs'], t['a_rate'])}, "
              f"{t['b']} {_pct(t['b_solved'], t['b_runs'], t['b_rate'])}: {_verdict(t['holds'])}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
