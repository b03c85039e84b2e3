"""Making one LLM call inside the search: derived seed, request, LLMCalled event, skip and failure signals.

Exception tree (how a call can end other than with an answer)::

    CallSkipped (Exception)          no answer (replay's skip mode): abandon the expansion
    └── CallFailed                   the call failed after its retries: abandon the expansion, count it
    RunInterrupted (Exception)       the run was interrupted (Ctrl-C): no call starts any more
    LLMError (alpha_trace.errors)
    ├── EndpointDown                 ``max_failures`` failed calls in a row: the run ends (error)
    └── ModelRejected                the server refused the key, the model or the route: the run ends
"""

from __future__ import annotations

import threading
from typing import Any, Mapping, Protocol

from alpha_trace.errors import LLMError
from alpha_trace.llm.keys import derive_seed
from alpha_trace.llm.types import LLMClient, LLMRequest, LLMResponse

__all__ = ["CallSkipped", "CallFailed", "EndpointDown", "ModelRejected", "RunInterrupted", "Caller", "SAMPLING",
           "Output", "REJECTED"]

# The finish reason of a failed call whose server refused the key, the model or the route.
REJECTED = "rejected"

# Sampling parameters per purpose. Proposals are sampled; judgements are as stable as the model allows.
SAMPLING: dict[str, dict[str, Any]] = {
    "plan": {"temperature": 1.0, "max_tokens": 800},
    "ground": {"temperature": 0.0, "max_tokens": 200},
    "narrate": {"temperature": 0.0, "max_tokens": 600},
    "judge": {"temperature": 0.0, "max_tokens": 300},
    "reflect": {"temperature": 0.0, "max_tokens": 500},
    "code": {"temperature": 0.0, "max_tokens": 800},
}


class Output(Protocol):
    """Where a call is recorded: the run's ``Recording`` or one ``Slot`` of a parallel step."""

    def called(self, request: LLMRequest, response: LLMResponse) -> dict[str, Any]: ...


class CallSkipped(Exception):
    """A call was answered with ``skipped`` (replay's skip mode): abandon the expansion."""

    def __init__(self, purpose: str, key: str) -> None:
        self.purpose, self.key = purpose, key
        super().__init__(f"{purpose} call {key[:12]} skipped")

    @property
    def reason(self) -> str:
        """Why the expansion was abandoned, as its NodeExpanded says."""
        return f"{self.purpose} call skipped (key {self.key[:16]})"


class CallFailed(CallSkipped):
    """A call failed after its retries (a transport failure, not an answer): abandon the expansion."""

    def __init__(self, purpose: str, key: str, error: str) -> None:
        super().__init__(purpose, key)
        self.error = error

    @property
    def reason(self) -> str:
        return f"{self.purpose} call failed (key {self.key[:16]}): {self.error}"


class RunInterrupted(Exception):
    """A call was about to start after the run was interrupted (a parallel slot still going)."""


class EndpointDown(LLMError):
    """``failures`` calls in a row failed: the model endpoint is taken for dead and the run ends.

    ``stopped``: fewer failed than the limit, but the search stopped right after them (its budget
    spent on abandoned expansions, or nothing left to expand): the stop reason it would have given.
    """

    def __init__(self, failures: int, last_error: str, *, stopped: str | None = None) -> None:
        self.failures, self.last_error, self.stopped = failures, last_error, stopped
        calls = "1 failed call" if failures == 1 else f"{failures} failed calls in a row"
        what = f"the search stopped ({stopped}) right after {calls}" if stopped else calls
        super().__init__(f"{what}; the last: {last_error}")


class ModelRejected(LLMError):
    """The server refused the key, the model or the route; every further call would be refused too."""

    def __init__(self, error: str) -> None:
        self.error = error
        super().__init__(f"the server refused the call: {error}")


class Caller:
    """Builds requests with content-derived seeds and records every answer, and every failure
    (``Output.called``: the event, its images and the run's totals).

    A failed call (an answer with ``error``) is recorded, then raised as ``CallFailed``; once
    ``max_failures`` calls in a row have failed, or one was refused (``REJECTED``), ``check`` (the
    search asks after every iteration, and once it has stopped) and every later call raise
    ``EndpointDown`` or ``ModelRejected`` instead of asking. Calls are
    counted in the order they finish, so with parallel workers a few calls already under way may
    fail after the limit is reached; with one worker the limit is exact.
    """

    def __init__(self, client: LLMClient, run_seed: int, *, max_failures: int | None = None) -> None:
        self.client = client
        self.run_seed = run_seed
        self.max_failures = max_failures  # None: failed calls never end the run
        self.failures_in_row = 0
        self._last_error = ""
        self._rejected: str | None = None
        self._interrupted = False
        self._lock = threading.Lock()

    def interrupt(self) -> None:
        """The run was interrupted: every call that has not started yet raises ``RunInterrupted``."""
        self._interrupted = True

    def check(self, stop_reason: str | None = None) -> None:
        """Raise ``ModelRejected`` or ``EndpointDown`` if the calls so far say the run cannot go on.

        ``stop_reason`` is the search's, once it has stopped: a search that stopped right after
        failed calls (its last expansions abandoned) stopped because of them.
        """
        with self._lock:
            rejected, failures, last = self._rejected, self.failures_in_row, self._last_error
        if rejected is not None:
            raise ModelRejected(rejected)
        if self.max_failures is not None and failures >= self.max_failures:
            raise EndpointDown(failures, last)
        if failures and stop_reason is not None:
            raise EndpointDown(failures, last, stopped=stop_reason)

    def call(
        self,
        out: Output,
        *,
        purpose: str,
        node: str,
        sample: int,
        chunk_step: int,
        messages: tuple[dict[str, Any], ...],
        images: Mapping[str, bytes],
        attempt: int = 0,
    ) -> LLMResponse:
        if self._interrupted:
            raise RunInterrupted(f"{purpose} call for node {node} not made: the run was interrupted")
        self.check()
        seed = derive_seed(self.run_seed, node, purpose, sample, chunk_step, attempt)
        request = LLMRequest(
            model=self.client.model, messages=messages, params={**SAMPLING[purpose], "seed": seed},
            purpose=purpose, sample=sample, node=node, chunk_step=chunk_step, attempt=attempt, images=images,
        )
        response = self.client.complete(request)
        # the key is kept on the request: hashed once, by whichever asked first (or known to a replay)
        key = out.called(request, response)["key"]  # derived images are stored as recipes only
        with self._lock:
            failed = response.error is not None
            self.failures_in_row = self.failures_in_row + 1 if failed else 0
            if failed:
                self._last_error = str(response.error)
                if response.finish_reason == REJECTED and self._rejected is None:
                    self._rejected = str(response.error)
        if response.source == "skipped":
            raise CallSkipped(purpose, key)
        if failed:  # a refusal too: the expansion is abandoned like any failure, then ``check`` ends the run
            raise CallFailed(purpose, key, str(response.error))
        return response
