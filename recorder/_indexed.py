"""A trace file's layout: an intact file read by its summary (its chunks by topic, its images and metadata by
index), a damaged one handed to the salvage scan.

The summary's records (recorder._summary) and the chunks' (recorder._chunks) are parsed as the MCAP
specification lays them out, into the mcap library's record classes (records of unknown kinds are
skipped, bytes a known record has beyond its fields are ignored, as the specification says). Only the
chunks that hold the wanted topics are read, their CRCs checked, their messages put in log-time order
(as the library's merge would); single records at the offsets the indexes give go through the library.
Two checks the library leaves to its caller are made
here: the footer's CRC over the summary (a summary that fails it is not trusted: the caller scans the
file instead) and an image's sha256 against its name.
"""

from __future__ import annotations

import hashlib
import os
import zlib
from collections.abc import Iterable, Iterator
from operator import attrgetter, itemgetter
from typing import IO, Any

from mcap.opcode import Opcode
from mcap.records import Attachment, Chunk, ChunkIndex, Footer, Header, Metadata
from mcap.stream_reader import StreamReader
from mcap.summary import Summary

from recorder._layout import MAGIC, PARSE_ERRORS, ChunkRef, ImageRef, Layout, RawMessage, Unusable, parse, read_header
from recorder import _salvage as salvage
from recorder._chunks import chunk_messages
from recorder._summary import parse_summary
from recorder.errors import CorruptChunkError, CorruptImageError, CorruptTraceError
from recorder.well_known import TABLE_PREFIX

__all__ = ["read_layout", "read_index", "iter_messages", "read_image", "read_metadata", "read_deferred"]

_FOOTER_LEN = 9 + 20  # opcode, length, summary start, summary offset start, summary CRC


class _Capped:
    """A file whose reads stop at its end: a damaged length field makes the library ask for more bytes
    than the file has, which a plain file would try to allocate before it found out."""

    def __init__(self, f: IO[bytes], size: int) -> None:
        self._f, self._size, self._pos = f, size, f.tell()

    def read(self, n: int = -1) -> bytes:
        left = max(self._size - self._pos, 0)
        data = self._f.read(left if n is None or n < 0 else min(n, left))
        self._pos += len(data)
        return data

    def seek(self, offset: int, whence: int = 0) -> int:
        self._pos = self._f.seek(offset, whence)
        return self._pos

    def tell(self) -> int:
        return self._pos


def _record_at(f: IO[bytes], size: int, offset: int) -> Any:  # noqa: ANN401 - any mcap record
    """The first record of a known kind at ``offset`` (the library skips records of unknown kinds)."""
    f.seek(offset)
    return next(StreamReader(_Capped(f, size), skip_magic=True).records)


def _summary(f: IO[bytes], size: int, data_start: int) -> Summary:
    """The summary section, its CRC (in the footer) checked, its records parsed (recorder._summary); raises
    Unusable when it cannot be trusted."""
    if size < data_start + _FOOTER_LEN + 8:
        raise Unusable("the file ends before a footer")
    f.seek(size - 8)
    if f.read(8) != MAGIC:
        raise Unusable("the file does not end with the MCAP magic")
    footer_at = size - 8 - _FOOTER_LEN
    f.seek(footer_at)
    raw_footer = f.read(_FOOTER_LEN)
    footer = _record_at(f, size, footer_at)
    if not isinstance(footer, Footer) or not data_start <= footer.summary_start <= footer_at:
        raise Unusable("the footer is damaged")
    if footer.summary_start == 0:
        raise Unusable("the file has no summary")
    f.seek(footer.summary_start)
    raw = f.read(footer_at - footer.summary_start)
    if footer.summary_crc and footer.summary_crc != zlib.crc32(raw_footer[:25], zlib.crc32(raw)):
        raise Unusable("the summary fails its CRC")
    try:
        summary = parse_summary(raw)
    except PARSE_ERRORS as exc:
        raise Unusable(f"the summary does not parse ({exc})") from None
    return summary


def read_index(f: IO[bytes], path: str, size: int, data_start: int, header: Header) -> Layout:
    """The layout from the summary; raises Unusable (with what is wrong) when it cannot be trusted."""
    summary = _summary(f, size, data_start)
    chunks = tuple(sorted(ChunkRef(c.chunk_start_offset, c.chunk_length, frozenset(c.message_index_offsets))
                          for c in summary.chunk_indexes))
    images = {a.name: ImageRef(a.offset, a.length, a.data_size, a.media_type, a.log_time)
              for a in summary.attachment_indexes}
    metadata, deferred = {}, {}
    for idx in summary.metadata_indexes:
        if idx.name.startswith(TABLE_PREFIX):
            deferred[idx.name] = (idx.offset, idx.length)
        else:
            metadata[idx.name] = read_metadata(f, path, size, idx.offset, idx.name)
    return Layout(path=path, size=size, profile=header.profile, library=header.library,
                  schemas=dict(summary.schemas), channels=dict(summary.channels), chunks=chunks, images=images,
                  metadata=metadata, deferred=deferred, messages=None, damage=None, summary=summary)


