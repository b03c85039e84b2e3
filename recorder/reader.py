"""TraceReader: events, screenshots, run facts and DataFrames out of one trace file."""

from __future__ import annotations

import json
import os
import warnings
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import asdict, dataclass, field
from typing import Any, NamedTuple

import pandas as pd

from alpha_trace.derived import PNG, derive, derived_parts, is_derived, recipe_digest
from alpha_trace.errors import UsageError
from alpha_trace.events import EVENT_TYPES, Event, IterationFinished, LLMCalled, RunFinished, RunStarted, from_dict
from recorder import frames
from recorder._indexed import iter_messages, read_deferred, read_image, read_layout
from recorder._layout import Layout, RawMessage, decode_json
from recorder._tables import NODE_KINDS, TABLES, decode_table, table_name
from recorder.errors import (CorruptTraceError, NotATraceError, TraceError, TraceNotFoundError, TruncatedTraceError,
                             TruncatedTraceWarning, UnknownScreenshotError, UnsupportedSchemaError, recover_command)
from recorder.stored import StoredImage
from recorder.well_known import RUN_METADATA, SUPPORTED_SCHEMA_VERSIONS, kind_of_topic, profile_version

__all__ = ["TraceReader", "TraceInfo", "RawRecord"]


class RawRecord(NamedTuple):
    """One message as stored, with what is needed to copy it to another file."""

    topic: str
    log_time: int
    sequence: int
    data: bytes
    message_encoding: str
    schema_name: str
    schema_encoding: str
    schema_data: bytes


@dataclass(frozen=True, slots=True, kw_only=True)
class TraceInfo:
    """What ``alpha-trace info`` shows about a trace."""

    path: str
    schema_version: str
    complete: bool  # False: the file was damaged and read up to the damage
    run_id: str | None
    task: dict[str, Any] | None
    config: dict[str, Any] | None
    options: dict[str, Any] | None
    seed: int | None
    outcome: str | None
    stop_reason: str | None
    counts: dict[str, int] = field(default_factory=dict)
    bytes: dict[str, int] = field(default_factory=dict)
    error: str | None = None  # what ended a run that ended in error (RunFinished.error)
    error_detail: str | None = None  # its whole message, when that says more

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


