"""The EventSink protocol and the in-memory sinks."""

from __future__ import annotations

import threading
from typing import Protocol, runtime_checkable

from alpha_trace.events import Event

__all__ = ["EventSink", "ListSink", "NullSink", "TeeSink"]


@runtime_checkable
class EventSink(Protocol):
    """Receives a search's events in seq order, and the image bytes they refer to by hash.

    ``put_image`` is always called before the first event that names the hash.
    ``flush`` is called at the end of every iteration.
    """

    def emit(self, event: Event) -> None: ...

    def put_image(self, digest: str, data: bytes, media_type: str = "image/png") -> None: ...

    def flush(self) -> None: ...

    def close(self) -> None: ...


class ListSink:
    """Keeps events and images in memory (tests, replay comparisons)."""

    def __init__(self) -> None:
        self.events: list[Event] = []
        self.images: dict[str, bytes] = {}
        self.flushes = 0
        self._lock = threading.Lock()

    def emit(self, event: Event) -> None:
        with self._lock:
            self.events.append(event)

    def put_image(self, digest: str, data: bytes, media_type: str = "image/png") -> None:
        with self._lock:
            self.images.setdefault(digest, data)

    def flush(self) -> None:
        self.flushes += 1

    def close(self) -> None:
        pass

    def of(self, kind: type[Event]) -> list[Event]:
        return [e for e in self.events if isinstance(e, kind)]


class NullSink:
    """Discards everything (the baseline for recording overhead)."""

    def emit(self, event: Event) -> None:
        pass

    def put_image(self, digest: str, data: bytes, media_type: str = "image/png") -> None:
        pass

    def flush(self) -> None:
        pass

    def close(self) -> None:
        pass


class TeeSink:
    """Sends everything to several sinks in order."""

    def __init__(self, *sinks: EventSink) -> None:
        self.sinks = sinks

    def emit(self, event: Event) -> None:
        for s in self.sinks:
            s.emit(event)

    def put_image(self, digest: str, data: bytes, media_type: str = "image/png") -> None:
        for s in self.sinks:
            s.put_image(digest, data, media_type)

    def flush(self) -> None:
        for s in self.sinks:
            s.flush()

    def close(self) -> None:
        for s in self.sinks:
            s.close()
