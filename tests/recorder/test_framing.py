"""recorder._framing walks a buffer of MCAP records by their opcode and length, and refuses a cut one."""

from __future__ import annotations

import struct

import pytest

from recorder._framing import records


def _record(opcode: int, body: bytes) -> bytes:
    return struct.pack("<BQ", opcode, len(body)) + body


def test_each_record_is_given_by_its_opcode_and_body_span():
    data = _record(0x05, b"abc") + _record(0x7F, b"") + _record(0x03, b"xy")
    assert [(op, data[a:b]) for op, a, b in records(data, "the chunk")] == [(0x05, b"abc"), (0x7F, b""),
                                                                           (0x03, b"xy")]
    assert list(records(b"", "the chunk")) == []
    assert [(op, bytes(memoryview(data)[a:b])) for op, a, b in records(memoryview(data), "x")][0] == (0x05, b"abc")


def test_a_buffer_cut_inside_a_header_or_a_body_is_refused_after_the_whole_records():
    data = _record(0x05, b"abc") + _record(0x03, b"xyz")
    seen = []
    with pytest.raises(ValueError, match="the summary ends inside a record header, at byte 12"):
        for op, _a, _b in records(data[:16], "the summary"):
            seen.append(op)
    assert seen == [0x05]
    with pytest.raises(ValueError, match="a record at byte 12 runs past the end of the chunk"):
        list(records(data[:-1], "the chunk"))