class TraceReader:
    """Reads one trace: through its summary when intact, by a linear scan when damaged.

    Opening a damaged file (truncated by a crash, or with a damaged summary) warns with a
    ``TruncatedTraceWarning`` that says what was lost, and reads every complete record before
    the damage; with ``strict=True`` it raises ``TruncatedTraceError`` or ``CorruptTraceError``
    instead.

    Args:
        path: the .mcap file.
        strict: raise instead of warning when the file is damaged.
        scan: ignore the summary and scan the file record by record (what ``recover`` does).
    """

    def __init__(self, path: str | os.PathLike[str], *, strict: bool = False, scan: bool = False) -> None:
        self.path = os.fspath(path)
        try:
            self._layout: Layout = read_layout(self.path, scan=scan)
        except FileNotFoundError:
            raise TraceNotFoundError(self.path) from None
        except IsADirectoryError:
            raise TraceError(f"{self.path} is a directory, not a trace", hint="pass a .mcap file") from None
        except PermissionError as exc:
            raise TraceError(f"cannot read {self.path}: {exc.strerror}") from None
        self.schema_version = self._check_schema()
        self._scanned: tuple[Event, ...] | None = None
        self._events: tuple[Event, ...] | None = None
        self._recipes: dict[str, dict[str, Any]] | None = None
        damage = self._layout.damage
        self._scan_messages: list[RawMessage] | None = None
        if self._layout.messages is not None:
            self._scan_messages = _unbroken(self._layout.messages)
            self._scanned = tuple(self._decode(m) for m in self._scan_messages)
        if damage is not None:
            self._report_damage(strict)

    # file facts ------------------------------------------------------------------------
    def _check_schema(self) -> str:
        found = profile_version(self._layout.profile)
        if found is None:
            raise NotATraceError(self.path, self._layout.profile)
        if found not in SUPPORTED_SCHEMA_VERSIONS:
            raise UnsupportedSchemaError(self.path, found, SUPPORTED_SCHEMA_VERSIONS)
        stored = self._layout.metadata.get(RUN_METADATA, {}).get("schema_version", found)
        if stored not in SUPPORTED_SCHEMA_VERSIONS:
            raise UnsupportedSchemaError(self.path, stored, SUPPORTED_SCHEMA_VERSIONS)
        if stored != found:
            raise CorruptTraceError(self.path, 0, f"run metadata says schema {stored!r}, header {found!r}")
        return found

    def _report_damage(self, strict: bool) -> None:
        d = self._layout.damage
        assert d is not None and self._scanned is not None
        n = len(self._scanned)
        last = max((e.iteration for e in self._scanned if isinstance(e, IterationFinished)), default=None)
        through = f"through iteration {last}" if last is not None else "before the first finished iteration"
        if d.data_complete:
            msg = (f"trace {self.path}: the summary is unusable ({d.detail}); read all {n} events by a "
                   f"linear scan; run `{recover_command(self.path)}` to rewrite the index")
        elif d.kind == "truncated":
            msg = (f"trace truncated: read {n} events {through}; the summary and {d.lost_bytes} bytes were "
                   f"lost; run `{recover_command(self.path)}`")
        else:
            msg = (f"trace damaged at byte {d.offset} ({d.detail}): read {n} events {through}; the summary "
                   f"and the {d.lost_bytes} bytes from there on were not read; run `{recover_command(self.path)}`")
        if strict:
            if d.kind == "corrupt":
                raise CorruptTraceError(self.path, d.offset, d.detail)
            raise TruncatedTraceError(self.path, d.detail, events=n, lost_bytes=d.lost_bytes)
        warnings.warn(msg, TruncatedTraceWarning, stacklevel=3)

    @property
    def complete(self) -> bool:
        """False when the file was damaged and only what came before the damage was read."""
        d = self._layout.damage
        return d is None or d.data_complete

    @property
    def metadata(self) -> dict[str, str]:
        """The ``run`` metadata record (string values, nested ones JSON-encoded)."""
        return dict(self._layout.metadata.get(RUN_METADATA, {}))

    @property
    def screenshots(self) -> tuple[str, ...]:
        """The hashes of every stored image."""
        return tuple(self._layout.images)

    # events ----------------------------------------------------------------------------
    def _decode(self, raw: RawMessage) -> Event:
        topic = self._layout.channels[raw.channel].topic
        try:
            data = decode_json(raw.data)
            event = from_dict(data)
        except (ValueError, KeyError, TypeError) as exc:
            raise CorruptTraceError(self.path, 0, f"a {topic} message does not decode ({exc!r})",
                                    hint="the file was written by an incompatible alpha-trace") from None
        if data.get("kind") != kind_of_topic(topic):
            raise CorruptTraceError(self.path, 0, f"a {data.get('kind')} event on topic {topic}")
        return event

    def _raw(self, kinds: Iterable[str | type[Event]] | None) -> Iterator[RawMessage]:
        wanted = _kinds(kinds)
        lay = self._layout
        kinds_of = {cid: kind_of_topic(ch.topic) for cid, ch in lay.channels.items()}
        # Other topics (an export's /screenshots) are not events and are passed over.
        ids = {cid for cid, k in kinds_of.items() if k is not None and (wanted is None or k in wanted)}
        if self._scan_messages is not None:
            yield from (m for m in self._scan_messages if m.channel in ids)
            return
        # The recorder writes the bulky kinds in chunks of their own after the others of the same
        # flush, so file order is not emission order: log times are, and iter_messages puts them in that order.
        with open(self.path, "rb") as f:
            yield from iter_messages(f, lay, {lay.channels[cid].topic for cid in ids})

    def iter_events(self, kinds: Iterable[str | type[Event]] | None = None) -> Iterator[Event]:
        """Decoded events in seq order; with ``kinds`` (names or classes) only those, reading only
        the chunks that hold them. Image bytes are never read."""
        if self._scanned is not None:
            wanted = _kinds(kinds)
            yield from (e for e in self._scanned if wanted is None or type(e).__name__ in wanted)
            return
        for raw in self._raw(kinds):
            yield self._decode(raw)

    def events(self) -> tuple[Event, ...]:
        """Every event, in seq order (read once, then kept)."""
        if self._events is None:
            if self._scanned is not None:
                self._events = self._scanned
            else:
                self._events = tuple(self.iter_events())
        return self._events

    def iter_raw(self, kinds: Iterable[str | type[Event]] | None = None) -> Iterator[RawRecord]:
        """Messages as stored (bytes undecoded), for copying to another file."""
        lay = self._layout
        for m in self._raw(kinds):
            ch = lay.channels[m.channel]
            sc = lay.schemas.get(ch.schema_id)
            yield RawRecord(ch.topic, m.log_time, m.sequence, m.data, ch.message_encoding,
                            sc.name if sc else "", sc.encoding if sc else "", sc.data if sc else b"")

    @property
    def run_started(self) -> RunStarted | None:
        return next((e for e in self._of(RunStarted)), None)

    @property
    def run_finished(self) -> RunFinished | None:
        found = list(self._of(RunFinished))
        return found[-1] if found else None

    def _of(self, cls: type[Event]) -> Iterator[Any]:
        source = self._events if self._events is not None else self.iter_events([cls])
        return (e for e in source if isinstance(e, cls))

    # images ----------------------------------------------------------------------------
    def screenshot(self, digest: str) -> bytes:
        """The bytes of the image stored under a sha256 hex digest, read by offset (no scan).

        A derived image (the narrator's marked screenshot or zoom crop) is not stored: its recipe
        digest (``alpha_trace.derived``) gives the image re-drawn from its stored source.

        Raises:
            UnknownScreenshotError: no image with that hash is stored, and no prompt names a recipe by it.
            CorruptImageError: the stored bytes fail their CRC or hash.
            DerivedImageError: the recipe was drawn by another version of the marks.
        """
        if isinstance(digest, str) and digest not in self._layout.images:
            recipe = self.recipes().get(digest)
            if recipe is not None:
                return derive(recipe, self._stored)
        return self._stored(digest)

    def _stored(self, digest: str) -> bytes:
        if not isinstance(digest, str) or digest not in self._layout.images:
            raise UnknownScreenshotError(self.path, str(digest))
        with open(self.path, "rb") as f:
            return read_image(f, self._layout, digest)

    def stored(self, digest: str) -> StoredImage:
        """A handle on the image stored under a sha256 hex digest: nothing is read until ``bytes()`` of it,
        which reads and checks it as ``screenshot`` does.

        Raises:
            UnknownScreenshotError: no image with that hash is stored (derived images have no handle).
        """
        ref = self._layout.images.get(digest) if isinstance(digest, str) else None
        if ref is None:
            raise UnknownScreenshotError(self.path, str(digest))
        return StoredImage(digest, self.path, offset=ref.offset, length=ref.length, size=ref.size,
                           media_type=ref.media_type, read=self._stored)

    def image(self, ref: str | Mapping[str, Any]) -> bytes:
        """The bytes of an image part of a recorded prompt (or of a sha256 / recipe digest): a stored
        image by offset, a derived one re-drawn from its recipe and its stored source."""
        if isinstance(ref, Mapping):
            if is_derived(ref):
                return derive(ref["derived"], self._stored)
            ref = str(ref.get("sha256"))
        return self.screenshot(ref)

    def recipes(self) -> dict[str, dict[str, Any]]:
        """Every derived image the recorded prompts name: recipe digest -> recipe (read once, then kept)."""
        if self._recipes is None:
            found: dict[str, dict[str, Any]] = {}
            for call in self._of(LLMCalled):
                for part in derived_parts(call.messages):
                    found.setdefault(recipe_digest(part["derived"]), part["derived"])
            self._recipes = found
        return self._recipes

    def media_type(self, digest: str) -> str:
        if digest not in self._layout.images:
            if isinstance(digest, str) and digest in self.recipes():
                return PNG
            raise UnknownScreenshotError(self.path, str(digest))
        return self._layout.images[digest].media_type

    # summaries -------------------------------------------------------------------------
    @property
    def info(self) -> TraceInfo:
        events = self.events()
        started, finished = self.run_started, self.run_finished
        refs = [h for e in events for h in frames.image_refs(e)]
        counts = {"events": len(events), "nodes": len(frames.node_table(events)),
                  "llm_calls": sum(isinstance(e, LLMCalled) for e in events),
                  "iterations": sum(isinstance(e, IterationFinished) for e in events),
                  "screenshots": len(refs), "unique_screenshots": len(self._layout.images)}
        image_bytes = sum(r.length for r in self._layout.images.values())
        size = {"total": self._layout.size, "screenshots": image_bytes,
                "events": sum(c.length for c in self._layout.chunks)}
        run = self._run_facts(started)
        return TraceInfo(path=self.path, schema_version=self.schema_version, complete=self.complete,
                         run_id=run.get("run_id"), task=run.get("task"), config=run.get("config"),
                         options=run.get("options"), seed=run.get("seed"),
                         outcome=finished.outcome if finished else None,
                         stop_reason=finished.stop_reason if finished else None, counts=counts, bytes=size,
                         error=finished.error if finished else None,
                         error_detail=finished.error_detail if finished else None)

    def _run_facts(self, started: RunStarted | None) -> dict[str, Any]:
        """The run's identity from RunStarted, or, when a crash lost it, from the run metadata."""
        if started is not None:
            return {"run_id": started.run_id, "task": started.task, "config": started.config,
                    "options": started.options, "seed": started.seed}
        out: dict[str, Any] = {}
        for key, value in self.metadata.items():
            try:
                out[key] = json.loads(value) if key != "run_id" else value
            except ValueError:
                out[key] = value
        return {k: out.get(k) for k in ("run_id", "task", "config", "options", "seed")}

    def _only(self, kinds: tuple[str, ...]) -> Iterable[Event]:
        """The events of these kinds, reading only their chunks unless everything is already read."""
        if self._events is not None:
            return [e for e in self._events if type(e).__name__ in kinds]
        return list(self.iter_events(kinds))

    def _table(self, name: str, build: Callable[[Iterable[Event]], pd.DataFrame],
               kinds: tuple[str, ...]) -> pd.DataFrame:
        """The table the recorder wrote on close (recorder._tables), for a whole, undamaged file whose
        record checks out; otherwise ``build`` over the events of ``kinds``, which gives the same frame."""
        if self._layout.damage is None:
            record = read_deferred(self._layout, table_name(name))
            stored = decode_table(record, TABLES[name]) if record is not None else None
            if stored is not None:
                return stored
        return build(self._only(kinds))

    def nodes(self) -> pd.DataFrame:
        return self._table("nodes", frames.nodes_frame, tuple(k.__name__ for k in NODE_KINDS))

    def calls(self) -> pd.DataFrame:
        return self._table("calls", frames.calls_frame, ("LLMCalled",))

    def iterations(self) -> pd.DataFrame:
        return self._table("iterations", frames.iterations_frame, ("LLMCalled", "NodeExpanded", "IterationFinished"))

    def selections(self) -> pd.DataFrame:
        return frames.selections_frame(self._only(("NodeSelected",)))

    def code(self) -> pd.DataFrame:
        """The code agent's steps (``recorder.code_table``); empty for a trace without any."""
        from recorder.code_table import code_frame

        return code_frame(self._only(("CodeExecuted",)))

    def __repr__(self) -> str:
        return f"TraceReader({self.path!r}, schema {self.schema_version}, {len(self._layout.images)} images)"


