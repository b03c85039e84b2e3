"""Salvage: a damaged trace file scanned record by record from its header, by hand.

The mcap library reads a file through its summary; a file cut by a crash has none, and one with a
damaged summary has none worth trusting. The scan reads the data section in order and keeps every
record up to the first one that is incomplete, mis-framed or fails its check, so what it returns is
always a prefix of what was written. As the MCAP specification asks, records of unknown kinds are
skipped (in the data section and inside chunks) and bytes a known record has beyond the fields
this code knows are ignored.
"""

from __future__ import annotations

import struct
import zlib
from typing import IO

import zstandard
from mcap.opcode import Opcode
from mcap.records import Attachment, Channel, Header, Message, MessageIndex, Metadata, Schema

from recorder._framing import MESSAGE_HEAD, RECORD_HEAD, records
from recorder._layout import PARSE_ERRORS, ChunkRef, Damage, ImageRef, Layout, RawMessage, Unusable, parse
from recorder.well_known import TABLE_PREFIX

__all__ = ["scan"]

_MAX_CHUNK = 1 << 31  # refuse to inflate a chunk that claims more than 2 GiB
_CHUNK_HEAD = struct.Struct("<QQQII")  # start time, end time, uncompressed size, CRC, compression length


def _inflate(body: bytes) -> bytes:
    """A chunk record's records as bytes, length- and CRC-checked."""
    if len(body) < _CHUNK_HEAD.size:
        raise Unusable("chunk record is too short")
    _start, _end, size, crc, name_len = _CHUNK_HEAD.unpack_from(body, 0)
    pos = _CHUNK_HEAD.size + name_len
    if pos + 8 > len(body):
        raise Unusable("Chunk record is mis-framed")
    compression = bytes(body[_CHUNK_HEAD.size:pos]).decode("utf-8", "replace")
    (records_len,) = struct.unpack_from("<Q", body, pos)
    if pos + 8 + records_len > len(body):
        raise Unusable("Chunk record is mis-framed")
    records = body[pos + 8:pos + 8 + records_len]  # a newer writer's fields after the records are ignored
    if size > _MAX_CHUNK:
        raise Unusable(f"chunk claims {size} uncompressed bytes")
    if compression == "zstd":
        data = zstandard.ZstdDecompressor().decompressobj().decompress(records)  # not thread-safe to share
    elif compression == "":
        data = bytes(records)
    else:
        raise Unusable(f"chunk compression {compression!r} is not supported")
    if len(data) != size:
        raise Unusable(f"chunk inflates to {len(data)} bytes, not {size}")
    if crc and zlib.crc32(data) != crc:
        raise Unusable("chunk CRC mismatch")
    return data


def _chunk_messages(body: bytes, schemas: dict, channels: dict) -> list[RawMessage]:
    """The messages of a chunk record's body; schema and channel records update ``schemas`` and ``channels``."""
    data = memoryview(_inflate(body))
    out: list[RawMessage] = []
    for opcode, start, end in records(data, "the chunk"):  # a ValueError from the framing: the chunk fails
        if opcode == Opcode.MESSAGE:
            if end - start < MESSAGE_HEAD.size:
                raise Unusable("a message record is too short")
            channel, sequence, log_time, _publish = MESSAGE_HEAD.unpack_from(data, start)
            if channel not in channels:
                raise Unusable(f"message on unknown channel {channel}")
            out.append(RawMessage(channel, log_time, sequence, bytes(data[start + MESSAGE_HEAD.size:end])))
        elif opcode == Opcode.SCHEMA:
            record = parse(Schema, bytes(data[start:end]))
            schemas[record.id] = record
        elif opcode == Opcode.CHANNEL:
            record = parse(Channel, bytes(data[start:end]))
            channels[record.id] = record
    return out


def _attachment(body: bytes) -> Attachment:
    """An attachment record, CRC-checked (the CRC follows the data; a newer writer's fields after it are ignored)."""
    record = parse(Attachment, body)
    crc_at = 16 + 4 + len(record.name.encode()) + 4 + len(record.media_type.encode()) + 8 + len(record.data)
    (crc,) = struct.unpack_from("<I", body, crc_at)
    if crc and crc != zlib.crc32(memoryview(body)[:crc_at]):
        raise Unusable("attachment CRC mismatch")
    return record


_DATA_KINDS = frozenset({Opcode.CHUNK, Opcode.ATTACHMENT, Opcode.METADATA, Opcode.MESSAGE_INDEX, Opcode.DATA_END,
                         Opcode.SCHEMA, Opcode.CHANNEL, Opcode.MESSAGE})
_SUMMARY_KINDS = frozenset({Opcode.HEADER, Opcode.FOOTER, Opcode.CHUNK_INDEX, Opcode.ATTACHMENT_INDEX,
                            Opcode.METADATA_INDEX, Opcode.STATISTICS, Opcode.SUMMARY_OFFSET})


def scan(f: IO[bytes], path: str, size: int, data_start: int, header: Header, why: str) -> Layout:
    """The layout from a scan of the data section; ``why`` says why the summary was not used ("" when
    the scan was asked for)."""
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
        opcode, length = RECORD_HEAD.unpack(head)
        if opcode in _SUMMARY_KINDS:  # known, but never in a data section: the framing is lost
            damage = Damage("corrupt", pos, size - pos, f"unexpected record opcode {opcode:#x}", False)
            break
        if pos + 9 + length > size:
            damage = Damage("truncated", pos, size - pos, why or "the file ends early", False)
            break
        body = f.read(length) if opcode in _DATA_KINDS else b""  # a record of an unknown kind is skipped
        try:
            if opcode == Opcode.CHUNK:
                found = _chunk_messages(body, schemas, channels)
                messages.extend(found)
                chunks.append(ChunkRef(pos, 9 + length, frozenset(m.channel for m in found)))
            elif opcode == Opcode.ATTACHMENT:
                att = _attachment(body)
                images.setdefault(att.name, ImageRef(pos, 9 + length, len(att.data), att.media_type, att.log_time))
            elif opcode == Opcode.METADATA:
                meta = parse(Metadata, body)
                if not meta.name.startswith(TABLE_PREFIX):  # a damaged file's tables are never used
                    metadata[meta.name] = dict(meta.metadata)
            elif opcode == Opcode.MESSAGE_INDEX:
                parse(MessageIndex, body)
            elif opcode == Opcode.SCHEMA:
                schema = parse(Schema, body)
                schemas[schema.id] = schema
            elif opcode == Opcode.CHANNEL:
                channel = parse(Channel, body)
                channels[channel.id] = channel
            elif opcode == Opcode.MESSAGE:
                m = parse(Message, body, length)
                if m.channel_id not in channels:
                    raise Unusable(f"message on unknown channel {m.channel_id}")
                messages.append(RawMessage(m.channel_id, m.log_time, m.sequence, m.data))
            elif opcode == Opcode.DATA_END:
                if why:  # every record of the data section was read, the index was not usable
                    damage = Damage("summary", pos + 9 + length, size - pos - 9 - length, why, True)
                break
        except (Unusable, *PARSE_ERRORS) as exc:
            kind = {Opcode.CHUNK: "chunk", Opcode.ATTACHMENT: "image"}.get(opcode, "record")
            damage = Damage("corrupt", pos, size - pos, f"{kind} fails its check: {exc}", False)
            break
        pos += 9 + length
    return Layout(path=path, size=size, profile=header.profile, library=header.library, schemas=schemas,
                  channels=channels, chunks=tuple(chunks), images=images, metadata=metadata, deferred={},
                  messages=tuple(messages), damage=damage)
