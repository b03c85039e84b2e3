"""The recorder's fast paths equal their general paths, over generated input (hypothesis):
the writer's orjson encoding of LLMCalled, the redaction pre-scan, the tables stored on close, and
the reader's log-time order of chunked messages."""

from __future__ import annotations

import dataclasses
import hashlib
import json
import struct
import tempfile
from pathlib import Path

import pandas as pd
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st
from mcap.opcode import Opcode
from mcap.reader import SeekingReader
from mcap.writer import CompressionType, Writer

from alpha_trace.events import LLMCalled, to_dict
from recorder import CorruptChunkError, McapRecorder, Redactor, TraceReader, frames
from recorder._indexed import iter_messages, read_layout
from recorder._tables import FORMAT, TABLES, TableCollector, encode_table
from recorder.writer import _call_payload, encode_event
from tests.alpha_trace.test_reducer import max_backup_stream
from tests.recorder.strategies import json_values, llm_calls, strictly_equal
from tests.recorder.trace_factory import synthetic_run


# ---- the writer: orjson straight from the dataclass against to_dict + the standard encoder ----
@settings(max_examples=300, deadline=None)
@given(llm_calls)
def test_the_orjson_payload_is_the_general_encoders_value(call):
    fast = _call_payload(call)
    general = json.loads(encode_event(to_dict(call)))
    if fast is not None:  # None: the general path writes it (NaN, an int beyond 64 bits, a foreign type)
        assert strictly_equal(json.loads(fast), general)


def test_the_orjson_path_is_taken_for_ordinary_calls_and_refused_for_odd_ones():
    plain = LLMCalled(seq=3, iteration=1, key="k", purpose="plan", source="live", model="m", node="1", sample=0,
                      chunk_step=0, attempt=0, messages=({"role": "user", "content": "hi"},),
                      params={"temperature": 0.0}, response="click(1, 2)", usage={"prompt_tokens": 3},
                      latency_s=0.5, finish_reason="stop", error=None)
    assert _call_payload(plain) is not None
    for odd in ({"params": {"t": float("nan")}}, {"latency_s": float("inf")}, {"params": {"n": 2**70}},
                {"params": {1: "a non-string key"}}, {"usage": {"prompt_tokens": float("nan")}},
                {"messages": ({"role": "user", "content": [{"type": "image", "derived": {"x": float("inf")}}]},)}):
        assert _call_payload(dataclasses.replace(plain, **odd)) is None


# ---- redaction: the one scan of the JSON text never passes a value the walk would change ----
SECRETS = ("hunter22", 'hunter"22', "abcde\\", "sécret-ß", "Tab\there")
_pieces = st.sampled_from([
    "sk-", "abcdefghijklmnopqrstu", "Bearer ", "bearer", "Authorization", "authorization: ", "Proxy-Authorization=",
    "ghp_", "github_pat_", "xoxb-", "AKIA", "BBBBBBBBBBBBBBBB", "AIza", "hf_", "0123456789", "password", "passwd",
    "token", "_api_key", "api-key", "apikey", "secret", "client_secret", "x-api-key", "hunter22", "HUNTER22",
    'hunter"22', "abcde\\", "sécret-ß", "SÉCRET-ß", "Tab\there", "\u0130", "\u0131", "\u017f", "\u212a", "é", " ", ":",
    "=", '"', "'", "\\", "\\n", "\n", "\t", "n", "{", "}", ",", "x", "line"])
_texts = st.lists(_pieces, max_size=8).map("".join) | st.text(max_size=12).filter(lambda t: t.isprintable())
_values = st.recursive(_texts | st.integers() | st.none(),
                       lambda inner: st.lists(inner, max_size=4) | st.dictionaries(_texts, inner, max_size=4),
                       max_leaves=10)
_CLEAN: set[bytes] = set()  # what a recorder remembers of clean text, across examples


