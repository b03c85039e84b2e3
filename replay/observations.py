"""ObservationStore: a trace's observations by action prefix, with screenshot bytes read on demand."""

from __future__ import annotations

import hashlib
import math
import threading
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any, Callable

from alpha_trace.env import Observation
from alpha_trace.code.programs import CodeSurface
from alpha_trace.events import ActionExecuted, CodeExecuted, Event, ObservationCaptured, RunFinished, RunStarted
from replay.code_steps import RecordedCode, recorded_code

__all__ = ["RecordedObservation", "RecordedStep", "ObservationStore", "prefix_digest"]

Prefix = tuple[str, ...]


def prefix_digest(prefix: Iterable[str]) -> str:
    """sha256 of an action prefix (what a skipped environment step is keyed by)."""
    return hashlib.sha256("\x1f".join(prefix).encode("utf-8")).hexdigest()


@dataclass(frozen=True, slots=True, kw_only=True)
class RecordedObservation:
    """What the trace saw after one action prefix."""

    prefix: Prefix
    screenshot: str  # sha256 of the PNG
    size: int
    width: int
    height: int
    a11y_text: str
    a11y_digest: str


@dataclass(frozen=True, slots=True, kw_only=True)
class RecordedStep:
    """What the environment returned for the step that ended a prefix (recorded, never read by the search)."""

    reward: float
    done: bool
    info: Mapping[str, Any] = field(default_factory=dict)


class ObservationStore:
    """Observations and step results by prefix, the recorded final actions and their score.

    The first observation recorded for a prefix wins (a deterministic environment records the same
    one each time; ``conflicts`` counts prefixes for which the recording disagrees with itself).
    Screenshot bytes come from ``images`` (a TraceReader's ``screenshot``) once each, then are kept.
    With ``handles`` (a TraceReader's ``stored``), observations carry a ``recorder.StoredImage`` per
    screenshot instead, whose bytes are read only if something asks for them (``bytes()``): for a
    replay in which nothing but its recorder reads them.
    """

    def __init__(self, events: Iterable[Event], images: Callable[[str], bytes], *, trace: str = "",
                 handles: Callable[[str], Any] | None = None) -> None:
        self.trace = trace
        self._images = handles or images
        self._bytes: dict[str, Any] = {}
        self._lock = threading.Lock()
        self.observations: dict[Prefix, RecordedObservation] = {}
        self.steps: dict[Prefix, RecordedStep] = {}
        self.code: dict[Prefix, RecordedCode] = {}  # a program's result by the prefix it ended (alpha_trace/code)
        self.code_surface: CodeSurface | None = None
        self.conflicts = 0
        self.instruction = ""
        self.final_actions: Prefix | None = None
        self.score: float | None = None
        last: ObservationCaptured | None = None
        for event in events:
            if isinstance(event, ObservationCaptured):
                self._add(event)
                last = event
            elif isinstance(event, ActionExecuted) and last is not None and last.screenshot == event.obs_after:
                self.steps.setdefault(tuple(last.prefix), RecordedStep(reward=event.reward, done=event.done,
                                                                       info=dict(event.info)))
            elif isinstance(event, CodeExecuted) and last is not None and last.screenshot == event.obs_after:
                rec = recorded_code(event)
                if rec is not None:
                    self.code.setdefault(tuple(last.prefix), rec)
            elif isinstance(event, RunStarted):
                self.instruction = str(event.task.get("instruction", ""))
                self.code_surface = CodeSurface.from_dict(event.code_surface)
            elif isinstance(event, RunFinished):
                self.final_actions, self.score = tuple(event.final_actions), event.score

    @classmethod
    def from_reader(cls, reader: Any) -> "ObservationStore":
        """From a ``recorder.TraceReader`` (text events now, image bytes when first served)."""
        kinds = [ObservationCaptured, ActionExecuted, CodeExecuted, RunStarted, RunFinished]
        return cls(reader.iter_events(kinds), reader.screenshot, trace=reader.path)

    def _add(self, event: ObservationCaptured) -> None:
        prefix = tuple(event.prefix)
        seen = self.observations.get(prefix)
        if seen is None:
            self.observations[prefix] = RecordedObservation(
                prefix=prefix, screenshot=event.screenshot, size=event.size, width=event.width, height=event.height,
                a11y_text=event.a11y_text, a11y_digest=event.a11y_digest)
        elif (seen.screenshot, seen.a11y_digest) != (event.screenshot, event.a11y_digest):
            self.conflicts += 1

    def __contains__(self, prefix: object) -> bool:
        return prefix in self.observations

    def __len__(self) -> int:
        return len(self.observations)

    def observation(self, prefix: Prefix) -> Observation | None:
        """The recorded observation after ``prefix`` as the environment would return it, or None."""
        rec = self.observations.get(prefix)
        if rec is None:
            return None
        return Observation(screenshot=self.image(rec.screenshot), a11y_tree=rec.a11y_text,
                           instruction=self.instruction, width=rec.width, height=rec.height,
                           screenshot_sha256=rec.screenshot)  # the reader checks the bytes against this name

    def step(self, prefix: Prefix) -> RecordedStep:
        return self.steps.get(prefix) or RecordedStep(reward=0.0, done=False)

    def image(self, digest: str) -> bytes:
        with self._lock:
            data = self._bytes.get(digest)
        if data is None:
            data = self._images(digest)
            with self._lock:
                data = self._bytes.setdefault(digest, data)
        return data

    def evaluate(self, prefix: Prefix) -> float:
        """The recorded score when ``prefix`` is the recorded final path, else NaN (outcome ``unknown``)."""
        if self.final_actions is not None and prefix == self.final_actions and self.score is not None:
            return float(self.score)
        return math.nan

    def matches(self, prefix: Prefix, obs: Observation) -> bool | None:
        """Whether a live observation equals the recorded one for ``prefix`` (None: nothing recorded)."""
        rec = self.observations.get(prefix)
        if rec is None:
            return None
        a11y = hashlib.sha256(obs.a11y_tree.encode("utf-8")).hexdigest()
        return (hashlib.sha256(obs.screenshot).hexdigest(), a11y, obs.width, obs.height) == (
            rec.screenshot, rec.a11y_digest, rec.width, rec.height)
