"""replay_trace: re-run a recorded search from its cached calls and observations, optionally verified."""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

from alpha_trace.config import DEFAULT_MAX_CALL_FAILURES, RunOptions, SearchConfig, parse_overrides
from alpha_trace.env import Environment, TaskSpec
from alpha_trace.errors import ConfigError
from alpha_trace.events import Event, LLMCalled
from alpha_trace.llm.openai_client import check_base_url, public_url
from alpha_trace.llm.types import LLMClient
from alpha_trace.search.agent import SearchResult
from alpha_trace.sink import EventSink, ListSink, NullSink, TeeSink
from replay.cache import CallCache, RecordedCall
from replay.client import ReplayClient
from replay.coverage import Coverage, CoverageReport
from replay.diff import Divergence, first_divergence
from replay.environment import CheckedEnvironment, RecordedEnvironment
from replay.errors import MissingOptionError, NotReplayableError, ReplayOptionError
from replay.modes import EnvMode, OnMiss
from replay.observations import ObservationStore

__all__ = ["ReplayResult", "replay_trace", "default_output", "recorded_task"]

PathLike = str | os.PathLike[str]


@dataclass(frozen=True, slots=True, kw_only=True)
class ReplayResult:
    """What a replay did: its outcome, coverage and (with ``verify``) whether it matched the recording."""

    source: str
    trace: str | None  # the new trace, when one was written
    outcome: str
    stop_reason: str
    score: float | None
    recorded_outcome: str | None
    coverage: CoverageReport
    identical: bool | None  # None when not verified
    first_divergence: Divergence | None
    miss: str | None  # the cache or environment miss that ended a verifying replay
    overrides: dict[str, Any]
    on_miss: str
    env: str
    notes: tuple[str, ...] = ()
    result: SearchResult = field(repr=False)
    events: tuple[Event, ...] = field(default=(), repr=False)

    def to_dict(self) -> dict[str, Any]:
        r = self.result
        return {"source": self.source, "trace": self.trace, "identical": self.identical,
                "first_divergence": self.first_divergence.to_dict() if self.first_divergence else None,
                "miss": self.miss, "coverage": self.coverage.to_dict(), "outcome": self.outcome,
                "stop_reason": self.stop_reason, "score": self.score, "recorded_outcome": self.recorded_outcome,
                "overrides": self.overrides, "on_miss": self.on_miss, "env": self.env, "notes": list(self.notes),
                "iterations": r.iterations,
                "nodes": r.nodes, "llm_calls": r.llm_calls, "abandoned": r.abandoned, "error": r.error,
                "wall_s": round(r.wall_s, 3)}

    def describe(self) -> list[str]:
        """The lines ``alpha-trace replay`` prints."""
        r = self.result
        changes = " ".join(f"{k}={v}" for k, v in self.overrides.items()) or "recorded config"
        lines = [f"replayed {self.source} ({changes}, on-miss {self.on_miss}, env {self.env}): {self.outcome} "
                 f"({self.stop_reason}) after {r.iterations} iterations, {r.nodes} nodes, {r.llm_calls} LLM calls; "
                 f"recorded outcome {self.recorded_outcome or 'none (the recording never finished)'}",
                 self.coverage.describe(),
                 *(f"note: {n}" for n in self.notes)]
        if self.identical is True:
            lines.append(f"verified: identical to the recording, {len(self.events)} events")
        elif self.identical is False:
            where = self.first_divergence.describe() if self.first_divergence else "(no event differs)"
            lines.append(f"DIVERGED: first divergence at {where}")
            if self.miss:
                lines.append(f"stopped by: {self.miss}")
        if self.trace:
            lines.append(f"trace: {self.trace}")
        return lines


def default_output(trace: PathLike) -> Path:
    """``X.mcap`` -> ``X.replay.mcap``, beside the input."""
    path = Path(trace)
    return path.with_name(f"{path.stem}.replay.mcap" if path.suffix == ".mcap" else f"{path.name}.replay.mcap")


def recorded_task(task: Mapping[str, Any]) -> TaskSpec:
    """The TaskSpec a trace's RunStarted describes (no task registry needed)."""
    names = {f.name for f in fields(TaskSpec)}
    return TaskSpec(**{k: v for k, v in task.items() if k in names})


