"""The messages of one chunk, parsed from its records as the MCAP specification lays them out
(recorder._framing). Records of any other kind (schemas, channels, kinds this reader does not know)
are stepped over by their length, as the specification asks. The mcap library's ``breakup_chunk``
makes an object of every record through a stream reader; reading an export's 37 MB of prompts
spent most of its parsing time there. Compressions other than zstd and none go through the library.
"""

from __future__ import annotations

import zlib

import zstandard
from mcap.opcode import Opcode
from mcap.records import Chunk, Message
from mcap.stream_reader import CRCValidationError, breakup_chunk

from recorder._framing import MESSAGE_HEAD, records

__all__ = ["chunk_messages", "ChunkMessage"]

ChunkMessage = tuple[int, int, int, bytes]  # channel id, sequence, log time, data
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
    message = MESSAGE_HEAD.unpack_from
    for opcode, start, end in records(data, "the chunk"):
        if opcode == _MESSAGE_OP:
            if end - start < MESSAGE_HEAD.size:
                raise ValueError(f"a message record at byte {start - 9} of the chunk is {end - start} bytes long")
            channel, sequence, log_time, _ = message(data, start)
            out.append((channel, sequence, log_time, data[start + MESSAGE_HEAD.size:end]))
    return out
