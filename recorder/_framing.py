"""The framing every MCAP record shares, walked over a buffer of records (a chunk's, the summary's).

A record is an opcode (u8) and a length (u64), then that many bytes; a Message record's body is a
channel id (u16), a sequence (u32), a log time and a publish time (u64 each), then its data. All
little-endian. Callers step over the kinds they do not use, as the MCAP specification asks.
"""

from __future__ import annotations

import struct
from collections.abc import Iterator

__all__ = ["records", "RECORD_HEAD", "MESSAGE_HEAD"]

RECORD_HEAD = struct.Struct("<BQ")  # opcode, length
MESSAGE_HEAD = struct.Struct("<HIQQ")  # channel id, sequence, log time, publish time


def records(data: bytes | memoryview, what: str) -> Iterator[tuple[int, int, int]]:
    """(opcode, body start, body end) of each record in ``data``, in order.

    Raises:
        ValueError: ``data`` ends inside a record's header or body (``what`` names the buffer in the message).
    """
    pos, size, head = 0, len(data), RECORD_HEAD.unpack_from
    while pos < size:
        if size - pos < 9:
            raise ValueError(f"{what} ends inside a record header, at byte {pos}")
        opcode, length = head(data, pos)
        start = pos + 9
        pos = start + length
        if pos > size:
            raise ValueError(f"a record at byte {start - 9} runs past the end of {what}")
        yield opcode, start, pos