def iter_messages(f: IO[bytes], layout: Layout, topics: Iterable[str]) -> Iterator[RawMessage]:
    """The messages on ``topics``, in log-time order, reading only the chunks whose index names one of
    them; each chunk CRC-checked. Raises CorruptChunkError for a chunk that fails.

    The order is the one the library's log-time merge gives (ties by chunk offset, then by place in the
    chunk), got without its per-message heap: chunks whose index times overlap (a flush writes its bulky
    kinds in a chunk of their own over the same times) are read together and their messages stably sorted,
    concatenated in file order; a chunk whose times overlap no other is yielded after a sort that finds it
    already ordered. That is the merge's order as long as every chunk's messages lie within the times its
    index gives, which is checked (the library's writer makes them so).
    """
    if not layout.chunks:
        return  # the library would scan the whole file for messages that are not there
    assert layout.summary is not None
    names = set(topics)
    wanted = {cid for cid, ch in layout.channels.items() if ch.topic in names}
    for group in _overlapping(c for c in layout.summary.chunk_indexes
                              if not c.message_index_offsets or not wanted.isdisjoint(c.message_index_offsets)):
        found: list[RawMessage] = []
        for index in sorted(group, key=_OFFSET):
            found += _chunk_messages(f, layout, index, wanted)
        found.sort(key=_LOG_TIME)
        yield from found


_OFFSET = attrgetter("chunk_start_offset")
_LOG_TIME = itemgetter(1)  # RawMessage.log_time


def _overlapping(indexes: Iterable[ChunkIndex]) -> Iterator[list[ChunkIndex]]:
    """The chunk indexes in runs whose times overlap (touching counts), each run after the last in time."""
    group: list[ChunkIndex] = []
    end = -1
    for index in sorted(indexes, key=attrgetter("message_start_time", "chunk_start_offset")):
        if group and index.message_start_time > end:
            yield group
            group = []
        group.append(index)
        end = max(end, index.message_end_time)
    if group:
        yield group


def _chunk_messages(f: IO[bytes], layout: Layout, index: ChunkIndex, wanted: set[int]) -> list[RawMessage]:
    """The messages of one chunk on the ``wanted`` channels, in their order there, the chunk CRC-checked and
    each message's log time checked against the chunk's index."""
    at = index.chunk_start_offset
    f.seek(at)
    record = f.read(min(index.chunk_length, max(layout.size - at, 0)))
    try:
        if len(record) < 9 or record[0] != Opcode.CHUNK:
            raise Unusable("the chunk index points elsewhere")
        messages = chunk_messages(parse(Chunk, record[9:]))
    except (Unusable, *PARSE_ERRORS) as exc:
        raise CorruptChunkError(layout.path, at, f"chunk fails its check ({exc})") from None
    out: list[RawMessage] = []
    start, end = index.message_start_time, index.message_end_time
    for cid, sequence, log_time, data in messages:
        if cid in wanted:
            if not start <= log_time <= end:
                raise CorruptChunkError(layout.path, at, f"chunk holds a message at log time {log_time}, outside "
                                        f"the times its index gives ({start} to {end})")
            out.append(RawMessage(cid, log_time, sequence, data))
        elif cid not in layout.channels:
            raise CorruptChunkError(layout.path, at, f"chunk fails its check (a message on channel {cid}, "
                                    "which the summary does not name)")
    return out


def read_image(f: IO[bytes], layout: Layout, digest: str) -> bytes:
    """One stored image, by the offset its index gives, checked against its name and its sha256."""
    ref = layout.images[digest]
    try:
        record = _record_at(f, layout.size, ref.offset)
    except PARSE_ERRORS as exc:
        raise CorruptImageError(layout.path, ref.offset, f"image {digest[:12]} does not parse ({exc})") from None
    if not isinstance(record, Attachment) or record.name != digest:
        raise CorruptImageError(layout.path, ref.offset, f"the index of image {digest[:12]} points elsewhere")
    if hashlib.sha256(record.data).hexdigest() != digest:
        raise CorruptImageError(layout.path, ref.offset, f"image {digest[:12]} no longer hashes to its name")
    return record.data


def read_metadata(f: IO[bytes], path: str, size: int, offset: int, name: str) -> dict[str, str]:
    """One metadata record, by the offset its index gives."""
    try:
        record = _record_at(f, size, offset)
    except PARSE_ERRORS as exc:
        raise CorruptTraceError(path, offset, f"metadata record {name!r} does not parse ({exc})") from None
    if not isinstance(record, Metadata) or record.name != name:
        raise CorruptTraceError(path, offset, f"the index of metadata record {name!r} points elsewhere")
    return dict(record.metadata)


def read_deferred(layout: Layout, name: str) -> dict[str, str] | None:
    """A deferred metadata record (a whole table), or None when the file has none of that name."""
    ref = layout.deferred.get(name)
    if ref is None:
        return None
    with open(layout.path, "rb") as f:
        return read_metadata(f, layout.path, layout.size, ref[0], name)


def read_layout(path: str | os.PathLike[str], *, scan: bool = False) -> Layout:
    """The layout of a trace file: from its summary, or (damaged summary, or ``scan``) from a scan.

    Raises:
        NotMcapError, TruncatedTraceError, CorruptTraceError: when not even the header is usable.
    """
    name = os.fspath(path)
    with open(name, "rb") as f:
        size = os.fstat(f.fileno()).st_size
        data_start, header = read_header(f, name, size)
        if scan:
            return salvage.scan(f, name, size, data_start, header, "")
        try:
            return read_index(f, name, size, data_start, header)
        except (Unusable, *PARSE_ERRORS) as exc:
            return salvage.scan(f, name, size, data_start, header, str(exc))
