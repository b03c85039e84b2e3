"""resume: continue a run that ended in error, was interrupted (Ctrl-C), was killed and then recovered, or
finished with failed calls.

A resume is a replay with ``--on-miss live``: the recorded config and seed, every recorded answer
served from the trace's cache, every recorded failure (and every call the run never got to) asked
live, and every action prefix the trace never observed run in the task's live environment. The
search goes on to its budget; the new trace is a whole trace of the whole run. The model and base
URL default to the recorded ones (the key comes from the environment, as in ``run``).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from alpha_trace.events import LLMCalled
from alpha_trace.sink import EventSink
from replay.errors import MissingOptionError, NotReplayableError, NotResumableError
from replay.replayer import ReplayResult, replay_trace

__all__ = ["RESUMABLE_STOPS", "ResumePlan", "resume_plan", "resume_trace", "default_resumed"]

PathLike = str | os.PathLike[str]

# The stop reasons of a run that did not finish its search.
RESUMABLE_STOPS = ("error", "interrupted")


@dataclass(frozen=True, slots=True, kw_only=True)
class ResumePlan:
    """What a resume of one trace would do, read from the trace (and the overrides) before any call."""

    trace: str
    llm: str  # the --llm spec that answers the calls the trace has no answer for
    base_url: str | None
    workers: int
    state: str  # how the recorded run ended: "ended in error: ...", "was interrupted", "has no RunFinished ..."
    finished: str | None = None  # set when there is nothing to resume: "failure (budget)", say

    @property
    def resumable(self) -> bool:
        return self.finished is None


def default_resumed(trace: PathLike) -> Path:
    """``X.mcap`` -> ``X.resumed.mcap``, beside the input."""
    path = Path(trace)
    return path.with_name(f"{path.stem}.resumed.mcap" if path.suffix == ".mcap" else f"{path.name}.resumed.mcap")


def resume_plan(trace: PathLike, *, llm: str | None = None, base_url: str | None = None,
                workers: int | None = None) -> ResumePlan:
    """Read what the recorded run was and how it ended.

    Raises:
        NotResumableError: an imported trace (another agent's run records no search to continue).
        NotReplayableError: a trace without its RunStarted (run ``alpha-trace recover`` on it).
        MissingOptionError: no model is recorded and none was given.
        UsageError: a bad ``llm`` spec, ``base_url`` or ``workers`` (before any call).
    """
    from alpha_trace.config import RunOptions
    from recorder import TraceReader

    if workers is not None:
        RunOptions(workers=workers)  # a ConfigError for a count below 1

    reader = TraceReader(trace)
    started = reader.run_started
    if started is None:
        raise NotReplayableError(reader.path, "it has no RunStarted event (run `alpha-trace recover` on a damaged file)")
    from alpha_trace.recording import own_agent_run

    if own_agent_run(started):
        raise NotResumableError(reader.path, "it records your own agent loop (recorder.record): run your agent "
                                             "again with replay.cassette(..., on_miss='live') as its client")
    if "imported" in started.config:
        raise NotResumableError(reader.path, f"it was imported from {started.config['imported']} results: it records "
                                             f"another agent's run, not a search alpha-trace can continue")
    options: dict[str, Any] = dict(started.options)
    finished = reader.run_finished
    recorded_llm = options.get("llm") if isinstance(options.get("llm"), str) else _llm_of(reader)
    spec = llm or recorded_llm
    if spec is None:
        raise MissingOptionError("resume", "the model to ask (no call of this trace names one)",
                                 "--llm scripted or --llm openai:MODEL")
    url = base_url if base_url is not None else (options.get("base_url") if llm is None or llm == recorded_llm
                                                 else None)
    recorded_workers = options.get("workers")
    count = workers or (recorded_workers if isinstance(recorded_workers, int) and recorded_workers >= 1 else 1)
    common = dict(trace=reader.path, llm=spec, base_url=url if isinstance(url, str) else None, workers=count)
    _check_model(spec, common["base_url"])
    if finished is None:
        return ResumePlan(**common, state="has no RunFinished (the run was killed, or its file recovered)")
    if finished.stop_reason in RESUMABLE_STOPS or finished.outcome == "error":
        error = finished.error_detail or finished.error
        state = "was interrupted" if finished.stop_reason == "interrupted" else f"ended in error: {error}"
        return ResumePlan(**common, state=state)
    failed = sum(e.error is not None for e in reader.iter_events([LLMCalled]))
    if failed:  # the search spent its budget, but without the expansions those calls abandoned
        return ResumePlan(**common, state=f"finished {finished.outcome} ({finished.stop_reason}) with {failed} "
                                          f"failed call{'s' if failed != 1 else ''}")
    return ResumePlan(**common, state="finished", finished=f"{finished.outcome} ({finished.stop_reason})")


def resume_trace(plan: ResumePlan, *, output: PathLike | None = None, sink: EventSink | None = None) -> ReplayResult:
    """Continue the run ``plan`` describes into ``output`` (default ``default_resumed``)."""
    if not plan.resumable:
        raise ValueError(f"{plan.trace} finished normally ({plan.finished}): nothing to resume")
    return replay_trace(plan.trace, on_miss="live", llm=plan.llm, base_url=plan.base_url, env="recorded",
                        fallback_env=True, workers=plan.workers, sink=sink,
                        output=output if output is not None else default_resumed(plan.trace))


def _check_model(spec: str, base_url: str | None) -> None:
    """The model can be asked: a valid spec and URL, and a key where one is needed (nothing is sent)."""
    from alpha_trace.llm.factory import client_from_spec

    client = client_from_spec(spec, base_url=base_url)
    close = getattr(client, "close", None)
    if close is not None:
        close()


def _llm_of(reader: Any) -> str | None:
    """The --llm spec of a trace recorded before runs kept theirs: from the model its calls name."""
    from alpha_trace.llm.scripted import ScriptedModel

    model = next((e.model for e in reader.iter_events([LLMCalled])), None)
    if model is None:
        return None
    return "scripted" if model == ScriptedModel.model else f"openai:{model}"