@settings(max_examples=600, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_values, st.booleans())
@example({"text": "Authorization:\nBearer abcdefghijklmnop"}, True)
@example({"password\n": "opensesame"}, True)
@example({"\u017fecret": "abcdefgh"}, True)
def test_the_pre_scan_never_skips_a_value_the_walk_would_change(value, remember):
    for redactor in (Redactor(secrets=SECRETS), Redactor(secrets=SECRETS, patterns=False)):
        payload = json.dumps(value, ensure_ascii=False, separators=(",", ":")).encode("utf-8")
        if redactor.leaves_unchanged(payload, _CLEAN if remember and redactor.patterns else None):
            assert redactor.value(value) == value


# ---- the tables stored on close against the tables built from the events ----
@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(min_value=0, max_value=6), st.integers(min_value=1, max_value=4), st.integers(0, 2**31),
       st.lists(json_values, max_size=2))
def test_the_stored_tables_are_the_tables_built_from_the_events(iterations, expansion, seed, extra):
    run = synthetic_run(iterations=iterations, expansion=expansion, seed=seed)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "run.mcap"
        with McapRecorder(path, redact=Redactor()) as rec:
            for digest, data in run.images.items():
                rec.put_image(digest, data)
            for event in run.events:
                rec.emit(event)
        reader = TraceReader(path)
        stored = {"nodes": reader.nodes(), "calls": reader.calls(), "iterations": reader.iterations()}
        assert set(reader._layout.deferred) == {f"alpha_trace.table.{n}" for n in TABLES}  # noqa: SLF001
        events = reader.events()
    built = {"nodes": frames.nodes_frame(events), "calls": frames.calls_frame(events),
             "iterations": frames.iterations_frame(events)}
    for name in TABLES:
        pd.testing.assert_frame_equal(stored[name], built[name])


# The tables as this code builds them for fixed event streams, per FORMAT. A change to how a table is
# built makes an older file's stored table wrong for this reader, unless FORMAT changes with it (the
# reader then builds the table from the events). So: a new digest here means FORMAT must be bumped.
BUILD_DIGESTS = {"1": "f290875e90e64fbf07b92c63b20b1135043433fcb7c686087dd7d95b199d152b"}


def _build_digest() -> str:
    digest = hashlib.sha256()
    for events in (synthetic_run(iterations=6, expansion=3, seed=11).events, max_backup_stream()):
        for name, rows in TableCollector().extend(events).rows().items():
            digest.update(name.encode() + json.dumps(encode_table(rows, TABLES[name])["crc32"]).encode())
    return digest.hexdigest()


def test_a_change_to_the_table_build_comes_with_a_new_format():
    assert FORMAT in BUILD_DIGESTS, f"record the build digest of FORMAT {FORMAT}: {_build_digest()}"
    assert _build_digest() == BUILD_DIGESTS[FORMAT], (
        f"recorder.frames builds the stored tables differently now ({_build_digest()}): bump "
        f"recorder._tables.FORMAT so older files build them from their events, and record the new digest here")


def test_the_format_check_sees_a_changed_build(monkeypatch):
    """The check can fail: a node table built one column differently gives another digest."""
    real = frames.node_table

    def changed(events):
        rows = real(events)
        for row in rows.values():
            row["n"] += 1
        return rows

    before = _build_digest()
    monkeypatch.setattr(frames, "node_table", changed)
    assert _build_digest() != before


def test_a_table_with_no_json_form_is_built_from_the_events(tmp_path):
    """A call whose latency is infinite (JSON has no infinity): the calls table is not stored, the file
    still closes whole, and the reader builds the table from the events."""
    run = synthetic_run(iterations=2, expansion=2, seed=3)
    first = next(i for i, e in enumerate(run.events) if isinstance(e, LLMCalled))
    run.events[first] = dataclasses.replace(run.events[first], latency_s=float("inf"))
    path = run.write(tmp_path / "run.mcap")
    reader = TraceReader(path)  # no warning: the file is whole
    assert set(reader._layout.deferred) == {"alpha_trace.table.nodes", "alpha_trace.table.iterations"}  # noqa: SLF001
    pd.testing.assert_frame_equal(reader.calls(), frames.calls_frame(reader.events()))
    assert reader.calls()["latency_s"].iloc[0] == float("inf")


