"""Where things are in a trace file: the CRC-checked summary index, or a linear scan of a damaged file.

Both paths give a ``Layout``. An intact file is read through its summary (chunk, attachment and
metadata indexes) and its chunks are read on demand. A file whose summary is missing or fails
its CRC is scanned record by record from the header; the scan keeps every record up to the
first one that is incomplete, of an unknown kind, mis-framed or fails its check, so what it
returns is always a prefix of what was written. Every library exception is turned into a
recorder error here.
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import struct
import zlib
from collections.abc import Mapping
from dataclasses import dataclass
from typing import IO, NamedTuple

import zstandard
from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError
from mcap.opcode import Opcode
from mcap.records import (Attachment, AttachmentIndex, Channel, ChunkIndex, Header, Message, MessageIndex,
                          Metadata, MetadataIndex, Schema, Statistics, SummaryOffset)

from recorder.errors import CorruptChunkError, CorruptImageError, CorruptTraceError, NotMcapError, TruncatedTraceError
from recorder.well_known import TABLE_PREFIX

__all__ = ["ChunkRef", "ImageRef", "RawMessage", "Damage", "Layout", "read_layout", "read_chunk", "read_image",
           "read_deferred"]

MAGIC = b"\x89MCAP0\r\n"
_FOOTER_LEN = 9 + 20
_NOTHING = "the recording stopped before it wrote anything: there is nothing to recover"
_MAX_CHUNK = 1 << 31  # refuse to inflate a chunk that claims more than 2 GiB
# What a parse of damaged bytes can raise besides our own errors.
_PARSE_ERRORS = (struct.error, McapError, ValueError, UnicodeDecodeError, zstandard.ZstdError, EOFError,
                 OverflowError, IndexError, KeyError, TypeError)


class ChunkRef(NamedTuple):
    offset: int
    length: int
    channels: frozenset[int]


class ImageRef(NamedTuple):
    offset: int
    length: int
    size: int
    media_type: str
    log_time: int


class RawMessage(NamedTuple):
    channel: int
    log_time: int
    sequence: int
    data: bytes


class Damage(NamedTuple):
    kind: str  # "truncated", "corrupt" (a record failed a check) or "summary" (data intact, index not)
    offset: int  # where reading stopped
    lost_bytes: int  # bytes from there to the end of the file that were not used
    detail: str
    data_complete: bool  # the scan reached the end of the data section


@dataclass(frozen=True, slots=True, kw_only=True)
class Layout:
    path: str
    size: int
    profile: str
    library: str
    schemas: Mapping[int, Schema]
    channels: Mapping[int, Channel]
    chunks: tuple[ChunkRef, ...]
    images: Mapping[str, ImageRef]
    metadata: Mapping[str, Mapping[str, str]]  # every metadata record but the deferred ones
    deferred: Mapping[str, tuple[int, int]]  # whole tables (TABLE_PREFIX): name -> (offset, length), read on demand
    messages: tuple[RawMessage, ...] | None  # already read by a scan; None: read chunks on demand
    damage: Damage | None


class _Bad(Exception):
    """A record that fails a check during parsing (turned into a recorder error by the caller)."""


def _parse(record_type: type, body: bytes, *args: int):  # noqa: ANN202 - any mcap record
    stream = ReadDataStream(io.BytesIO(body))
    record = record_type.read(stream, *args)
    if stream.count != len(body):  # mcap's writer never pads: a mismatch is mis-framing
        raise _Bad(f"{record_type.__name__} record is mis-framed")
    return record


def read_header(f: IO[bytes], path: str, size: int) -> tuple[int, Header]:
    """The header record; returns the offset where the data section's records begin."""
    magic = f.read(8)
    if not magic:
        raise NotMcapError(path, "empty file")
    if magic != MAGIC:
        if len(magic) < 8 and MAGIC.startswith(magic):
            raise TruncatedTraceError(path, f"the file ends after {len(magic)} bytes, inside the MCAP magic",
                                      hint=_NOTHING)
        raise NotMcapError(path)
    head = f.read(9)
    if len(head) < 9:
        raise TruncatedTraceError(path, "the file ends inside the header record", hint=_NOTHING)
    opcode, length = struct.unpack("<BQ", head)
    if opcode != Opcode.HEADER:
        raise CorruptTraceError(path, 8, f"expected the header record, found opcode {opcode:#x}")
    if 17 + length > size:
        raise TruncatedTraceError(path, "the file ends inside the header record", hint=_NOTHING)
    try:
        header = _parse(Header, f.read(length))
    except (_Bad, *_PARSE_ERRORS) as exc:
        raise CorruptTraceError(path, 8, f"the header record does not parse ({exc})") from None
    return 17 + length, header


