"""``Recording``: the agent-level calls (llm, observe, act, score, finish) on top of the run's events."""

from __future__ import annotations

import math
import time
import uuid
from collections.abc import Callable, Mapping
from typing import Any

from alpha_trace.actions import normalise
from alpha_trace.env import Observation, TaskSpec, sha256_hex
from alpha_trace.errors import ConfigError, failure_texts
from alpha_trace.events import Candidate
from alpha_trace.llm.chat import ChatClient, SampleCounter, llm_client
from alpha_trace.llm.types import LLMRequest, LLMResponse
from alpha_trace.recording._run import OUTCOMES, RECORDED_WITH, RunLog
from alpha_trace.recording._writes import RecordingFinishedError
from alpha_trace.sink import EventSink

__all__ = ["Recording"]


def _size(png: bytes) -> tuple[int, int]:
    """Width and height from a PNG's header (0, 0 for anything else)."""
    if png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) >= 24:
        return int.from_bytes(png[16:20], "big"), int.from_bytes(png[20:24], "big")
    return 0, 0


class Recording(RunLog):
    """Records one run of any agent loop to ``sink`` (``alpha_trace.recording`` says what each call writes).

    Args:
        sink: where the events go (``recorder.McapRecorder`` for a trace file).
        task: the task (a TaskSpec, a dict with ``id``, or an id).
        config: the agent's settings, as JSON values; recorded as they are.
        seed: the run's seed, if the agent has one.
        run_id: the run's id (a fresh one by default).
        options: how the run executed (workers, endpoints...), as JSON values; recorded with
            ``recorded_with: "record"``, which tells replay the trace is an agent's own.
        versions: software versions to record beside alpha_trace's.
        on_secret: told every API key a wrapped client carries (the file recorder redacts them).
        clock: seconds, for the run's wall time.
    """

    def __init__(self, sink: EventSink, *, task: TaskSpec | Mapping[str, Any] | str,
                 config: Mapping[str, Any] | None = None, seed: int = 0, run_id: str | None = None,
                 options: Mapping[str, Any] | None = None, versions: Mapping[str, str] | None = None,
                 on_secret: Callable[[str], None] | None = None, clock: Callable[[], float] = time.perf_counter) -> None:
        self._setup()
        self._start(sink, task=task, config=config, options={**dict(options or {}), "recorded_with": RECORDED_WITH},
                    seed=seed, run_id=run_id or uuid.uuid4().hex, versions=versions, on_secret=on_secret, clock=clock)

    @classmethod
    def builtin_search(cls, sink: EventSink, *, run_id: str, task: Mapping[str, Any], config: Mapping[str, Any],
                       options: Mapping[str, Any], seed: int, versions: Mapping[str, str],
                       clock: Callable[[], float] = time.perf_counter,
                       code_surface: Mapping[str, Any] | None = None) -> "Recording":
        """The built-in search's recording: its RunStarted holds the search's own options as given (no
        ``recorded_with``), so replay, check and resume re-run the built-in search on the trace, and the
        environment's code surface (``alpha_trace.code``; ``{}``: none)."""
        rec = cls.__new__(cls)
        rec._setup()
        rec._start(sink, task=task, config=config, options=dict(options), seed=seed, run_id=run_id, versions=versions,
                   on_secret=None, clock=clock, code_surface=code_surface)
        return rec

    def _setup(self) -> None:
        self._open = self._acted = False
        self._pending: dict[str, Any] | None = None  # the ActionExecuted of the last act, until its observation
        self._best: float | None = None
        self.samples = SampleCounter()
        self.node = "1"  # the current node

    # what the agent says --------------------------------------------------------------------
    def llm(self, client: Any, *, purpose: str = "chat") -> ChatClient:
        """``client`` (an ``openai.OpenAI``, any LLMClient, a cassette) as an openai-shaped client whose
        every call is recorded at the current node (or ``node=``), with ``purpose`` unless a call names one."""
        inner = llm_client(client)
        secret = getattr(inner, "secret", "")
        if secret and self._on_secret is not None:
            self._on_secret(secret)
        return ChatClient(inner, purpose=purpose, on_call=self._called, node=lambda: self.node, samples=self.samples)

    def observe(self, screenshot: bytes | Observation, a11y: str = "", *, node: str | None = None,
                media_type: str = "image/png") -> str:
        """Record what the agent sees at ``node`` (default: the current node); returns the node id."""
        if isinstance(screenshot, Observation):
            a11y, screenshot = a11y or screenshot.a11y_tree, screenshot.screenshot
        if not isinstance(screenshot, (bytes, bytearray, memoryview)) or not screenshot:
            raise ConfigError("screenshot", type(screenshot).__name__, "the encoded image's bytes (PNG), not empty")
        data = bytes(screenshot)
        with self._lock:
            self._check("observe()")
            target = self._known(node if node is not None else self.node)
            width, height = _size(data)
            seen = Observation(screenshot=data, a11y_tree=a11y, instruction="", width=width, height=height)
            digest = self.observed(target, self._nodes[target].prefix, seen, digest=sha256_hex(data),
                                   media_type=media_type)
            self._nodes[target].screenshot = digest
            if self._pending is not None and self._pending["node"] == target:
                self._flush_action(after=digest)
            return target

    def act(self, action: str, *, parent: str | None = None, plan: str = "", reward: float = 0.0, done: bool = False,
            info: Mapping[str, Any] | None = None) -> str:
        """Record an action taken from ``parent`` (default: the current node); returns the new child's id,
        which becomes the current node. Give the same parent again for a sibling (a tree)."""
        with self._lock:
            self._check("act()")
            source = self._known(parent if parent is not None else self.node)
            self._step()
            self._flush_action()
            up = self._nodes[source]
            slot = len(up.children)
            child = f"{source}.{slot + 1}"
            self.expanded(source, (Candidate(slot=slot, action=str(action), key=normalise(str(action)), plan=str(plan),
                                             duplicate_of=None, child=child),))
            self._pending = {"node": child, "step": 0, "action": str(action), "obs_before": up.screenshot,
                             "reward": float(reward), "done": bool(done), "info": dict(info or {})}
            self.node, self._acted = child, True
            return child

    def score(self, node: str, value: float, reason: str = "", *, judge: str = "agent") -> None:
        """Record the agent's own judgement of ``node`` (a finite number; the built-in judges use [-1, 1])."""
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise ConfigError("value", value, "a finite number")
        with self._lock:
            self._check("score()")
            target = self._known(node)
            self.evaluated(self._nodes[target].parent or "", str(judge), (target,), (float(value),), (str(reason),))
            self._best = float(value) if self._best is None else max(self._best, float(value))

    def finish(self, outcome: str, score: float | None = None, *, final: str | None = None,
               stop_reason: str | None = None, error: str | None = None, error_detail: str | None = None) -> None:
        """Close the run: ``outcome`` (success, failure, error, unknown), the evaluator's ``score`` (NaN is
        recorded as no score), and the final node (default: the current one)."""
        if outcome not in OUTCOMES:
            raise ConfigError("outcome", outcome, f"one of {', '.join(OUTCOMES)}")
        with self._lock:
            self._check("finish()")
            leaf = self._known(final if final is not None else self.node)
            self._flush_action()
            if self._open:
                self._close_step()
            self.run_finished(outcome, stop_reason=stop_reason or ("error" if outcome == "error" else "done"),
                              score=None if score is None or math.isnan(score) else float(score),
                              final_path=self.path(leaf), final_actions=self._nodes[leaf].prefix, error=error,
                              error_detail=error_detail)

    def abort(self, exc: BaseException | None) -> None:
        """Finish a run left unfinished: as an error when ``exc`` ended it (interrupted for Ctrl-C), else unknown."""
        if self.finished:
            return
        if exc is None:
            self.finish("unknown", stop_reason="unfinished")
        else:
            stop = "interrupted" if isinstance(exc, KeyboardInterrupt) else "error"
            error, detail = failure_texts(exc)
            self.finish("error", stop_reason=stop, error=error, error_detail=detail)

    def at(self, node: str) -> str:
        """Make ``node`` the current node (the next calls and actions start from it); returns it."""
        with self._lock:
            self._check("at()")
            self.node = self._known(node)
            return self.node

    # internals --------------------------------------------------------------------------------
    def _called(self, request: LLMRequest, response: LLMResponse) -> None:
        with self._lock:
            self._check("an LLM call")
            self._step()
            self.called(request, response)

    def _step(self) -> None:
        """A call or an action: it begins a step, closing the previous one if that one has acted."""
        if self._acted:
            self._flush_action()
            self._close_step()
        if not self._open:
            self.begin_iteration()
            self._open = True

    def _close_step(self) -> None:
        self.end_iteration(best_value=self._best or 0.0, best_path=self.path(self.node))
        self._open = self._acted = False

    def _flush_action(self, after: str = "") -> None:
        if self._pending is not None:
            self.executed(obs_after=after, **self._pending)
            self._pending = None

    def _check(self, what: str) -> None:
        if self.finished:
            raise RecordingFinishedError(what)
