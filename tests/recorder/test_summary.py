"""recorder._summary parses a summary section into the records the mcap library's own reader gives, and
refuses damage."""

from __future__ import annotations

import io
import struct
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from mcap.data_stream import RecordBuilder
from mcap.records import (AttachmentIndex, Channel, ChunkIndex, Footer, MetadataIndex, Schema, Statistics,
                          SummaryOffset)
from mcap.stream_reader import StreamReader
from mcap.summary import Summary

from recorder._layout import MAGIC, PARSE_ERRORS
from recorder._summary import parse_summary

SAMPLES = sorted((Path(__file__).parents[2] / "sample_runs").glob("*.mcap"))
FOOTER = struct.pack("<BQQQI", 0x02, 20, 0, 0, 0)


def _library(raw: bytes) -> Summary:
    """The summary as the library's stream reader reads it (the loop the reader used before)."""
    out = Summary()
    for record in StreamReader(io.BytesIO(raw + FOOTER + MAGIC), skip_magic=True).records:
        if isinstance(record, Schema):
            out.schemas[record.id] = record
        elif isinstance(record, Channel):
            out.channels[record.id] = record
        elif isinstance(record, ChunkIndex):
            out.chunk_indexes.append(record)
        elif isinstance(record, AttachmentIndex):
            out.attachment_indexes.append(record)
        elif isinstance(record, MetadataIndex):
            out.metadata_indexes.append(record)
        elif isinstance(record, Statistics):
            out.statistics = record
    return out


def _same(a: Summary, b: Summary) -> None:
    assert a.schemas == b.schemas and a.channels == b.channels and a.statistics == b.statistics
    assert a.chunk_indexes == b.chunk_indexes
    assert a.attachment_indexes == b.attachment_indexes and a.metadata_indexes == b.metadata_indexes


def _summary_bytes(path: Path) -> bytes:
    data = path.read_bytes()
    footer = struct.unpack_from("<QQI", data, len(data) - 8 - 20)
    return data[footer[0]:len(data) - 8 - 29]


@pytest.mark.parametrize("path", SAMPLES, ids=[p.stem for p in SAMPLES])
def test_every_sample_runs_summary_parses_as_the_library_reads_it(path):
    raw = _summary_bytes(path)
    mine = parse_summary(raw)
    _same(mine, _library(raw))
    assert mine.attachment_indexes and mine.chunk_indexes and mine.metadata_indexes and mine.statistics


def _encoded(record) -> bytes:
    builder = RecordBuilder()
    record.write(builder)
    return builder.end()


def _with_tail(encoded: bytes, tail: bytes) -> bytes:
    """A newer writer's record: the same fields, then bytes this reader does not know."""
    opcode, length = struct.unpack_from("<BQ", encoded)
    return struct.pack("<BQ", opcode, length + len(tail)) + encoded[9:] + tail


names = st.text(max_size=12)
u64, u16 = st.integers(0, 2**64 - 1), st.integers(0, 2**16 - 1)
records = st.one_of(
    st.builds(ChunkIndex, message_start_time=u64, message_end_time=u64, chunk_start_offset=u64, chunk_length=u64,
              message_index_offsets=st.dictionaries(u16, u64, max_size=4), message_index_length=u64,
              compression=st.sampled_from(["zstd", "", "lz4"]), compressed_size=u64, uncompressed_size=u64),
    st.builds(AttachmentIndex, offset=u64, length=u64, log_time=u64, create_time=u64, data_size=u64, name=names,
              media_type=names),
    st.builds(MetadataIndex, offset=u64, length=u64, name=names),
    st.builds(Schema, id=u16, name=names, encoding=names, data=st.binary(max_size=16)),
    st.builds(Channel, id=u16, schema_id=u16, topic=names, message_encoding=names,
              metadata=st.dictionaries(names, names, max_size=2)),
    st.builds(Statistics, message_count=u64, schema_count=u16, channel_count=st.integers(0, 2**32 - 1),
              attachment_count=st.integers(0, 2**32 - 1), metadata_count=st.integers(0, 2**32 - 1),
              chunk_count=st.integers(0, 2**32 - 1), message_start_time=u64, message_end_time=u64,
              channel_message_counts=st.dictionaries(u16, u64, max_size=3)),
    st.builds(SummaryOffset, group_opcode=st.integers(0, 255), group_start=u64, group_length=u64),  # known, not used
)
unknown = st.builds(lambda op, body: struct.pack("<BQ", op, len(body)) + body,
                    st.sampled_from([0x7F, 0x80, 0xFF]), st.binary(max_size=20))
entries = st.lists(st.one_of(st.tuples(records, st.binary(max_size=6)).map(lambda r: _with_tail(_encoded(r[0]), r[1])),
                             unknown), max_size=12)


@settings(max_examples=200, deadline=None)
@given(entries)
def test_any_summary_parses_as_the_library_reads_it(parts):
    raw = b"".join(parts)
    _same(parse_summary(raw), _library(raw))


def test_the_index_records_are_the_librarys_own_values():
    chunk = ChunkIndex(message_start_time=1, message_end_time=2, chunk_start_offset=3, chunk_length=4,
                       message_index_offsets={7: 8, 9: 10}, message_index_length=11, compression="zstd",
                       compressed_size=12, uncompressed_size=13)
    image = AttachmentIndex(offset=1, length=2, log_time=3, create_time=4, data_size=5, name="ab12", media_type="image/png")
    meta = MetadataIndex(offset=6, length=7, name="alpha_trace.table.nodes")
    summary = parse_summary(_encoded(chunk) + _encoded(image) + _encoded(meta))
    assert summary.chunk_indexes == [chunk] and summary.attachment_indexes == [image]
    assert summary.metadata_indexes == [meta] and summary.statistics is None and not summary.schemas


GOOD = (_encoded(AttachmentIndex(offset=1, length=2, log_time=3, create_time=4, data_size=5, name="n", media_type="m"))
        + _encoded(MetadataIndex(offset=6, length=7, name="meta")))


@pytest.mark.parametrize("cut", [1, 4, 9, 12, len(GOOD) - 30])
def test_a_truncated_summary_raises_a_parse_error(cut):
    with pytest.raises(PARSE_ERRORS):
        parse_summary(GOOD[:-cut])


def test_a_string_longer_than_its_record_is_refused():
    body = struct.pack("<QQ", 1, 2) + struct.pack("<I", 50) + b"short"
    with pytest.raises(ValueError, match="runs past its record's end"):
        parse_summary(struct.pack("<BQ", 0x0D, len(body)) + body)


def test_a_chunk_index_whose_offsets_do_not_fit_is_refused():
    body = struct.pack("<QQQQI", 0, 1, 2, 3, 15) + b"\0" * 15 + struct.pack("<Q", 0) + struct.pack("<I", 0)
    with pytest.raises(ValueError, match="do not fit its record"):
        parse_summary(struct.pack("<BQ", 0x08, len(body) + 16) + body + b"\0" * 16)


def test_text_that_is_not_utf8_is_refused():
    body = struct.pack("<QQ", 1, 2) + struct.pack("<I", 2) + b"\xff\xfe"
    with pytest.raises(UnicodeDecodeError):
        parse_summary(struct.pack("<BQ", 0x0D, len(body)) + body)


def test_a_footer_inside_the_summary_is_stepped_over_like_any_record_not_used():
    assert parse_summary(FOOTER + GOOD).metadata_indexes == [MetadataIndex(offset=6, length=7, name="meta")]
    assert Footer  # the footer is read apart, from the file's end (recorder._indexed)