_CHUNK_HEAD = struct.Struct("<QQQII")  # start time, end time, uncompressed size, CRC, compression length


def _inflate(body: bytes) -> bytes:
    """A chunk record's records as bytes, framing-, length- and CRC-checked (read with struct:
    mcap's record reader costs more than the JSON the chunk carries)."""
    if len(body) < _CHUNK_HEAD.size:
        raise _Bad("chunk record is too short")
    _start, _end, size, crc, name_len = _CHUNK_HEAD.unpack_from(body, 0)
    pos = _CHUNK_HEAD.size + name_len
    if pos + 8 > len(body):
        raise _Bad("Chunk record is mis-framed")
    compression = bytes(body[_CHUNK_HEAD.size:pos]).decode("utf-8", "replace")
    (records_len,) = struct.unpack_from("<Q", body, pos)
    if pos + 8 + records_len != len(body):
        raise _Bad("Chunk record is mis-framed")
    records = body[pos + 8:]
    if size > _MAX_CHUNK:
        raise _Bad(f"chunk claims {size} uncompressed bytes")
    if compression == "zstd":
        data = zstandard.ZstdDecompressor().decompressobj().decompress(records)  # not thread-safe to share
    elif compression == "":
        data = bytes(records)
    else:
        raise _Bad(f"chunk compression {compression!r} is not supported")
    if len(data) != size:
        raise _Bad(f"chunk inflates to {len(data)} bytes, not {size}")
    if crc and zlib.crc32(data) != crc:
        raise _Bad("chunk CRC mismatch")
    return data


_RECORD_HEAD = struct.Struct("<BQ")
_MESSAGE_HEAD = struct.Struct("<HIQQ")  # channel id, sequence, log time, publish time


def _chunk_messages(body: bytes, schemas: dict, channels: dict) -> list[RawMessage]:
    """The messages of a chunk record's body. Message records are read with struct (mcap's record
    reader costs more than the JSON they carry); schema and channel records go through mcap."""
    data = memoryview(_inflate(body))
    out: list[RawMessage] = []
    pos, end = 0, len(data)
    while pos < end:
        if end - pos < 9:
            raise _Bad("chunk ends inside a record header")
        opcode, length = _RECORD_HEAD.unpack_from(data, pos)
        start, pos = pos + 9, pos + 9 + length
        if pos > end:
            raise _Bad("a record runs past the end of its chunk")
        if opcode == Opcode.MESSAGE:
            if length < _MESSAGE_HEAD.size:
                raise _Bad("a message record is too short")
            channel, sequence, log_time, _publish = _MESSAGE_HEAD.unpack_from(data, start)
            if channel not in channels:
                raise _Bad(f"message on unknown channel {channel}")
            out.append(RawMessage(channel, log_time, sequence, bytes(data[start + _MESSAGE_HEAD.size:pos])))
        elif opcode == Opcode.SCHEMA:
            record = _parse(Schema, bytes(data[start:pos]))
            schemas[record.id] = record
        elif opcode == Opcode.CHANNEL:
            record = _parse(Channel, bytes(data[start:pos]))
            channels[record.id] = record
    return out


def _read_record(f: IO[bytes], offset: int, length: int, opcode: int, size: int) -> bytes:
    if offset + length > size or length < 9:
        raise _Bad("index points outside the file")
    f.seek(offset)
    head = f.read(9)
    found, body_len = struct.unpack("<BQ", head)
    if found != opcode or body_len != length - 9:
        raise _Bad(f"index points at opcode {found:#x}, not {opcode:#x}")
    return f.read(body_len)


