"""recorder._chunks reads a chunk's messages as the mcap library's breakup_chunk does, and refuses damage."""

from __future__ import annotations

import struct
import zlib

import pytest
import zstandard
from mcap.records import Chunk, Message
from mcap.stream_reader import CRCValidationError, breakup_chunk

from recorder._chunks import chunk_messages
from recorder._layout import PARSE_ERRORS


def _record(opcode: int, body: bytes) -> bytes:
    return struct.pack("<BQ", opcode, len(body)) + body


def _message(channel: int, sequence: int, log_time: int, data: bytes) -> bytes:
    return _record(0x05, struct.pack("<HIQQ", channel, sequence, log_time, log_time + 1) + data)


def _schema() -> bytes:  # id, name, encoding, data (strings and bytes length-prefixed)
    return _record(0x03, struct.pack("<H", 1) + struct.pack("<I", 1) + b"s" + struct.pack("<I", 4) + b"json"
                   + struct.pack("<I", 2) + b"{}")


def _chunk(records: bytes, compression: str = "zstd", crc: int | None = None) -> Chunk:
    data = zstandard.compress(records) if compression == "zstd" else records
    return Chunk(message_start_time=0, message_end_time=99, uncompressed_size=len(records),
                 uncompressed_crc=zlib.crc32(records) if crc is None else crc, compression=compression, data=data)


RECORDS = (_message(1, 0, 5, b'{"a": 1}') + _schema() + _record(0x7F, b"a record of a kind not yet known")
           + _message(2, 1, 3, b"") + _record(0x80, b"") + _message(1, 7, 9, "é ✓".encode()))


def _library(chunk: Chunk) -> list[tuple[int, int, int, bytes]]:
    return [(m.channel_id, m.sequence, m.log_time, m.data) for m in breakup_chunk(chunk, validate_crc=True)
            if type(m) is Message]


@pytest.mark.parametrize("compression", ["zstd", ""])
def test_messages_as_the_library_reads_them_other_records_stepped_over(compression):
    chunk = _chunk(RECORDS, compression)
    assert chunk_messages(chunk) == _library(chunk) == [(1, 0, 5, b'{"a": 1}'), (2, 1, 3, b""),
                                                         (1, 7, 9, "é ✓".encode())]


def test_a_chunk_without_a_crc_is_read_and_a_wrong_crc_refused():
    assert len(chunk_messages(_chunk(RECORDS, crc=0))) == 3
    with pytest.raises(CRCValidationError):
        chunk_messages(_chunk(RECORDS, crc=zlib.crc32(RECORDS) ^ 1))


@pytest.mark.parametrize("cut", [1, 5, 9, 20, 31])
def test_a_truncated_chunk_raises_a_parse_error(cut):
    records = RECORDS[:-cut]
    with pytest.raises(PARSE_ERRORS):
        chunk_messages(_chunk(records, ""))


def test_a_message_record_too_short_for_its_fields_is_refused():
    with pytest.raises(ValueError, match="is 10 bytes long"):
        chunk_messages(_chunk(_record(0x05, b"\0" * 10), ""))


def test_lz4_and_compressions_this_reader_does_not_know_read_as_the_library_reads_them():
    import lz4.frame

    plain = _chunk(RECORDS, "")
    for compression, data in (("lz4", lz4.frame.compress(RECORDS)), ("brotli", RECORDS)):
        chunk = Chunk(message_start_time=0, message_end_time=99, uncompressed_size=len(RECORDS),
                      uncompressed_crc=plain.uncompressed_crc, compression=compression, data=data)
        assert chunk_messages(chunk) == _library(chunk) == chunk_messages(plain)
