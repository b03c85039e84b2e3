"""Images written without the library's copies, copied from another trace as stored, and not hashed twice."""

from __future__ import annotations

import hashlib
import io
import random
import struct
import zlib

import pytest
from mcap.reader import make_reader
from mcap.writer import Writer

import recorder.writer as writer_module
from alpha_trace.env import hashed_digest, sha256_hex
from recorder import CorruptImageError, ImageDigestError, McapRecorder, Redactor, StoredImage, TraceReader
from recorder._attachments import AttachmentAppender
from tests.recorder.trace_factory import png, sha


def _blob(seed: int, size: int = 100_000) -> bytes:
    """Bytes big enough for sha256_hex to remember (it keeps only blobs of 64 KiB and more)."""
    return random.Random(seed).randbytes(size)


def _records(path) -> dict[str, bytes]:
    """Each attachment's whole record (opcode to CRC), by name, at the offsets the summary gives."""
    data = path.read_bytes()
    with open(path, "rb") as f:
        summary = make_reader(f).get_summary()
    return {a.name: data[a.offset:a.offset + a.length] for a in summary.attachment_indexes}


def _crc_holds(record: bytes) -> bool:
    return struct.unpack("<I", record[-4:])[0] == zlib.crc32(record[9:-4])


def _write(path, images: dict[str, bytes]) -> None:
    with McapRecorder(path, redact=Redactor()) as rec:
        for digest, data in images.items():
            rec.put_image(digest, data, "image/png")


def test_images_written_whole_read_back_through_the_library_with_their_crc(tmp_path):
    images = {sha(b): b for b in (png(1), png(2, (300, 200)), b"x")}
    path = tmp_path / "t.mcap"
    _write(path, images)
    with open(path, "rb") as f:
        got = {a.name: (a.data, a.media_type) for a in make_reader(f).iter_attachments()}
    assert got == {d: (b, "image/png") for d, b in images.items()}
    records = _records(path)
    assert all(_crc_holds(r) for r in records.values())
    reader = TraceReader(path)
    assert all(reader.screenshot(d) == b for d, b in images.items())


def test_the_appender_declines_a_writer_that_keeps_a_data_crc():
    out = io.BytesIO()
    w = Writer(out, enable_data_crcs=True)
    w.start()
    at = out.tell()
    assert not AttachmentAppender(w, out).write("a" * 64, b"data", "image/png", log_time=1)
    assert out.tell() == at  # nothing written: the caller uses the library's add_attachment


@pytest.fixture
def source(tmp_path):
    images = {sha(b): b for b in (png(11), png(12, (200, 120)), png(13))}
    path = tmp_path / "source.mcap"
    _write(path, images)
    return path, images


def test_a_stored_image_is_copied_as_stored_without_being_read(source, tmp_path):
    path, images = source
    reader = TraceReader(path)
    handles = [reader.stored(d) for d in reader.screenshots]
    assert [len(h) for h in handles] == [len(images[h.digest]) for h in handles]
    copy = tmp_path / "copy.mcap"
    with McapRecorder(copy, redact=Redactor()) as rec:
        for h in handles:
            rec.put_image(h.digest, h)
    assert not any(h.loaded for h in handles)  # nothing read into Python, nothing hashed
    assert _records(copy) == _records(path)  # each record as stored, times and CRC included
    again = TraceReader(copy)
    assert {d: again.screenshot(d) for d in again.screenshots} == images
    assert bytes(handles[0]) == images[handles[0].digest] and handles[0].loaded


def test_a_stored_image_filed_under_another_digest_is_refused(source, tmp_path):
    path, _ = source
    reader = TraceReader(path)
    one, other = reader.screenshots[:2]
    with McapRecorder(tmp_path / "copy.mcap", redact=Redactor()) as rec, pytest.raises(ImageDigestError) as info:
        rec.put_image(other, reader.stored(one))
    assert info.value.actual == one


def test_a_handle_whose_place_holds_another_record_is_written_from_its_checked_bytes(source, tmp_path):
    path, images = source
    reader = TraceReader(path)
    one, other = reader.screenshots[:2]
    real, elsewhere = reader.stored(one), reader.stored(other)
    wrong = StoredImage(one, str(path), offset=elsewhere.offset, length=real.length, size=real.size,
                        media_type=real.media_type, read=reader.screenshot)
    copy = tmp_path / "copy.mcap"
    with McapRecorder(copy, redact=Redactor()) as rec:
        rec.put_image(one, wrong)
    assert wrong.loaded  # the copy was declined; the image was read through the reader, checked
    assert TraceReader(copy).screenshot(one) == images[one]


def test_a_damaged_image_copied_as_stored_stays_damaged(source, tmp_path):
    """A replay writing its trace copies a screenshot without checking it; the damage goes along and the
    new trace's reader reports it, as the old one's does (the copy never hides it under a fresh CRC)."""
    path, _ = source
    data = bytearray(path.read_bytes())
    with open(path, "rb") as f:
        att = make_reader(f).get_summary().attachment_indexes[0]
    data[att.offset + att.length - 100] ^= 0x01
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(bytes(data))
    copy = tmp_path / "copy.mcap"
    reader = TraceReader(bad)
    with McapRecorder(copy, redact=Redactor()) as rec:
        rec.put_image(att.name, reader.stored(att.name))
    for damaged in (reader, TraceReader(copy)):
        with pytest.raises(CorruptImageError, match=att.name[:12]):
            damaged.screenshot(att.name)
    assert not _crc_holds(_records(copy)[att.name])


class _CountingHashlib:
    def __init__(self) -> None:
        self.calls = 0

    def sha256(self, data: bytes):  # noqa: ANN201 - hashlib's object
        self.calls += 1
        return hashlib.sha256(data)


def test_bytes_sha256_hex_just_hashed_are_not_hashed_again(tmp_path, monkeypatch):
    counting = _CountingHashlib()
    monkeypatch.setattr(writer_module, "hashlib", counting)
    seen, unseen = _blob(1), _blob(2)
    path = tmp_path / "t.mcap"
    with McapRecorder(path, redact=Redactor()) as rec:
        rec.put_image(sha256_hex(seen), seen)  # the search hashed it as it saw it
        assert counting.calls == 0
        rec.put_image(sha(unseen), unseen)
        assert counting.calls == 1
    reader = TraceReader(path)
    assert reader.screenshot(sha(seen)) == seen and reader.screenshot(sha(unseen)) == unseen


def test_a_wrong_digest_is_caught_for_hashed_and_unhashed_bytes(tmp_path):
    hashed = _blob(3)
    sha256_hex(hashed)
    twin = bytes(bytearray(hashed))  # equal bytes, another object: sha256_hex never saw it
    assert twin is not hashed and hashed_digest(twin) is None
    with McapRecorder(tmp_path / "t.mcap", redact=Redactor()) as rec:
        for data in (hashed, twin):
            with pytest.raises(ImageDigestError) as info:
                rec.put_image("0" * 64, data)
            assert info.value.actual == sha(data)
        assert rec.images == 0


def test_hashed_digest_remembers_only_the_very_object_and_only_once():
    small, big = b"a11y text", _blob(4)
    assert sha256_hex(small) == sha(small) and hashed_digest(small) is None  # small blobs are not kept
    assert sha256_hex(big) == sha(big)
    assert hashed_digest(bytearray(big)) is None
    assert hashed_digest(big) == sha(big)
    assert hashed_digest(big) is None  # forgotten once given
    mutable = bytearray(big)
    sha256_hex(mutable)
    assert hashed_digest(mutable) is None  # a bytearray can change after it was hashed: never kept