def read_chunk(f: IO[bytes], layout: Layout, ref: ChunkRef) -> list[RawMessage]:
    """The messages of one chunk, CRC-checked."""
    try:
        body = _read_record(f, ref.offset, ref.length, Opcode.CHUNK, layout.size)
        return _chunk_messages(body, {}, dict(layout.channels))
    except (_Bad, *_PARSE_ERRORS) as exc:
        raise CorruptChunkError(layout.path, ref.offset, f"chunk fails its check ({exc})") from None


def _attachment(body: bytes) -> Attachment:
    record = _parse(Attachment, body)
    (crc,) = struct.unpack("<I", body[-4:])
    if crc and crc != zlib.crc32(memoryview(body)[:-4]):
        raise _Bad("attachment CRC mismatch")
    return record


def _attachment_parts(body: bytes) -> tuple[str, bytes]:
    """An attachment record's name and data, with struct (mcap's record reader costs more than the
    checks): log_time u64, create_time u64, name, media_type (u32-prefixed), data (u64-prefixed), crc u32."""
    (name_len,) = struct.unpack_from("<I", body, 16)
    name_end = 20 + name_len
    (media_len,) = struct.unpack_from("<I", body, name_end)
    data_at = name_end + 4 + media_len
    (data_len,) = struct.unpack_from("<Q", body, data_at)
    data_end = data_at + 8 + data_len
    if data_end + 4 != len(body):
        raise _Bad("Attachment record is mis-framed")
    (crc,) = struct.unpack_from("<I", body, data_end)
    if crc and crc != zlib.crc32(memoryview(body)[:data_end]):
        raise _Bad("attachment CRC mismatch")
    return body[20:name_end].decode("utf-8"), body[data_at + 8:data_end]


def read_image(f: IO[bytes], layout: Layout, digest: str) -> bytes:
    """One stored image, CRC- and hash-checked."""
    ref = layout.images[digest]
    try:
        name, data = _attachment_parts(_read_record(f, ref.offset, ref.length, Opcode.ATTACHMENT, layout.size))
    except (_Bad, *_PARSE_ERRORS) as exc:
        raise CorruptImageError(layout.path, ref.offset, f"image {digest[:12]} fails its check ({exc})") from None
    if name != digest or hashlib.sha256(data).hexdigest() != digest:
        raise CorruptImageError(layout.path, ref.offset, f"image {digest[:12]} no longer hashes to its name")
    return data


def _read_metadata(f: IO[bytes], path: str, size: int, offset: int, length: int, name: str) -> dict[str, str]:
    try:
        return dict(_parse(Metadata, _read_record(f, offset, length, Opcode.METADATA, size)).metadata)
    except (_Bad, *_PARSE_ERRORS) as exc:
        raise CorruptTraceError(path, offset, f"metadata record {name!r} does not parse ({exc})") from None


def read_deferred(layout: Layout, name: str) -> dict[str, str] | None:
    """A deferred metadata record (a whole table), or None when the file has none of that name."""
    ref = layout.deferred.get(name)
    if ref is None:
        return None
    with open(layout.path, "rb") as f:
        return _read_metadata(f, layout.path, layout.size, ref[0], ref[1], name)


_SUMMARY_TYPES = {Opcode.SCHEMA: Schema, Opcode.CHANNEL: Channel, Opcode.CHUNK_INDEX: ChunkIndex,
                  Opcode.ATTACHMENT_INDEX: AttachmentIndex, Opcode.METADATA_INDEX: MetadataIndex,
                  Opcode.STATISTICS: Statistics, Opcode.SUMMARY_OFFSET: SummaryOffset}


