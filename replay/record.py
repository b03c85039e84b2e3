"""Re-recording a trace live: the same task, config and seed, a live (or scripted) model, a fresh file."""

from __future__ import annotations

import os
from pathlib import Path

from alpha_trace.config import RunOptions, SearchConfig
from alpha_trace.llm.types import LLMClient
from alpha_trace.search.agent import SearchResult
from replay.errors import NotReplayableError

__all__ = ["rerecord"]


def rerecord(trace: str | os.PathLike[str], *, llm: LLMClient | str = "scripted", output: str | os.PathLike[str] | None = None,
             workers: int = 1) -> SearchResult:
    """Run the search a trace recorded again, live, and write it to ``output`` (default: over ``trace``).

    The task comes from the task registry by the recorded id (its live environment is needed); the
    config and seed are the recorded ones. The new file replaces the old one only once it is whole.
    """
    from alpha_trace.llm.factory import client_from_spec
    from alpha_trace.runner import run_search
    from alpha_trace.tasks import resolve_task
    from recorder import McapRecorder, TraceReader

    reader = TraceReader(trace)
    started = reader.run_started
    if started is None:
        raise NotReplayableError(reader.path, "it has no RunStarted event to take the task, config and seed from")
    task = resolve_task(str(started.task.get("id")))
    config = SearchConfig.from_dict(started.config)
    client = client_from_spec(llm) if isinstance(llm, str) else llm
    target = Path(output if output is not None else trace)
    partial = target.with_name(target.name + ".partial")  # not *.mcap: a folder check never picks it up
    try:
        with McapRecorder(partial) as recorder:
            result = run_search(task, config, client, recorder, options=RunOptions(workers=workers, output=str(target)))
    except BaseException:
        partial.unlink(missing_ok=True)
        raise
    os.replace(partial, target)
    return result
