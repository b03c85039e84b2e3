"""Regression checks: every trace under some paths must replay identically under the current code."""

from __future__ import annotations

import gc
import os
import warnings
from collections.abc import Callable, Iterable
from contextlib import nullcontext
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from alpha_trace.errors import AlphaTraceError, ConfigError, UsageError
from alpha_trace.sink import EventSink
from replay.diff import Divergence

__all__ = ["CheckResult", "check_trace", "check_traces", "trace_files"]


@dataclass(frozen=True, slots=True, kw_only=True)
class CheckResult:
    """One trace's verdict: identical, or the first divergence (or the error that stopped it)."""

    path: str
    identical: bool
    first_divergence: Divergence | None = None
    error: str | None = None
    events: int = 0
    calls: int = 0

    def describe(self) -> str:
        if self.identical:
            return f"ok        {self.path} ({self.events} events, {self.calls} calls from cache)"
        if self.first_divergence is not None:
            text = f"DIVERGED  {self.path}: {self.first_divergence.describe()}"
            return text + (f"; {self.error}" if self.error else "")
        return f"FAILED    {self.path}: {self.error}"

    def to_dict(self) -> dict[str, Any]:
        return {"path": self.path, "identical": self.identical, "error": self.error, "events": self.events,
                "first_divergence": self.first_divergence.to_dict() if self.first_divergence else None}


def trace_files(paths: Iterable[str | os.PathLike[str]]) -> list[Path]:
    """Files as given; folders expanded to every ``*.mcap`` under them (recursive, sorted)."""
    out: list[Path] = []
    for p in map(Path, paths):
        if p.is_dir():
            out.extend(sorted(p.rglob("*.mcap")))
        else:
            out.append(p)
    return out


def check_trace(path: str | os.PathLike[str], *, workers: int = 1, sink: EventSink | None = None) -> CheckResult:
    """Replay one trace (recorded environment, ``--on-miss error``) and compare it event for event;
    ``sink`` also receives the replay's events (a progress display)."""
    from recorder import TraceWarning
    from replay.replayer import replay_trace

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", TraceWarning)  # a damaged golden trace fails instead of warning
            result = replay_trace(path, verify=True, workers=workers, sink=sink)
    except AlphaTraceError as exc:
        return CheckResult(path=str(path), identical=False, error=str(exc))
    except Warning as warning:
        return CheckResult(path=str(path), identical=False, error=str(warning))
    return CheckResult(path=str(path), identical=bool(result.identical), first_divergence=result.first_divergence,
                       error=result.miss, events=len(result.events), calls=result.coverage.cached)


def check_traces(paths: Iterable[str | os.PathLike[str]], *, workers: int = 1, jobs: int = 1,
                 progress: Callable[[int, int, Path], EventSink | None] | None = None,
                 finished: Callable[[int, int, CheckResult], None] | None = None) -> list[CheckResult]:
    """``check_trace`` for every trace under ``paths``, in their order; a UsageError when there are none.

    Args:
        workers: each replay's parallel workers (``check_trace``).
        jobs: traces checked at once, each in a process of its own (``replay.sweep``'s local pool, the
            largest files first); 1 checks them one after another in this process. The verdicts never
            depend on it. The workers pause the cyclic collector when the caller has paused it.
        progress: with ``jobs`` 1, called before each trace with its number (from 1), the number of
            traces and its path; the sink it returns receives that trace's replay events.
        finished: called as each trace's check ends (in the order they end) with how many have ended,
            the number of traces and its result.
    """
    files = trace_files(paths)
    if not files:
        raise UsageError("no traces to check (pass .mcap files or folders holding them)")
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ConfigError("--jobs", jobs, "an integer >= 1")
    results: list[CheckResult | None] = [None] * len(files)
    if jobs == 1 or len(files) == 1:
        for i, f in enumerate(files):
            results[i] = check_trace(f, workers=workers, sink=progress(i + 1, len(files), f) if progress else None)
            if finished is not None:
                finished(i + 1, len(files), results[i])
        return results  # type: ignore[return-value]
    from replay.sweep.executors import LocalExecutor

    paused = not gc.isenabled()
    todo = [_CheckJob(str(f), workers, paused) for f in files]
    for ended, (index, result) in enumerate(LocalExecutor(min(jobs, len(files))).run(todo, _check_job), 1):
        results[index] = result
        if finished is not None:
            finished(ended, len(files), result)
    return results  # type: ignore[return-value]


@dataclass(frozen=True, slots=True)
class _CheckJob:
    """One trace for a pool worker: its path, the replay's workers, whether to pause the collector."""

    path: str
    workers: int
    paused: bool

    def cost_hint(self) -> float:
        """The file's size: the pool starts the largest first, so no worker idles through a long tail."""
        try:
            return float(os.path.getsize(self.path))
        except OSError:
            return 0.0


def _check_job(job: _CheckJob) -> CheckResult:
    from alpha_trace.gcpause import collector_paused

    with collector_paused() if job.paused else nullcontext():
        return check_trace(job.path, workers=job.workers)