def _read_index(f: IO[bytes], path: str, size: int, data_start: int, header: Header) -> Layout:
    """The layout from the summary; raises _Bad (with what is wrong) when it cannot be trusted."""
    if size < data_start + _FOOTER_LEN + 8:
        raise _Bad("the file ends before a footer")
    f.seek(size - 8)
    if f.read(8) != MAGIC:
        raise _Bad("the file does not end with the MCAP magic")
    f.seek(size - 8 - _FOOTER_LEN)
    foot = f.read(_FOOTER_LEN)
    opcode, length, start, _offsets, crc = struct.unpack("<BQQQI", foot)
    footer_at = size - 8 - _FOOTER_LEN
    if opcode != Opcode.FOOTER or length != 20 or not data_start <= start <= footer_at:
        raise _Bad("the footer is damaged")
    f.seek(start)
    summary = f.read(footer_at - start)
    if crc and crc != zlib.crc32(foot[:25], zlib.crc32(summary)):
        raise _Bad("the summary fails its CRC")
    records: dict[type, list] = {t: [] for t in _SUMMARY_TYPES.values()}
    chunks: list[ChunkRef] = []
    images: dict[str, ImageRef] = {}
    pos = 0
    while pos < len(summary):
        op, n = struct.unpack_from("<BQ", summary, pos)
        if op not in _SUMMARY_TYPES or pos + 9 + n > len(summary):
            raise _Bad("the summary is mis-framed")
        if op == Opcode.ATTACHMENT_INDEX:  # one per image: parsed with struct, mcap's reader costs more
            name, ref = _attachment_index(summary, pos + 9, pos + 9 + n)
            images[name] = ref
        elif op == Opcode.CHUNK_INDEX:
            chunks.append(_chunk_index(summary, pos + 9, pos + 9 + n))
        else:
            cls = _SUMMARY_TYPES[op]
            records[cls].append(_parse(cls, summary[pos + 9:pos + 9 + n]))
        pos += 9 + n
    metadata, deferred = {}, {}
    for idx in records[MetadataIndex]:
        if idx.name.startswith(TABLE_PREFIX):
            deferred[idx.name] = (idx.offset, idx.length)
        else:
            metadata[idx.name] = _read_metadata(f, path, size, idx.offset, idx.length, idx.name)
    return Layout(path=path, size=size, profile=header.profile, library=header.library,
                  schemas={s.id: s for s in records[Schema]}, channels={c.id: c for c in records[Channel]},
                  chunks=tuple(sorted(chunks)), images=images, metadata=metadata, deferred=deferred,
                  messages=None, damage=None)


_ATTACHMENT_INDEX_HEAD = struct.Struct("<QQQQQI")  # offset, length, log time, create time, data size, name length
_CHUNK_INDEX_HEAD = struct.Struct("<QQQQI")  # start time, end time, chunk offset, chunk length, index map bytes


def _attachment_index(buf: bytes, start: int, end: int) -> tuple[str, ImageRef]:
    offset, length, log_time, _create, data_size, name_len = _ATTACHMENT_INDEX_HEAD.unpack_from(buf, start)
    at = start + _ATTACHMENT_INDEX_HEAD.size
    name = buf[at:at + name_len].decode("utf-8")
    at += name_len
    (media_len,) = struct.unpack_from("<I", buf, at)
    media_type = buf[at + 4:at + 4 + media_len].decode("utf-8")
    if at + 4 + media_len != end:
        raise _Bad("AttachmentIndex record is mis-framed")
    return name, ImageRef(offset, length, data_size, media_type, log_time)


def _chunk_index(buf: bytes, start: int, end: int) -> ChunkRef:
    """The chunk's place and the channels it holds (the keys of its message index offsets)."""
    _start_time, _end_time, offset, length, map_len = _CHUNK_INDEX_HEAD.unpack_from(buf, start)
    at = start + _CHUNK_INDEX_HEAD.size
    if map_len % 10 or at + map_len > end:
        raise _Bad("ChunkIndex record is mis-framed")
    channels = frozenset(struct.unpack_from("<H", buf, at + i)[0] for i in range(0, map_len, 10))
    at += map_len + 8  # the message index length follows the map
    (comp_len,) = struct.unpack_from("<I", buf, at)
    if at + 4 + comp_len + 16 != end:  # the compression name, then compressed and uncompressed sizes
        raise _Bad("ChunkIndex record is mis-framed")
    return ChunkRef(offset, length, channels)


