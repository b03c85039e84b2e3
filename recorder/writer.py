"""McapRecorder: the EventSink that writes a search's events and screenshots to one MCAP file."""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import os
import threading
import time
import typing
from collections.abc import Callable
from typing import Any

import orjson

from alpha_trace.env import hashed_digest
from alpha_trace.events import (Event, IterationFinished, LLMCalled, NodeSelected, RunFinished, RunStarted, from_dict,
                                kind_of, to_dict)
from recorder._output import TraceOutput
from recorder._tables import TableCollector, write_tables
from recorder.errors import ImageDigestError, RecorderClosedError
from recorder.redaction import Redactor
from recorder.stored import StoredImage
from recorder.well_known import PNG, RUN_METADATA, SCHEMA_VERSION

__all__ = ["McapRecorder", "encode_event", "run_metadata"]

# The bulky kinds (prompts and responses; every child's UCT terms) are held back and written at each
# flush in chunks of their own, so the node table and the tree read chunks that hold none of them.
SIDE_KINDS = frozenset({LLMCalled, NodeSelected})


_ENCODER = json.JSONEncoder(ensure_ascii=False, separators=(",", ":"))  # one, not one per event


def encode_event(data: dict[str, Any]) -> bytes:
    """The JSON bytes of one event dict (``to_dict`` output), as stored in a message."""
    return _ENCODER.encode(data).encode("utf-8")


_CALL_KIND = b',"kind":"LLMCalled"}'
_HINTS = typing.get_type_hints(LLMCalled)
# The fields that can hold a float somewhere (all but the plain strings and integers), from the dataclass.
_FLOAT_FIELDS = tuple(f.name for f in dataclasses.fields(LLMCalled) if _HINTS[f.name] not in (str, int, str | None))


def _call_payload(event: Event) -> bytes | None:
    """An LLMCalled's message, encoded by orjson straight from the dataclass, or None for the general path.

    orjson writes the same JSON value as ``to_dict`` + the standard encoder (fields in order, tuples
    as arrays, strings escaped alike), except that it writes NaN and infinities as null: the fields
    that can hold a float are checked for them, and anything orjson refuses (a non-string key, an
    int beyond 64 bits, a foreign type) takes the general path.
    """
    if type(event) is not LLMCalled or not all(_finite(getattr(event, name)) for name in _FLOAT_FIELDS):
        return None
    try:
        return orjson.dumps(event)[:-1] + _CALL_KIND  # the object's closing brace, then to_dict's kind
    except TypeError:
        return None


_FLAT = (str, int, bool, type(None))


def _finite(value: Any) -> bool:
    """No NaN or infinity anywhere in a float, or in a dict, list or tuple at any depth."""
    t = type(value)
    if isinstance(value, float):  # subclasses too (numpy's float64)
        return math.isfinite(value)
    if t is dict:
        values = value.values()
    elif t is list or t is tuple:
        values = value
    else:
        return True
    return all(isinstance(v, _FLAT) or _finite(v) for v in values)


def run_metadata(started: dict[str, Any]) -> dict[str, str]:
    """The ``run`` metadata record of a RunStarted dict: string values, nested ones as JSON."""
    def enc(v: Any) -> str:
        return v if isinstance(v, str) else json.dumps(v, sort_keys=True, ensure_ascii=False)

    keys = ("run_id", "task", "config", "options", "seed", "versions")
    return {"schema_version": SCHEMA_VERSION, **{k: enc(started.get(k)) for k in keys}}


