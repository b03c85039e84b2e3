"""The messages of one chunk, parsed from its records as the MCAP specification lays them out.

A chunk's records are an opcode (u8) and a length (u64), then that many bytes; a Message record
is a channel id (u16), a sequence (u32), a log time and a publish time (u64 each), then its data.
All little-endian. Records of any other kind (schemas, channels, kinds this reader does not know)
are stepped over by their length, as the specification asks. The mcap library's ``breakup_chunk``
makes an object of every record through a stream reader; reading an export's 37 MB of prompts
spent most of its parsing time there. Compressions other than zstd and none go through the library.
"""

from __future__ import annotations

import struct
import zlib

import zstandard
from mcap.opcode import Opcode
from mcap.records import Chunk, Message
from mcap.stream_reader import CRCValidationError, breakup_chunk

__all__ = ["chunk_messages", "ChunkMessage"]

ChunkMessage = tuple[int, int, int, bytes]  # channel id, sequence, log time, data
_RECORD = struct.Struct("<BQ")
_MESSAGE = struct.Struct("<HIQQ")
_MESSAGE_OP = int(Opcode.MESSAGE)


def chunk_messages(chunk: Chunk) -> list[ChunkMessage]:
    """Every message of ``chunk``, in its order there, the chunk's CRC checked (when it has one).

    Raises:
        CRCValidationError (a ValueError), ValueError, struct.error or zstandard.ZstdError: a damaged chunk.
    """
    if chunk.compression == "zstd":
        data = zstandard.decompress(chunk.data, chunk.uncompressed_size)
    elif chunk.compression == "":
        data = chunk.data
    else:  # lz4, or a compression this reader does not know: the library decides
        return [(m.channel_id, m.sequence, m.log_time, m.data)
                for m in breakup_chunk(chunk, validate_crc=True) if type(m) is Message]
    if chunk.uncompressed_crc != 0 and zlib.crc32(data) != chunk.uncompressed_crc:
        raise CRCValidationError(expected=chunk.uncompressed_crc, actual=zlib.crc32(data), record=chunk)
    out: list[ChunkMessage] = []
    record, message, size, pos = _RECORD.unpack_from, _MESSAGE.unpack_from, len(data), 0
    while pos < size:
        opcode, length = record(data, pos)
        start = pos + 9
        pos = start + length
        if pos > size:
            raise ValueError(f"a record at byte {start - 9} of the chunk runs past its end")
        if opcode == _MESSAGE_OP:
            if length < 22:
                raise ValueError(f"a message record at byte {start - 9} of the chunk is {length} bytes long")
            channel, sequence, log_time, _ = message(data, start)
            out.append((channel, sequence, log_time, data[start + 22:pos]))
    return out
