"""Damage: cut and bit-flipped traces give recorder errors or a warned prefix, never a wrong whole result."""

from __future__ import annotations

import random
import warnings

import pytest
from mcap.reader import make_reader

from recorder import CorruptImageError, TraceError, TraceReader, TraceWarning, recover
from tests.recorder.trace_factory import synthetic_run

SEED = 20240611


@pytest.fixture(scope="module")
def truth(tmp_path_factory):
    run = synthetic_run(iterations=10, expansion=3)
    path = run.write(tmp_path_factory.mktemp("damage") / "run.mcap")
    data = path.read_bytes()
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        times = [m.log_time for _, _, m in reader.iter_messages(log_time_order=False)]
    chunk_ends = sorted((c.chunk_start_offset + c.chunk_length, c.message_start_time)
                        for c in summary.chunk_indexes)
    images = [(a.offset, a.offset + a.length) for a in summary.attachment_indexes]
    return run, data, chunk_ends, times, images, summary_start(data)


def summary_start(data: bytes) -> int:
    """Where the summary section begins, from the footer."""
    return int.from_bytes(data[-8 - 20:-8 - 12], "little")


def _read_all(path):
    """Everything a caller can ask of a trace: ("whole" | "warned", events, images) or ("error", exc)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            reader = TraceReader(path)
            some = tuple(reader.iter_events(["LLMCalled", "NodeExpanded"]))  # reads only the chunks that hold them
            events = reader.events()
            images = {h: reader.screenshot(h) for h in reader.screenshots}
            info = reader.info
            for table in (reader.nodes, reader.calls, reader.iterations, reader.selections):
                table()
        except TraceError as exc:
            return ("error", exc)
    assert all(issubclass(w.category, TraceWarning) for w in caught), [str(w.message) for w in caught]
    assert info.counts["events"] == len(events)
    assert some == tuple(e for e in events if type(e).__name__ in ("LLMCalled", "NodeExpanded"))
    return ("warned" if caught else "whole", events, images)


def _check(result, run, path):
    kind = result[0]
    if kind == "error":
        exc = result[1]
        assert type(exc).__module__ == "recorder.errors" and exc.exit_code == 1
        assert "\n" not in str(exc) and str(exc)
        return kind
    _, events, images = result
    if kind == "whole":
        assert events == tuple(run.events)
        assert images == run.images
    else:
        assert events == tuple(run.events[:len(events)])  # a prefix, equal event by event
        assert all(run.images[h] == data for h, data in images.items())
    return kind


def _check_recover(damaged, run, tmp_path):
    fixed = tmp_path / "fixed.mcap"
    try:
        report = recover(damaged, fixed)
    except TraceError:
        return
    reader = TraceReader(fixed)  # a whole file: no warning (warnings are errors here)
    events = reader.events()
    assert events == tuple(run.events[:len(events)]) and report.events == len(events)
    assert all(reader.screenshot(h) == run.images[h] for h in reader.screenshots)


def test_cuts_at_50_random_offsets(truth, tmp_path):
    run, data, chunk_ends, times, _, _ = truth
    rng = random.Random(SEED)
    kinds = []
    for cut in sorted(rng.randrange(len(data)) for _ in range(50)):
        path = tmp_path / "cut.mcap"
        path.write_bytes(data[:cut])
        result = _read_all(path)
        kinds.append(_check(result, run, path))
        assert result[0] != "whole"  # a cut file never passes for a whole one
        if result[0] == "warned":
            # exactly the events before the first one in a chunk the cut broke or lost survive: the
            # bulky kinds are written after the rest of their flush, so a whole chunk can follow a gap
            first_lost = min((start for end, start in chunk_ends if end > cut), default=float("inf"))
            assert len(result[1]) == sum(t < first_lost for t in times)
        _check_recover(path, run, tmp_path)
    assert kinds.count("warned") > 30  # most cuts are readable up to the cut


def _flip_all(offsets, data, run, tmp_path, rng):
    kinds = []
    for off in offsets:
        damaged = bytearray(data)
        damaged[off] ^= rng.randrange(1, 256)
        path = tmp_path / "flip.mcap"
        path.write_bytes(bytes(damaged))
        kinds.append(_check(_read_all(path), run, path))
        _check_recover(path, run, tmp_path)
    return kinds


def test_50_random_byte_flips(truth, tmp_path):
    run, data, _, _, _, _ = truth
    rng = random.Random(SEED + 1)
    kinds = _flip_all([rng.randrange(len(data)) for _ in range(50)], data, run, tmp_path, rng)
    assert "error" in kinds


def test_50_byte_flips_outside_the_images(truth, tmp_path):
    run, data, _, _, images, _ = truth
    rng = random.Random(SEED + 2)
    text = [i for i in range(len(data)) if not any(a <= i < b for a, b in images)]
    kinds = _flip_all([rng.choice(text) for _ in range(50)], data, run, tmp_path, rng)
    assert "error" in kinds


def test_40_byte_flips_in_the_summary(truth, tmp_path):
    """The summary (chunk, attachment and channel indexes) fails its CRC and the file is scanned instead."""
    run, data, _, _, _, start = truth
    rng = random.Random(SEED + 3)
    kinds = _flip_all([rng.randrange(start, len(data) - 8) for _ in range(40)], data, run, tmp_path, rng)
    assert kinds.count("warned") >= 35  # every event still read, with a warning that the index was unusable


def test_a_huge_length_inside_an_indexed_record_is_never_allocated(truth, tmp_path):
    """A damaged length field of an image or a chunk, in a file whose summary is intact: reads stop at the
    file's end instead of asking for exabytes. The image is then reported damaged; the chunk's compressed
    frame still inflates to the bytes its CRC names, so its events are read whole."""
    run, data, _, _, _, _ = truth
    path = tmp_path / "run.mcap"
    path.write_bytes(data)
    with open(path, "rb") as f:
        summary = make_reader(f).get_summary()
    image = summary.attachment_indexes[0]
    data_len_at = image.offset + 9 + 16 + 4 + len(image.name.encode()) + 4 + len(image.media_type.encode())
    chunk = summary.chunk_indexes[0]
    records_len_at = chunk.chunk_start_offset + 9 + 8 + 8 + 8 + 4 + 4 + len(chunk.compression.encode())
    for offset in (data_len_at, records_len_at):
        damaged = bytearray(data)
        damaged[offset:offset + 8] = b"\xff" * 7 + b"\x7f"
        path.write_bytes(bytes(damaged))
        reader = TraceReader(path)
        assert reader.events() == tuple(run.events)
        if offset == data_len_at:
            with pytest.raises(CorruptImageError) as info:
                reader.screenshot(image.name)
            assert info.value.exit_code == 1 and "\n" not in str(info.value)
        else:
            assert all(reader.screenshot(h) == run.images[h] for h in reader.screenshots)


def test_recover_says_whether_the_source_was_whole_its_index_lost_or_its_data_cut(truth, tmp_path):
    run, data, _, _, _, start = truth
    whole, no_index, cut = tmp_path / "whole.mcap", tmp_path / "no-index.mcap", tmp_path / "cut.mcap"
    whole.write_bytes(data)
    no_index.write_bytes(data[:start])  # every data record, no summary or footer
    cut.write_bytes(data[:start // 2])
    reports = {p.name: recover(p, tmp_path / f"fixed-{p.name}") for p in (whole, no_index, cut)}
    assert reports["whole.mcap"].complete
    assert reports["whole.mcap"].detail == "the source was already whole, its index too"
    assert reports["no-index.mcap"].complete and reports["no-index.mcap"].lost_bytes == 0
    assert reports["no-index.mcap"].detail == "the data section was whole; only the index was missing or damaged"
    assert not reports["cut.mcap"].complete and reports["cut.mcap"].lost_bytes > 0
    assert reports["whole.mcap"].events == reports["no-index.mcap"].events == len(run.events)