def _scan(f: IO[bytes], path: str, size: int, data_start: int, header: Header, why: str) -> Layout:
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    chunks: list[ChunkRef] = []
    images: dict[str, ImageRef] = {}
    metadata: dict[str, dict[str, str]] = {}
    messages: list[RawMessage] = []
    pos, damage = data_start, None
    while damage is None:
        f.seek(pos)
        head = f.read(9)
        if len(head) < 9:
            damage = Damage("truncated", pos, size - pos, why or "the file ends early", False)
            break
        opcode, length = struct.unpack("<BQ", head)
        if opcode not in (Opcode.CHUNK, Opcode.ATTACHMENT, Opcode.METADATA, Opcode.MESSAGE_INDEX,
                          Opcode.DATA_END, Opcode.SCHEMA, Opcode.CHANNEL, Opcode.MESSAGE):
            damage = Damage("corrupt", pos, size - pos, f"unexpected record opcode {opcode:#x}", False)
            break
        if pos + 9 + length > size:
            damage = Damage("truncated", pos, size - pos, why or "the file ends early", False)
            break
        body = f.read(length)
        try:
            if opcode == Opcode.CHUNK:
                found = _chunk_messages(body, schemas, channels)
                messages.extend(found)
                chunks.append(ChunkRef(pos, 9 + length, frozenset(m.channel for m in found)))
            elif opcode == Opcode.ATTACHMENT:
                att = _attachment(body)
                images.setdefault(att.name, ImageRef(pos, 9 + length, len(att.data), att.media_type, att.log_time))
            elif opcode == Opcode.METADATA:
                meta = _parse(Metadata, body)
                if not meta.name.startswith(TABLE_PREFIX):  # a damaged file's tables are never used
                    metadata[meta.name] = dict(meta.metadata)
            elif opcode == Opcode.MESSAGE_INDEX:
                _parse(MessageIndex, body)
            elif opcode == Opcode.SCHEMA:
                schema = _parse(Schema, body)
                schemas[schema.id] = schema
            elif opcode == Opcode.CHANNEL:
                channel = _parse(Channel, body)
                channels[channel.id] = channel
            elif opcode == Opcode.MESSAGE:
                m = _parse(Message, body, length)
                if m.channel_id not in channels:
                    raise _Bad(f"message on unknown channel {m.channel_id}")
                messages.append(RawMessage(m.channel_id, m.log_time, m.sequence, m.data))
            elif why:  # DATA_END: every record of the data section was read, the index was not usable
                damage = Damage("summary", pos + 9 + length, size - pos - 9 - length, why, True)
            else:  # DATA_END of a scan that was asked for
                break
        except (_Bad, *_PARSE_ERRORS) as exc:
            kind = {Opcode.CHUNK: "chunk", Opcode.ATTACHMENT: "image"}.get(opcode, "record")
            damage = Damage("corrupt", pos, size - pos, f"{kind} fails its check: {exc}", False)
            break
        pos += 9 + length
    return Layout(path=path, size=size, profile=header.profile, library=header.library, schemas=schemas,
                  channels=channels, chunks=tuple(chunks), images=images, metadata=metadata, deferred={},
                  messages=tuple(messages), damage=damage)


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
            return _scan(f, name, size, data_start, header, "")
        try:
            return _read_index(f, name, size, data_start, header)
        except (_Bad, *_PARSE_ERRORS) as exc:
            return _scan(f, name, size, data_start, header, str(exc))


def decode_json(data: bytes) -> dict:
    """A message's JSON object (raises ValueError for anything else).

    The standard library, not orjson: orjson reads an integer beyond 64 bits as a float, silently,
    and no cheap check of the text finds one (a regex over the prompts costs more than orjson saves).
    """
    value = json.loads(data)
    if not isinstance(value, dict):
        raise ValueError("message is not a JSON object")
    return value