class McapRecorder:
    """Writes events (one JSON topic per kind) and content-addressed screenshots to an MCAP file.

    Screenshots are MCAP attachments named by their sha256, stored once each, outside the zstd
    chunks: text events read without touching image bytes and one image is fetched through the
    summary's attachment index. Every string of every event and of the run metadata passes
    through the redactor before it is written.

    Args:
        path: the .mcap file to write (parent directories are created).
        redact: the Redactor to apply; default ``Redactor.from_env()``.
        flush_every_iteration: if True, ``flush()`` (called by the search after every iteration)
            ends the current chunk and pushes it to the OS, so a killed process leaves a file
            readable up to that point. If False, chunks end only when full.
        chunk_size: bytes of events per chunk before it is ended regardless.
        clock: nanosecond wall clock for log times (injectable for tests).
        mid_iteration_flush_s: a ``flush()`` inside an iteration (the search calls one after every
            expansion) ends the chunk only when this long has passed since the last flush. Every
            chunk is compressed on its own, so fast runs would otherwise write hundreds of tiny,
            poorly compressed chunks; slow live runs, where losing an expansion costs money, flush each one.
        monotonic: the clock for that interval (injectable for tests).
    """

    def __init__(self, path: str | os.PathLike[str], *, redact: Redactor | None = None,
                 flush_every_iteration: bool = True, chunk_size: int = 1 << 20,
                 clock: Callable[[], int] = time.time_ns, mid_iteration_flush_s: float = 2.0,
                 monotonic: Callable[[], float] = time.monotonic) -> None:
        self.redactor = Redactor.from_env() if redact is None else redact
        self.flush_every_iteration = flush_every_iteration
        self._out = TraceOutput(path, chunk_size=chunk_size, clock=clock)
        self.path = self._out.path
        self._images: set[str] = set()
        self._side: list[tuple[int, bytes, int, int]] = []  # (channel, payload, log time, seq), held back
        self.mid_iteration_flush_s = mid_iteration_flush_s
        self._monotonic = monotonic
        self._last_flush = monotonic()
        self._at_boundary = False  # the last event ended an iteration or the run
        self._clean: set[bytes] = set()  # text the redactor found nothing in (Redactor.leaves_unchanged)
        self._lock = threading.Lock()
        self._tables = TableCollector()  # the node, call and iteration tables, written on close
        self.events = 0

    # EventSink -------------------------------------------------------------------------
    def emit(self, event: Event) -> None:
        payload = _call_payload(event)
        data = None
        if payload is None:
            data = to_dict(event)
            payload = encode_event(data)
        if not self.redactor.leaves_unchanged(payload, self._clean):  # a scan of new text; the walk only if needed
            data = self.redactor.value(to_dict(event) if data is None else data)
            payload = encode_event(data)
            event = from_dict(data)  # the tables hold what the file holds
        with self._lock:
            self._check_open()
            self._tables.add(event)
            if isinstance(event, RunStarted):
                self._out.metadata(RUN_METADATA, run_metadata(data))
            channel = self._out.event_channel(kind_of(event))
            if type(event) in SIDE_KINDS:
                self._side.append((channel, payload, self._out.now(), event.seq))
            else:
                self._out.message(channel, payload, log_time=self._out.now(), sequence=event.seq)
            self.events += 1
            self._at_boundary = isinstance(event, (IterationFinished, RunFinished))

    def put_image(self, digest: str, data: bytes | StoredImage, media_type: str = PNG) -> None:
        """Store ``data`` once under ``digest``, its sha256 (anything else raises ImageDigestError).

        The digest is checked by hashing the bytes, unless ``alpha_trace.env.sha256_hex`` has just hashed
        this very bytes object (the search and ``Recording`` hash every screenshot as they see it): then
        its result is compared instead. A ``StoredImage`` (a replay's recorded screenshot) is checked by
        its name and its record copied from its trace as stored.
        """
        with self._lock:
            self._check_open()
            if digest in self._images:
                return
        if isinstance(data, StoredImage):
            if data.digest != digest:
                raise ImageDigestError(digest, data.digest)
            with self._lock:
                if digest not in self._images:
                    if not self._out.copy_attachment(data.path, offset=data.offset, length=data.length, name=digest,
                                                     media_type=data.media_type, size=data.size):
                        self._out.attachment(digest, bytes(data), data.media_type, log_time=self._out.now())
                    self._images.add(digest)
            return
        actual = hashed_digest(data) or hashlib.sha256(data).hexdigest()
        if actual != digest:
            raise ImageDigestError(digest, actual)
        with self._lock:
            if digest not in self._images:
                self._out.attachment(digest, bytes(data), media_type, log_time=self._out.now())
                self._images.add(digest)

    def flush(self) -> None:
        with self._lock:
            self._check_open()
            if self.flush_every_iteration:
                if self._at_boundary or self._monotonic() - self._last_flush >= self.mid_iteration_flush_s:
                    self._write_side()
            elif len(self._side) >= 4096:
                self._write_side()  # bound the memory held back when chunks end only when full

    def close(self) -> None:
        with self._lock:
            try:
                if not self._out.closed:
                    self._write_side()
                    write_tables(self._out, self._tables)
            finally:
                self._out.close()

    def _write_side(self) -> None:
        """End the open chunk, write the held-back events as chunks of their own, push to the OS.

        Log times are taken at emission, so readers merge both kinds of chunk back into seq order.
        """
        self._last_flush = self._monotonic()
        self._out.flush()
        if self._side:
            for channel, payload, log_time, seq in self._side:
                self._out.message(channel, payload, log_time=log_time, sequence=seq)
            self._side.clear()
            self._out.flush()

    def add_secret(self, secret: str) -> None:
        """Redact ``secret`` too from everything written from now on (an API key a wrapped client carries)."""
        with self._lock:
            r = self.redactor
            self.redactor = Redactor(secrets=(*r.secrets, secret), patterns=r.patterns)
            self._clean.clear()  # text found clean before may hold the new secret

    # context manager -------------------------------------------------------------------
    def __enter__(self) -> "McapRecorder":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()  # a run that raised still leaves a whole, indexed file

    @property
    def closed(self) -> bool:
        return self._out.closed

    @property
    def images(self) -> int:
        """Distinct images stored so far."""
        return len(self._images)

    def _check_open(self) -> None:
        if self._out.closed:
            raise RecorderClosedError(str(self.path))
