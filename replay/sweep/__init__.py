"""Sweeps: many traces x an override grid (or tasks x seeds x a grid, run fresh), on a local process pool or Ray,
resumable, as one pandas DataFrame with summaries shaped like the paper's tables."""

from replay.sweep.commands import SweepOptions, describe_sweep, sweep, sweep_dict
from replay.sweep.executors import EXECUTORS, Executor, LocalExecutor, RayExecutor, make_executor
from replay.sweep.grid import RECORDED, Cell, GridError, cell_of, grid_cells, named_cell, parse_grid, parse_seeds
from replay.sweep.jobs import LIVE, REPLAY, SweepJob, TreeFacts, agent_digest, run_job
from replay.sweep.progress import ProgressBar, format_seconds
from replay.sweep.results import COLUMNS, WALL_COLUMNS, ResultStore, SweepBusyError, plain, results_frame
from replay.sweep.sources import TraceSourceError, expand_traces, filesystem, is_url, local_trace
from replay.sweep.summaries import (ALL, CELL_COLUMNS, base_cell, cell_table, delta_table, domain_table,
                                    format_summary, summary_dict)
from replay.sweep.sweeper import SweepInterrupted, SweepResult, live_jobs, replay_jobs, run_sweep, task_ids

# What a user imports. Every name above can be imported from ``replay.sweep`` (the command line, the
# benchmarks and the tests use the others), but only these are the public surface.
__all__ = [
    # running a sweep
    "SweepOptions", "sweep", "run_sweep", "replay_jobs", "live_jobs", "SweepResult", "SweepInterrupted",
    # grids and executors
    "grid_cells", "cell_of", "Cell", "Executor", "LocalExecutor", "RayExecutor",
    # results and summaries
    "COLUMNS", "results_frame", "ResultStore", "cell_table", "domain_table", "delta_table",
    # errors
    "GridError", "TraceSourceError", "SweepBusyError",
]
