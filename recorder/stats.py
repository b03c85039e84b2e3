"""Statistics over many traces: one row per run, and per-domain success rates shaped like the paper's table 1."""

from __future__ import annotations

import math
import os
import warnings
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from alpha_trace.errors import AlphaTraceError, UsageError
from alpha_trace.events import LLMCalled
from recorder.errors import NoReadableTracesError, TraceWarning
from recorder.reader import TraceReader

__all__ = ["trace_paths", "runs_frame", "stats_frame", "stats_dict", "Unreadable", "RUN_COLUMNS", "STATS_COLUMNS",
           "MEAN_COLUMNS"]

RUN_COLUMNS = ("path", "domain", "task", "outcome", "stop_reason", "success", "complete", "nodes", "iterations",
               "calls", "tokens", "time_s")
STATS_COLUMNS = ("domain", "tasks", "successes", "success_rate")
MEAN_COLUMNS = ("domain", "nodes", "iterations", "calls", "tokens", "time_s")
ALL = "all"


@dataclass(frozen=True, slots=True)
class Unreadable:
    """A file among the traces that cannot be read as one (not an MCAP file, not a trace, a folder
    named .mcap), with the reader's error."""

    path: str
    error: str

    def to_dict(self) -> dict[str, str]:
        return {"path": self.path, "error": self.error}


Progress = Callable[[list[Path]], Iterable[Path]]


def trace_paths(paths: Iterable[str | os.PathLike[str]]) -> list[Path]:
    """Files as given, directories expanded to the .mcap files under them (sorted)."""
    out: list[Path] = []
    for p in map(Path, paths):
        out.extend(sorted(p.rglob("*.mcap")) if p.is_dir() else [p])
    return out


def _run_row(path: Path) -> dict[str, Any]:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TraceWarning)  # a damaged run counts, marked incomplete
        reader = TraceReader(path)
    info = reader.info
    finished = reader.run_finished
    totals = dict(finished.totals) if finished else {}
    calls = [e for e in reader.events() if isinstance(e, LLMCalled)]
    tokens = totals.get("tokens")
    if not isinstance(tokens, (int, float)) and isinstance(totals.get("prompt_tokens"), int):
        tokens = totals["prompt_tokens"] + int(totals.get("completion_tokens", 0))
    if not isinstance(tokens, (int, float)):  # a truncated run: count what was recorded
        tokens = sum(int(c.usage.get("prompt_tokens", 0)) + int(c.usage.get("completion_tokens", 0)) for c in calls)
    wall = totals.get("wall_s")
    task = info.task or {}
    return {"path": str(path), "domain": str(task.get("domain") or "unknown"), "task": task.get("id"),
            "outcome": info.outcome, "stop_reason": info.stop_reason, "success": info.outcome == "success",
            "complete": info.complete and finished is not None, "nodes": info.counts["nodes"],
            "iterations": info.counts["iterations"], "calls": len(calls), "tokens": tokens,
            "time_s": float(wall) if isinstance(wall, (int, float)) else math.nan}


def runs_frame(paths: Iterable[str | os.PathLike[str]], *, unreadable: list[Unreadable] | None = None,
               progress: Progress | None = None) -> pd.DataFrame:
    """One row per trace: domain, task, outcome, and its size and cost.

    Args:
        paths: traces, or folders searched for ``*.mcap`` files.
        unreadable: without it, a file that cannot be read as a trace raises its error; with it, that
            file is added to the list and the others are read (a corpus with one stray file still counts).
        progress: given the files to read, yields them (a progress display's hook).

    Raises:
        UsageError: no files given. TraceError: a file that is no trace, unless ``unreadable`` collects
        it; then NoReadableTracesError when every file was.
    """
    files = trace_paths(paths)
    if not files:
        raise UsageError("no traces given (pass .mcap files or directories holding them)")
    rows, skipped = [], []
    for path in (progress(files) if progress is not None else files):
        try:
            rows.append(_run_row(path))
        except AlphaTraceError as exc:
            if unreadable is None:
                raise
            skipped.append(Unreadable(str(path), str(exc)))
    if unreadable is not None:
        unreadable.extend(skipped)
        if not rows:
            raise NoReadableTracesError(len(files), skipped[0].error)
    return pd.DataFrame(rows, columns=list(RUN_COLUMNS))


def _summary(domain: str, runs: pd.DataFrame) -> dict[str, Any]:
    tasks = len(runs)
    successes = int(runs["success"].sum())
    return {"domain": domain, "tasks": tasks, "successes": successes,
            "success_rate": round(100.0 * successes / tasks, 2) if tasks else math.nan,
            **{k: float(runs[k].astype("float64").mean()) for k in MEAN_COLUMNS[1:]}}


def _summaries(runs: pd.DataFrame) -> list[dict[str, Any]]:
    return [_summary(str(d), g) for d, g in runs.groupby("domain", sort=True)] + [_summary(ALL, runs)]


def stats_frame(paths: Iterable[str | os.PathLike[str]], *, unreadable: list[Unreadable] | None = None,
                progress: Progress | None = None) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Two tables, one row per domain and a last row ``all`` over every run (the paper's Avg.).

    Returns:
        (per_domain: domain, tasks (runs), successes, success_rate in percent;
         means: domain, and the mean nodes, iterations, LLM calls, tokens and wall seconds per task).

    A run counts as a success only when its RunFinished says ``success``; a truncated run counts,
    as a failure. ``unreadable`` and ``progress`` as in ``runs_frame``.
    """
    rows = _summaries(runs_frame(paths, unreadable=unreadable, progress=progress))
    return (pd.DataFrame(rows, columns=list(STATS_COLUMNS)), pd.DataFrame(rows, columns=list(MEAN_COLUMNS)))


def _plain(value: Any) -> Any:
    if isinstance(value, float) and math.isnan(value):
        return None
    return value.item() if hasattr(value, "item") else value


def stats_dict(paths: Iterable[str | os.PathLike[str]], *, unreadable: list[Unreadable] | None = None,
               progress: Progress | None = None) -> dict[str, Any]:
    """``stats_frame`` as JSON-ready data: {"runs", "incomplete", "domains": [one row per domain with
    both tables' columns, then the "all" row]}; with ``unreadable`` given, also "unreadable": [{"path",
    "error"}], the files left out."""
    runs = runs_frame(paths, unreadable=unreadable, progress=progress)
    out: dict[str, Any] = {"runs": len(runs), "incomplete": int((~runs["complete"]).sum()),
                           "domains": [{k: _plain(v) for k, v in r.items()} for r in _summaries(runs)]}
    if unreadable is not None:
        out["unreadable"] = [u.to_dict() for u in unreadable]
    return out