def replay_trace(trace: PathLike, *, overrides: Mapping[str, Any] | None = None, on_miss: OnMiss | str = OnMiss.ERROR,
                 llm: LLMClient | str | None = None, env: EnvMode | str = EnvMode.RECORDED, workers: int = 1,
                 verify: bool = False, output: PathLike | None = None, cassettes: Sequence[PathLike] = (),
                 sink: EventSink | None = None, base_url: str | None = None,
                 fallback_env: bool = False) -> ReplayResult:
    """Re-run the search a trace recorded, with its config and seed plus ``overrides``.

    Args:
        trace: the recorded .mcap trace.
        overrides: config keys to change (``--set``), as text or typed values.
        on_miss: what answers a call no recording answers (``OnMiss``).
        llm: the live model for ``on_miss="live"`` (a client or a ``--llm`` spec).
        base_url: the OpenAI-compatible server of an ``openai:MODEL`` spec (``--base-url``).
        env: ``recorded`` (observations from the trace) or ``live`` (the task's environment, checked).
        workers: parallel workers; never changes the result.
        verify: compare the new events with the recorded ones (no overrides allowed).
        output: write the new trace there (itself replayable); None writes no file.
        cassettes: more traces whose calls the cache may answer from (after the trace's own).
        sink: another sink to receive the new events.
        fallback_env: with ``env="recorded"`` and ``on_miss="live"``, an action prefix the trace never
            observed runs in the task's live environment instead of being a miss (``resume``).

    Raises:
        CacheMiss / EnvironmentMiss: in ``error`` mode, when the run stopped on a miss (not with ``verify``,
            which reports the miss as a divergence instead).
        ReplayOptionError, MissingOptionError, ConfigError: options that cannot work (exit 2).
    """
    mode, env_mode = OnMiss.parse(on_miss), EnvMode.parse(env)
    overrides = {k: str(v).lower() if isinstance(v, bool) else str(v) for k, v in (overrides or {}).items()}
    _check_options(mode, llm, verify, overrides, trace, output, base_url)
    live = _client(llm, base_url)

    from recorder import TraceReader

    reader = TraceReader(trace)
    recorded = reader.events()
    config, task = _recorded_run(reader, overrides)
    cache = _cache(reader, recorded, cassettes)
    model = next((e.model for e in recorded if isinstance(e, LLMCalled)), None)
    notes = []
    if live is not None and model is not None and live.model != model:
        notes.append(f"the live model {live.model!r} is not the recorded {model!r}: the model is part of every key, "
                     f"so no call is served from this trace's cache")
    coverage = Coverage()
    client = ReplayClient(cache, on_miss=mode, live=live, model=model, coverage=coverage)
    # Only a live model or a live environment reads a recorded screenshot's bytes (the cache keys name
    # images by hash): otherwise observations carry handles, read only by a sink that needs the bytes.
    lazy = env_mode is EnvMode.RECORDED and mode is not OnMiss.LIVE
    store = ObservationStore(recorded, reader.screenshot, trace=reader.path, handles=reader.stored if lazy else None)
    if env_mode is EnvMode.RECORDED and () not in store:
        raise NotReplayableError(reader.path, "it records no observation of the reset state (replay with --env live)")
    factory = _environments(env_mode, mode, task, store, coverage, fallback_env and mode is OnMiss.LIVE)

    from alpha_trace.runner import run_search

    options = RunOptions(workers=workers, output=str(output) if output is not None else None,
                         max_call_failures=_recorded_max_failures(reader.run_started.options),
                         llm=llm if isinstance(llm, str) else None,
                         base_url=public_url(base_url) if base_url is not None else None,
                         extras={"replay_of": reader.path, "on_miss": mode.value, "env": env_mode.value,
                                 "overrides": dict(overrides)})
    memory = ListSink()
    sinks: list[EventSink] = [memory] + ([_with_bytes(sink)] if sink is not None else [])
    recorder = None
    if output is not None:
        from recorder import McapRecorder

        recorder = McapRecorder(output)
        sinks.append(recorder)
    try:
        result = run_search(task, config, client, TeeSink(*sinks), options=options, env_factory=factory)
    finally:
        if recorder is not None:
            recorder.close()
    miss = _stopping_miss(result, coverage)
    if miss is not None and not verify:
        raise miss
    events = tuple(memory.events)
    divergence = first_divergence(recorded, events) if verify else None
    finished = reader.run_finished
    return ReplayResult(source=reader.path, trace=str(output) if output is not None else None, outcome=result.outcome,
                        stop_reason=result.stop_reason, score=result.score,
                        recorded_outcome=finished.outcome if finished else None,
                        coverage=coverage.report(unused=len(cache.unplayed())),
                        identical=(divergence is None) if verify else None, first_divergence=divergence,
                        miss=str(miss) if miss is not None else None, overrides=dict(overrides), on_miss=mode.value,
                        env=env_mode.value, notes=tuple(notes), result=result, events=events)


