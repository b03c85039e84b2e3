"""The call cache: recorded LLMCalled answers by key, played in recorded order, each once (play counts).

The trace is the cassette. The key is the one recorded with each call, the sha256 of its canonical
request (``alpha_trace.llm.keys``: model, messages with images by hash, sampling params with the
derived seed, purpose and sample; timeouts, retries, base URLs and request ids — ``KEY_EXCLUDES`` —
are left out). Calls recorded as ``skipped`` are not answers. Each recording keeps its request
components, so a miss can name the nearest recordings and the fields in which they differ.
"""

from __future__ import annotations

import json
import os
import threading
from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

from alpha_trace.events import Event, LLMCalled
from alpha_trace.llm.keys import KEY_FIELDS, canonical_request
from alpha_trace.llm.types import LLMRequest
from replay.fields import FieldDifference, differences

__all__ = ["RecordedCall", "Nearest", "CallCache", "request_components"]


def request_components(request: LLMRequest) -> dict[str, Any]:
    """The key's components as plain JSON values (lists, not tuples), comparable with a recording's."""
    return json.loads(json.dumps(canonical_request(request), ensure_ascii=False))


@dataclass(frozen=True, slots=True, kw_only=True)
class RecordedCall:
    """One recorded answer (its LLMCalled event, whose fields it exposes) and the trace it came from."""

    event: LLMCalled
    trace: str = ""

    @classmethod
    def of(cls, event: LLMCalled, trace: str = "") -> "RecordedCall":
        return cls(event=event, trace=trace)

    def __getattr__(self, name: str) -> Any:  # key, purpose, node, messages, response, ... from the event
        return getattr(self.event, name)

    def components(self) -> dict[str, Any]:
        """The recorded request's key components (``KEY_FIELDS``), as for a live request."""
        return request_components(LLMRequest(model=self.model, messages=self.messages, params=dict(self.params),
                                             purpose=self.purpose, sample=self.sample))

    def where(self) -> str:
        trace = os.path.basename(self.trace) if self.trace else "trace"
        return f"{self.purpose} node {self.node} sample {self.sample} ({trace} seq {self.seq})"


@dataclass(frozen=True, slots=True, kw_only=True)
class Nearest:
    """A recording close to a missed request: which key components and which fields differ."""

    call: RecordedCall
    components: tuple[str, ...]  # the KEY_FIELDS that differ
    fields: tuple[FieldDifference, ...]

    def describe(self, shown: int = 3, excerpts: bool = True) -> str:
        """Where the recording is and how it differs (recorded value first, then the request's)."""
        listed = ", ".join(d.describe() if excerpts else d.path for d in self.fields[:shown])
        more = f" and {len(self.fields) - shown} more" if len(self.fields) > shown else ""
        return f"{self.call.where()} differs in {listed}{more}"

    def to_dict(self) -> dict[str, Any]:
        return {"key": self.call.key, "purpose": self.call.purpose, "node": self.call.node,
                "sample": self.call.sample, "trace": self.call.trace, "seq": self.call.seq,
                "components": list(self.components), "fields": [d.path for d in self.fields]}


class CallCache:
    """Recorded answers by key; repeated keys play in recorded order, each once.

    Thread-safe: the search asks from parallel slots.
    """

    def __init__(self, calls: Iterable[RecordedCall] = ()) -> None:
        self._answers: dict[str, list[RecordedCall]] = {}
        self._skipped: set[str] = set()
        self._played: Counter[str] = Counter()
        self._lock = threading.Lock()
        for call in calls:
            if call.source == "skipped":
                self._skipped.add(call.key)
            else:
                self._answers.setdefault(call.key, []).append(call)

    @classmethod
    def from_events(cls, events: Iterable[Event], trace: str = "") -> "CallCache":
        return cls(RecordedCall.of(e, trace) for e in events if isinstance(e, LLMCalled))

    @classmethod
    def from_traces(cls, traces: Iterable[Any]) -> "CallCache":
        """From trace paths or open ``TraceReader``s, in the order given (that order is the play order)."""
        from recorder import TraceReader

        calls: list[RecordedCall] = []
        for trace in traces:
            reader = trace if isinstance(trace, TraceReader) else TraceReader(trace)
            calls += [RecordedCall.of(e, reader.path) for e in reader.iter_events([LLMCalled])]
        return cls(calls)

    # playing ------------------------------------------------------------------------------
    def play(self, key: str) -> RecordedCall | None:
        """The next unplayed answer recorded under ``key``, or None (a miss)."""
        with self._lock:
            answers = self._answers.get(key)
            count = self._played[key]
            if not answers or count >= len(answers):
                return None
            self._played[key] = count + 1
            return answers[count]

    def play_count(self, key: str) -> int:
        return self._played[key]

    def responses_of(self, key: str) -> tuple[RecordedCall, ...]:
        return tuple(self._answers.get(key, ()))

    def was_skipped(self, key: str) -> bool:
        """The key was recorded, but only as a skipped (unanswered) call."""
        return key in self._skipped and key not in self._answers

    def played_out(self, key: str) -> bool:
        """Answers exist for ``key`` and every one has been played."""
        return key in self._answers and self._played[key] >= len(self._answers[key])

    def __contains__(self, key: object) -> bool:
        return key in self._answers

    def __len__(self) -> int:
        return sum(len(v) for v in self._answers.values())

    @property
    def all_played(self) -> bool:
        return not self.unplayed()

    def unplayed(self) -> list[RecordedCall]:
        """Recorded answers nobody asked for, in recorded order."""
        with self._lock:
            return [c for k, v in self._answers.items() for c in v[self._played[k]:]]

    def rewind(self) -> None:
        with self._lock:
            self._played.clear()

    @property
    def models(self) -> Counter[str]:
        return Counter(c.model for v in self._answers.values() for c in v)

    # explaining a miss ----------------------------------------------------------------------
    def nearest(self, request: LLMRequest, limit: int = 3) -> list[Nearest]:
        """The recordings closest to ``request``: same purpose first, then fewest differing key
        components, then fewest differing fields."""
        wanted = request_components(request)
        ranked = []
        for index, call in enumerate(c for v in self._answers.values() for c in v):
            got = call.components()
            fields = differences(got, wanted, limit=200)
            parts = tuple(k for k in KEY_FIELDS if any(d.path == k or d.path.startswith((f"{k}.", f"{k}["))
                                                       for d in fields))
            ranked.append(((call.purpose != request.purpose, len(parts), len(fields), index),
                           Nearest(call=call, components=parts, fields=tuple(fields))))
        ranked.sort(key=lambda r: r[0])
        return [n for _rank, n in ranked[:limit]]