def _in_log_order(messages: list[RawMessage]) -> list[RawMessage]:
    """Messages in log-time (= emission = seq) order; a stable sort, skipped when already ordered."""
    if all(a.log_time <= b.log_time for a, b in zip(messages, messages[1:])):
        return messages
    return sorted(messages, key=lambda m: m.log_time)


def _unbroken(messages: Iterable[RawMessage]) -> list[RawMessage]:
    """A scanned file's messages in log order, up to the first gap in their sequence numbers.

    Each flush writes a window of events as two chunks (the bulky kinds after the rest); a file cut
    between them holds half a window, whose events would not be a prefix of the run. The search
    numbers events 0, 1, 2, ... so the first missing number marks where the flushed prefix ends.
    """
    ordered = _in_log_order(list(messages))
    for i, m in enumerate(ordered):
        if m.sequence != i:
            return ordered[:i]
    return ordered


def _kinds(kinds: Iterable[str | type[Event]] | None) -> frozenset[str] | None:
    if kinds is None:
        return None
    if isinstance(kinds, (str, type)):
        kinds = [kinds]
    names = frozenset(k if isinstance(k, str) else k.__name__ for k in kinds)
    unknown = sorted(names - set(EVENT_TYPES))
    if unknown:
        raise UsageError(f"unknown event kind {', '.join(unknown)}; valid kinds: {', '.join(EVENT_TYPES)}")
    return names
