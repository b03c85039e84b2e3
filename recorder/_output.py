"""The raw trace output: an mcap Writer over a file we own, with lazily registered channels."""

from __future__ import annotations

import os
import time
from collections.abc import Callable

from mcap.writer import LIBRARY_IDENTIFIER, CompressionType, Writer

import alpha_trace
from alpha_trace.outputs import writable_file
from recorder._attachments import AttachmentAppender
from recorder.schemas import event_schema_bytes, schema_name
from recorder.well_known import (MESSAGE_ENCODING, SCHEMA_ENCODING, SCHEMA_VERSION, header_profile,
                                 topic_of)

__all__ = ["TraceOutput", "LIBRARY"]

LIBRARY = f"alpha-trace/{alpha_trace.__version__} {LIBRARY_IDENTIFIER}"


class TraceOutput:
    """Owns the file and the mcap Writer; registers each topic's schema and channel on first use.

    Log times are strictly increasing nanoseconds (wall clock, bumped by one when the clock
    stalls or steps back) so that log-time order is emission order, which is ``seq`` order.
    """

    def __init__(self, path: str | os.PathLike[str], *, chunk_size: int = 1 << 20,
                 clock: Callable[[], int] = time.time_ns, profile: str | None = None) -> None:
        self.path = writable_file(path)  # a folder or an unwritable place: one line, not an OSError
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file = open(self.path, "wb")  # noqa: SIM115 - closed in close()
        self._writer = Writer(self._file, chunk_size=chunk_size, compression=CompressionType.ZSTD)
        self._writer.start(profile=profile or header_profile(), library=LIBRARY)
        self._appender = AttachmentAppender(self._writer, self._file)
        self._file.flush()  # a crash from here on leaves a file that says what it is
        self._channels: dict[str, int] = {}
        self._clock = clock
        self._last_time = 0
        self.closed = False

    def now(self) -> int:
        """The next log time: the clock, or one past the last one, whichever is later."""
        self._last_time = max(self._last_time + 1, self._clock())
        return self._last_time

    def channel(self, topic: str, *, schema: str, schema_data: bytes, schema_encoding: str = SCHEMA_ENCODING,
                message_encoding: str = MESSAGE_ENCODING) -> int:
        """The channel id of a topic, registering its schema and channel the first time."""
        cid = self._channels.get(topic)
        if cid is None:
            sid = self._writer.register_schema(name=schema, encoding=schema_encoding, data=schema_data)
            cid = self._writer.register_channel(topic=topic, message_encoding=message_encoding, schema_id=sid,
                                                metadata={"schema_version": SCHEMA_VERSION})
            self._channels[topic] = cid
        return cid

    def event_channel(self, kind: str) -> int:
        return self.channel(topic_of(kind), schema=schema_name(kind), schema_data=event_schema_bytes(kind))

    def message(self, channel: int, data: bytes, *, log_time: int, sequence: int) -> None:
        self._writer.add_message(channel, log_time=log_time, data=data, publish_time=log_time,
                                 sequence=sequence & 0xFFFFFFFF)

    def attachment(self, name: str, data: bytes, media_type: str, *, log_time: int) -> None:
        # Attachments go straight to the file, outside chunks: never compressed, never in a
        # chunk that text reads have to decompress.
        if not self._appender.write(name, data, media_type, log_time=log_time):
            self._writer.add_attachment(create_time=log_time, log_time=log_time, name=name,
                                        media_type=media_type, data=data)

    def copy_attachment(self, path: str, *, offset: int, length: int, name: str, media_type: str, size: int) -> bool:
        """Append the attachment record at ``offset`` of the trace ``path`` as stored, and index it; False,
        writing nothing, when that is not the record of these fields (recorder._attachments)."""
        return self._appender.copy(path, offset=offset, length=length, name=name, media_type=media_type, size=size)

    def metadata(self, name: str, data: dict[str, str]) -> None:
        self._writer.add_metadata(name, data)

    def flush(self) -> None:
        """End the open chunk and push everything to the OS (survives the process, not the machine)."""
        self._writer.flush()
        self._file.flush()

    def close(self) -> None:
        """Write the summary and footer, fsync and close. Idempotent."""
        if self.closed:
            return
        self.closed = True
        try:
            self._writer.finish()
            self._file.flush()
            os.fsync(self._file.fileno())
        finally:
            self._file.close()

    def abandon(self) -> None:
        """Close the file without a summary (what a crash leaves), for tests and failed copies."""
        if not self.closed:
            self.closed = True
            self._file.close()
