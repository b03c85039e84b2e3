"""Where sweep jobs run: this process, a local process pool (the default), or a Ray cluster.

Every executor yields ``(index, row)`` pairs as jobs finish, in whatever order they finish; the
sweep puts the rows back in job order, so the executor never changes the DataFrame.
"""

from __future__ import annotations

import multiprocessing
import signal
import threading
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from typing import Any, Protocol

from alpha_trace.errors import ConfigError, MissingDependencyError

__all__ = ["Executor", "LocalExecutor", "RayExecutor", "EXECUTORS", "make_executor"]

EXECUTORS = ("local", "ray")

JobFn = Callable[[Any], dict[str, Any]]


class Executor(Protocol):
    """Runs jobs and yields each one's index and row as it finishes."""

    name: str
    workers: int

    def run(self, jobs: Sequence[Any], fn: JobFn) -> Iterator[tuple[int, dict[str, Any]]]: ...


def _quiet_worker() -> None:
    """Pool workers leave Ctrl-C to the sweep, which stops them (one message, no traceback per worker)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _context() -> Any:
    """How pool workers start: forked when this process has a single thread (instant: every module is
    already imported), else from a fork server (a clean process that imports the job's modules once),
    else spawned. Forking a process that runs other threads can copy a lock some thread holds."""
    methods = multiprocessing.get_all_start_methods()
    if "fork" in methods and threading.active_count() == 1:
        return multiprocessing.get_context("fork")
    if "forkserver" in methods:
        context = multiprocessing.get_context("forkserver")
        context.set_forkserver_preload(["replay.sweep.jobs", "replay.replayer", "alpha_trace.runner"])
        return context
    return multiprocessing.get_context("spawn")


class LocalExecutor:
    """``workers`` processes on this machine (see ``_context``); 1 runs in this process."""

    name = "local"

    def __init__(self, workers: int = 1) -> None:
        if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
            raise ConfigError("--workers", workers, "an integer >= 1")
        self.workers = workers

    def run(self, jobs: Sequence[Any], fn: JobFn) -> Iterator[tuple[int, dict[str, Any]]]:
        if self.workers == 1 or len(jobs) <= 1:
            for index, job in enumerate(jobs):
                yield index, fn(job)
            return
        pool = ProcessPoolExecutor(min(self.workers, len(jobs)), mp_context=_context(),
                                   initializer=_quiet_worker)
        futures: dict[Future, int] = {}
        try:
            # Longest first (by the jobs' own estimate), so the last job to start is a short one and
            # no worker idles through a long tail; rows still carry their index.
            order = sorted(range(len(jobs)), key=lambda i: -_cost(jobs[i]))
            futures = {pool.submit(fn, jobs[index]): index for index in order}
            pending = set(futures)
            while pending:
                done, pending = wait(pending, return_when=FIRST_COMPLETED)
                for future in sorted(done, key=futures.__getitem__):
                    yield futures[future], future.result()
        except BaseException:
            _stop(pool)
            raise
        pool.shutdown(wait=True)


def _cost(job: Any) -> float:
    """A job's relative cost if it can tell (``SweepJob.cost_hint``), else 0 (submission order kept)."""
    hint = getattr(job, "cost_hint", None)
    return float(hint()) if callable(hint) else 0.0


def _stop(pool: ProcessPoolExecutor) -> None:
    """Cancel what has not started and end the running workers now (an interrupted sweep keeps no half job).

    ProcessPoolExecutor has no public terminate before Python 3.14, hence its process table."""
    processes = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        if process.is_alive():
            process.terminate()
    for process in processes:
        process.join(timeout=5)


class RayExecutor:
    """Jobs as Ray tasks (one CPU each) on the cluster ``ray.init`` reaches.

    When Ray is already initialised (a test's local Ray, a notebook) it is used as it is; otherwise
    ``ray.init(address)`` connects to ``address`` (or ``RAY_ADDRESS``, or starts a local Ray) and is
    shut down when the sweep ends. Workers import alpha-trace: install it on every node (or pass a
    ``runtime_env``). Traces given as URLs are read by the workers themselves.

    Args:
        workers: most jobs in flight at once (None: as many as the cluster has CPUs).
        address: the cluster to connect to.
    """

    name = "ray"

    def __init__(self, workers: int | None = None, address: str | None = None) -> None:
        if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
            raise ConfigError("--workers", workers, "an integer >= 1")
        self.workers = workers or 0
        self.address = address

    def run(self, jobs: Sequence[Any], fn: JobFn) -> Iterator[tuple[int, dict[str, Any]]]:
        ray = _ray()
        started_here = not ray.is_initialized()
        if started_here:
            ray.init(address=self.address, include_dashboard=False, log_to_driver=False)
        try:
            limit = self.workers or max(1, int(ray.cluster_resources().get("CPU", 1)))
            remote = ray.remote(num_cpus=1, max_retries=0)(fn)
            queue = list(enumerate(jobs))
            in_flight: dict[Any, int] = {}
            try:
                while queue or in_flight:
                    while queue and len(in_flight) < limit:
                        index, job = queue.pop(0)
                        in_flight[remote.remote(job)] = index
                    done, _ = ray.wait(list(in_flight), num_returns=1)
                    for ref in done:
                        yield in_flight.pop(ref), ray.get(ref)
            except BaseException:
                for ref in in_flight:
                    ray.cancel(ref, force=True)
                raise
        finally:
            if started_here:
                ray.shutdown()


def _ray() -> Any:
    try:
        import ray
    except ImportError:
        raise MissingDependencyError("--executor ray", "pip install 'alpha-trace[ray]'") from None
    return ray


def make_executor(name: str, workers: int | None = None, *, address: str | None = None) -> Executor:
    """``local`` (default workers: 1) or ``ray``; a ConfigError (exit 2) names the valid ones."""
    if name == "local":
        return LocalExecutor(workers or 1)
    if name == "ray":
        return RayExecutor(workers, address=address)
    raise ConfigError("--executor", name, f"valid values: {', '.join(EXECUTORS)}")