def _check_options(mode: OnMiss, llm: object, verify: bool, overrides: dict[str, str], trace: PathLike,
                   output: PathLike | None, base_url: str | None = None) -> None:
    """Usage errors (exit 2) before any file is read."""
    if base_url is not None:
        check_base_url(base_url)
        if not (isinstance(llm, str) and llm.startswith("openai:")):
            raise ReplayOptionError("--base-url", "without --llm openai:MODEL: it is the server of that live model")
    if verify and overrides:
        raise ReplayOptionError("--verify", "with --set overrides: a verification replays the recorded config")
    parse_overrides(overrides)  # an unknown key or a bad value names the valid ones
    if mode is OnMiss.LIVE and llm is None:
        raise MissingOptionError("--on-miss live", "a live model to answer the misses (--llm SPEC)",
                                 "--llm scripted or --llm openai:MODEL")
    if llm is not None and mode is not OnMiss.LIVE:
        raise ReplayOptionError("--llm", f"with --on-miss {mode}: the live model answers misses only with --on-miss live")
    if output is not None and Path(output).resolve() == Path(trace).resolve():
        raise ReplayOptionError("-o/--output", "naming the trace being replayed (its screenshots are read as it runs)")


def _recorded_run(reader: Any, overrides: dict[str, str]) -> tuple[SearchConfig, TaskSpec]:
    """The config (with the overrides) and the task the trace's RunStarted recorded."""
    started = reader.run_started
    if started is None:
        raise NotReplayableError(reader.path, "it has no RunStarted event (run `alpha-trace recover` on a damaged file)")
    from alpha_trace.recording import own_agent_run

    if own_agent_run(started):  # recorder.record: the user's own loop, which only the user's code re-runs
        raise NotReplayableError(reader.path, "it records your own agent loop (recorder.record), not the built-in "
                                              "search: re-run your agent with replay.cassette(...) as its client")
    if "imported" in started.config:  # `alpha-trace import`: another agent's run, not a search
        raise NotReplayableError(reader.path, f"it was imported from {started.config['imported']} results and "
                                              f"records no search to re-run")
    try:
        recorded = SearchConfig.from_dict(started.config)
    except ConfigError as exc:
        raise NotReplayableError(reader.path, f"its recorded config does not fit this version ({exc})") from None
    return recorded.with_overrides(overrides), recorded_task(started.task)


def _cache(reader: Any, recorded: Sequence[Event], cassettes: Sequence[PathLike]) -> CallCache:
    """The trace's own calls first, then each further cassette's, in the order given."""
    from recorder import TraceReader

    calls = [RecordedCall.of(e, reader.path) for e in recorded if isinstance(e, LLMCalled)]
    for extra in cassettes:
        more = TraceReader(extra)
        calls += [RecordedCall.of(e, more.path) for e in more.iter_events([LLMCalled])]
    return CallCache(calls)


def _client(llm: LLMClient | str | None, base_url: str | None) -> LLMClient | None:
    if isinstance(llm, str):
        from alpha_trace.llm.factory import client_from_spec

        return client_from_spec(llm, base_url=base_url)
    return llm


def _recorded_max_failures(options: Mapping[str, Any]) -> int:
    """The recorded run's ``max_call_failures``, so a replay ends where the recording did."""
    value = options.get("max_call_failures")
    return value if isinstance(value, int) and not isinstance(value, bool) and value >= 1 else DEFAULT_MAX_CALL_FAILURES


def _environments(env_mode: EnvMode, on_miss: OnMiss, task: TaskSpec, store: ObservationStore, coverage: Coverage,
                  fallback: bool = False):
    from alpha_trace.tasks import environment_factory

    if env_mode is EnvMode.RECORDED:
        unseen = environment_factory(task) if fallback else None
        return lambda: RecordedEnvironment(store, on_miss=on_miss, coverage=coverage, fallback=unseen)
    live_factory = environment_factory(task)

    def checked() -> Environment:
        return CheckedEnvironment(live_factory(), store, coverage=coverage)

    return checked


class _BytesSink:
    """A caller's sink, given image bytes where the replay has a recorded screenshot's handle."""

    def __init__(self, sink: EventSink) -> None:
        self.sink = sink
        self.emit, self.flush, self.close = sink.emit, sink.flush, sink.close

    def put_image(self, digest: str, data: Any, media_type: str = "image/png") -> None:
        self.sink.put_image(digest, data if isinstance(data, (bytes, bytearray, memoryview)) else bytes(data),
                            media_type)


def _with_bytes(sink: EventSink) -> EventSink:
    """``sink`` as it is when it drops images (a NullSink: the progress display), else one given bytes."""
    return sink if isinstance(sink, NullSink) else _BytesSink(sink)


def _stopping_miss(result: SearchResult, coverage: Coverage) -> Exception | None:
    """The miss that ended the run: the one whose text the run's error carries (the search re-raises a
    parallel phase's first failure in slot order), else the first that happened."""
    if result.outcome != "error" or not coverage.errors:
        return None
    for error in coverage.errors:
        if result.error == f"{type(error).__name__}: {error}":
            return error
    return coverage.errors[0]
