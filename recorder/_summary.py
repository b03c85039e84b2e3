"""A trace's summary section parsed from its records as the MCAP specification lays them out.

The summary holds one index record per chunk, per image and per metadata record, so a trace of
990 screenshots has about 1,000 records there; the library's stream reader builds each field by
field through a file-like stream, which was most of opening such a trace (about 12 ms of 13).
The three index kinds are unpacked here with ``struct``; schemas, channels and the statistics (a
handful) go through the library's own record parsers. Records of kinds this reader does not use,
or does not know, are stepped over by their length, and bytes a record has beyond the fields known
here (a newer writer's) are ignored, both as the specification asks. The records are the library's
own classes, gathered into its ``Summary``, as its reader would give them.
"""

from __future__ import annotations

import struct

from mcap.opcode import Opcode
from mcap.records import AttachmentIndex, Channel, ChunkIndex, MetadataIndex, Schema, Statistics
from mcap.summary import Summary

from recorder._framing import records
from recorder._layout import parse

__all__ = ["parse_summary"]

_CHUNK_INDEX = struct.Struct("<QQQQI")  # message start/end time, chunk start offset, chunk length, offsets' bytes
_CHANNEL_OFFSET = struct.Struct("<HQ")
_U32, _U64, _U64_PAIR = struct.Struct("<I"), struct.Struct("<Q"), struct.Struct("<QQ")
_ATTACHMENT_INDEX = struct.Struct("<QQQQQ")  # offset, length, log time, create time, data size
_METADATA_INDEX = struct.Struct("<QQ")  # offset, length
_BY_LIBRARY = {int(Opcode.SCHEMA): Schema, int(Opcode.CHANNEL): Channel, int(Opcode.STATISTICS): Statistics}
_CHUNK_INDEX_OP, _ATTACHMENT_INDEX_OP, _METADATA_INDEX_OP = (int(Opcode.CHUNK_INDEX), int(Opcode.ATTACHMENT_INDEX),
                                                             int(Opcode.METADATA_INDEX))


def _string(body: bytes, pos: int) -> tuple[str, int]:
    (n,) = _U32.unpack_from(body, pos)
    pos += 4
    if pos + n > len(body):
        raise ValueError(f"a string of {n} bytes runs past its record's end")
    return str(body[pos:pos + n], "utf-8"), pos + n


def _chunk_index(body: bytes) -> ChunkIndex:
    start, end, offset, length, offsets_len = _CHUNK_INDEX.unpack_from(body, 0)
    pos = _CHUNK_INDEX.size
    stop = pos + offsets_len
    if offsets_len % _CHANNEL_OFFSET.size or stop > len(body):
        raise ValueError(f"a chunk index's message index offsets ({offsets_len} bytes) do not fit its record")
    offsets = {}
    while pos < stop:
        channel, at = _CHANNEL_OFFSET.unpack_from(body, pos)
        offsets[channel] = at
        pos += _CHANNEL_OFFSET.size
    (index_length,) = _U64.unpack_from(body, pos)
    compression, pos = _string(body, pos + 8)
    compressed, uncompressed = _U64_PAIR.unpack_from(body, pos)
    return ChunkIndex(message_start_time=start, message_end_time=end, chunk_start_offset=offset, chunk_length=length,
                      message_index_offsets=offsets, message_index_length=index_length, compression=compression,
                      compressed_size=compressed, uncompressed_size=uncompressed)


def _attachment_index(body: bytes) -> AttachmentIndex:
    offset, length, log_time, create_time, data_size = _ATTACHMENT_INDEX.unpack_from(body, 0)
    name, pos = _string(body, _ATTACHMENT_INDEX.size)
    media_type, _ = _string(body, pos)
    return AttachmentIndex(offset=offset, length=length, log_time=log_time, create_time=create_time,
                           data_size=data_size, name=name, media_type=media_type)


def _metadata_index(body: bytes) -> MetadataIndex:
    offset, length = _METADATA_INDEX.unpack_from(body, 0)
    return MetadataIndex(offset=offset, length=length, name=_string(body, _METADATA_INDEX.size)[0])


def parse_summary(raw: bytes) -> Summary:
    """The summary section's records (``raw``: from the summary's start up to the footer).

    Raises:
        ValueError, struct.error, UnicodeDecodeError or the library's errors: a summary that does not parse.
    """
    summary = Summary()
    chunks, images, metadata = summary.chunk_indexes, summary.attachment_indexes, summary.metadata_indexes
    for opcode, start, end in records(raw, "the summary"):
        if opcode == _ATTACHMENT_INDEX_OP:
            images.append(_attachment_index(raw[start:end]))
        elif opcode == _CHUNK_INDEX_OP:
            chunks.append(_chunk_index(raw[start:end]))
        elif opcode == _METADATA_INDEX_OP:
            metadata.append(_metadata_index(raw[start:end]))
        elif opcode in _BY_LIBRARY:
            record = parse(_BY_LIBRARY[opcode], raw[start:end])
            if isinstance(record, Schema):
                summary.schemas[record.id] = record
            elif isinstance(record, Channel):
                summary.channels[record.id] = record
            else:
                summary.statistics = record
    return summary
