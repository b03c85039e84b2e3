"""Golden recordings of the built-in search: what it hands its sink, event by event, on a few tiny runs.

Each scenario runs the search with the scripted model and keeps the stream its sink received:
every event (decoded, without the wall-clock fields, the run id and the versions), every image
handed over (by digest) and every flush, in order. ``test_search_golden.py`` runs them again and
compares. Re-write the golden file only when a change is meant to change what the search records::

    .venv/bin/python -m tests.alpha_trace.search_golden        # rewrites tests/alpha_trace/golden/search.json.gz
"""

from __future__ import annotations

import gzip
import json
import threading
from collections.abc import Callable
from pathlib import Path
from typing import Any

from alpha_trace.config import RunOptions, SearchConfig
from alpha_trace.events import Event, to_dict
from alpha_trace.llm.scripted import ScriptedModel
from alpha_trace.llm.types import LLMRequest, LLMResponse
from alpha_trace.runner import run_search
from alpha_trace.search.agent import AgentAlpha
from tests.alpha_trace.test_call_failures import Flaky
from tests.alpha_trace.toy_env import TOY_TASK, ToyEnvironment

GOLDEN = Path(__file__).parent / "golden" / "search.json.gz"
_DROPPED = {"RunStarted": ("run_id", "versions"), "LLMCalled": ("latency_s",), "ActionExecuted": ("duration_s",)}
_DROPPED_TOTALS = ("wall_s", "llm_latency_s")


class StreamSink:
    """Keeps what a sink is handed, in order: events (decoded, clock fields dropped), image digests, flushes."""

    def __init__(self) -> None:
        self.stream: list[Any] = []
        self._lock = threading.Lock()

    def emit(self, event: Event) -> None:
        data = to_dict(event)
        for name in _DROPPED.get(data["kind"], ()):
            data.pop(name)
        if data["kind"] == "RunFinished":
            data["totals"] = {k: v for k, v in data["totals"].items() if k not in _DROPPED_TOTALS}
        with self._lock:
            self.stream.append(data)

    def put_image(self, digest: str, data: bytes, media_type: str = "image/png") -> None:
        with self._lock:
            self.stream.append(["image", digest, len(data), media_type])

    def flush(self) -> None:
        with self._lock:
            self.stream.append(["flush"])

    def close(self) -> None:
        pass


class FailsOn(Flaky):
    """The scripted model, except that the calls named by (purpose, node, sample) fail (or are refused, with
    ``finish="rejected"``), those named by (purpose, node, sample, attempt) in ``garbled`` get an answer
    that is no answer, and at call number ``interrupt_at`` (one worker only) Ctrl-C is pressed."""

    def __init__(self, failing: set[tuple[str, str, int]] = frozenset(), *, finish: str = "error",
                 garbled: set[tuple[str, str, int, int]] = frozenset(), interrupt_at: int | None = None) -> None:
        super().__init__(10**9, finish=finish, interrupt_at=interrupt_at)
        self.failing, self.garbled = failing, garbled

    def complete(self, request: LLMRequest) -> LLMResponse:
        if (request.purpose, request.node, request.sample) in self.failing:
            return LLMResponse(text="", error="connection error: refused (gave up after 4 attempts)",
                               finish_reason=self.finish)
        if (request.purpose, request.node, request.sample, request.attempt) in self.garbled:
            return LLMResponse(text="I would rather not say.")
        return super().complete(request)


def _sim(task: str, workers: int, **config: Any) -> Callable[[StreamSink], None]:
    def run(sink: StreamSink) -> None:
        run_search(task, SearchConfig(**config), ScriptedModel(), sink, options=RunOptions(workers=workers))
    return run


def _toy(client: Callable[[], Any], workers: int = 1, max_failures: int = 10, env: Callable[[], Any] = ToyEnvironment,
         **config: Any) -> Callable[[StreamSink], None]:
    def run(sink: StreamSink) -> None:
        AgentAlpha(task=TOY_TASK, config=SearchConfig(**{"iterations": 6, "expansion": 2, "max_depth": 6, **config}),
                   client=client(), env_factory=env, sink=sink,
                   options=RunOptions(workers=workers, max_call_failures=max_failures)).run()
    return run


class _ResetFails(ToyEnvironment):
    def reset(self, task, seed):  # type: ignore[override]
        raise OSError("the display went away")


SCENARIOS: dict[str, Callable[[StreamSink], None]] = {
    "workers3-chunk5-comparative-max": _sim("sim/os/never-blank-screen", 3, iterations=3, expansion=3, chunk=5,
                                            judge="comparative", backup="max", max_depth=3),
    "workers3-independent-mean": _sim("sim/files/rename-report", 3, iterations=4, expansion=3, judge="independent",
                                      backup="mean", max_depth=6),
    "chunk3-independent-workers2": _sim("sim/calc/summary-cell-text", 2, iterations=2, expansion=2, chunk=3,
                                        judge="independent", backup="mean", max_depth=3),
    "dive": _sim("sim/writer/landscape-page", 3, iterations=2, expansion=3, dive=True, dive_floor=-0.3, max_depth=8),
    "budget-workers1": _sim("sim/chrome/bing-default-search", 1, iterations=8, expansion=3, seed=1, max_depth=10),
    "abandoned-plan-workers2": _toy(lambda: FailsOn({("plan", "1.1", 1)}), workers=2, chunk=2),
    "abandoned-plan-independent": _toy(lambda: FailsOn({("plan", "1.1", 0)}), judge="independent"),
    "abandoned-narrate": _toy(lambda: FailsOn({("narrate", "1.1", 0)})),
    "abandoned-judge-retried-alerts": _toy(lambda: FailsOn({("judge", "1.1.1", 0)},
                                                           garbled={("judge", "1.1", 0, 0), ("judge", "1", 0, 0)}),
                                           deep_alert_depth=1, infeasible_depth=2),
    "judge-gives-up-independent": _toy(lambda: FailsOn(garbled={("judge", "1", 1, 0), ("judge", "1", 1, 1)}),
                                       judge="independent", workers=2),
    "endpoint-down": _toy(lambda: FailsOn({("plan", "1.1", 0), ("plan", "1.1", 1)}), max_failures=2),
    "rejected": _toy(lambda: FailsOn({("ground", "1.1", 1)}, finish="rejected")),
    "interrupted": _toy(lambda: FailsOn(interrupt_at=7)),
    "reset-fails": _toy(lambda: ScriptedModel(), env=_ResetFails),
}


def record(name: str) -> list[Any]:
    sink = StreamSink()
    SCENARIOS[name](sink)
    return sink.stream


def load() -> dict[str, list[Any]]:
    with gzip.open(GOLDEN, "rt", encoding="utf-8") as f:
        return json.load(f)


def write() -> None:
    streams = {name: record(name) for name in SCENARIOS}
    GOLDEN.parent.mkdir(exist_ok=True)
    with gzip.GzipFile(GOLDEN, "wb", mtime=0) as f:
        f.write(json.dumps(streams, sort_keys=True, separators=(",", ":")).encode("utf-8"))
    for name, stream in streams.items():
        events = [e for e in stream if isinstance(e, dict)]
        kinds = {k: sum(e["kind"] == k for e in events) for k in dict.fromkeys(e["kind"] for e in events)}
        print(f"{name}: {events[-1]['outcome']}/{events[-1]['stop_reason']}, {len(events)} events {kinds}, "
              f"{sum(1 for e in stream if isinstance(e, list) and e[0] == 'image')} images, {stream.count(['flush'])} flushes")


if __name__ == "__main__":
    write()