# ---- the reader's order against the library's log-time merge ----
_TOPICS = ("/a", "/b", "/c")
# chunks of (channel, log time) messages: few times, so ties within and across chunks are common;
# times in any order within a chunk, chunks overlapping or not
_chunks = st.lists(st.lists(st.tuples(st.integers(0, 2), st.integers(0, 12)), max_size=6), max_size=7)


def _chunked_file(path: Path, chunks: list[list[tuple[int, int]]], compression: CompressionType) -> None:
    """An MCAP file with each list of messages in a chunk of its own, through the library's writer."""
    with open(path, "wb") as f:
        writer = Writer(f, chunk_size=1 << 30, compression=compression)
        writer.start(profile="", library="test")
        schema = writer.register_schema(name="s", encoding="jsonschema", data=b"{}")
        ids = [writer.register_channel(topic=t, message_encoding="json", schema_id=schema) for t in _TOPICS]
        seq = 0
        for chunk in chunks:
            for channel, t in chunk:
                writer.add_message(ids[channel], log_time=t, data=b"%d" % seq, publish_time=t, sequence=seq)
                seq += 1
            writer.flush()  # ends the chunk
        writer.finish()


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(_chunks, st.sets(st.sampled_from(_TOPICS), min_size=1), st.sampled_from([CompressionType.ZSTD, CompressionType.NONE, CompressionType.LZ4]))
@example([[(0, 5), (1, 5), (0, 3)], [(1, 5), (2, 4)], [(0, 5)]], {"/a", "/b", "/c"}, CompressionType.ZSTD)
@example([[(0, 1), (0, 2)], [(1, 2), (1, 3)], [(2, 3)]], {"/a", "/c"}, CompressionType.NONE)
def test_messages_come_in_the_order_of_the_librarys_log_time_merge(chunks, topics, compression):
    """Ties (the same log time) within a chunk go by place in it, across chunks by the chunk's offset."""
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "chunks.mcap"
        _chunked_file(path, chunks, compression)
        layout = read_layout(path)
        assert layout.damage is None
        with open(path, "rb") as f:
            ours = [tuple(m) for m in iter_messages(f, layout, topics)]
        with open(path, "rb") as f:
            merged = [(c.id, m.log_time, m.sequence, m.data)
                      for _s, c, m in SeekingReader(f).iter_messages(topics=sorted(topics), log_time_order=True)]
    assert ours == merged
    assert len(ours) == sum(_TOPICS[c] in topics for chunk in chunks for c, _t in chunk)


def test_a_chunk_index_whose_times_do_not_hold_its_messages_is_reported(tmp_path):
    """The order rests on each chunk's index giving its messages' first and last log times; an index
    that does not (summary CRC left out, so the summary is trusted) is a damaged trace, not a reordering."""
    path = tmp_path / "lying.mcap"
    _chunked_file(path, [[(0, 1), (0, 9)], [(0, 5)]], CompressionType.ZSTD)
    data = bytearray(path.read_bytes())
    footer = len(data) - 8 - 29
    summary_start = struct.unpack_from("<Q", data, footer + 9)[0]
    at = summary_start
    while data[at] != Opcode.CHUNK_INDEX:  # the first chunk index: its message_end_time says 4, not 9
        at += 9 + struct.unpack_from("<Q", data, at + 1)[0]
    struct.pack_into("<Q", data, at + 9 + 8, 4)
    struct.pack_into("<I", data, footer + 9 + 16, 0)  # no summary CRC
    path.write_bytes(bytes(data))
    layout = read_layout(path)
    assert layout.damage is None and layout.summary.chunk_indexes[0].message_end_time == 4
    with open(path, "rb") as f, pytest.raises(CorruptChunkError, match="outside the times its index gives"):
        list(iter_messages(f, layout, {"/a"}))
