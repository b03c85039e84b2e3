"""A replay reads a recorded screenshot's bytes only where something needs them: a live model, or a caller's sink."""

from __future__ import annotations

import pytest

from alpha_trace.events import ObservationCaptured
from alpha_trace.sink import ListSink, NullSink
from recorder import StoredImage, TraceReader
from replay import replay_trace
from replay.check import check_trace


@pytest.fixture
def reads(monkeypatch) -> list[str]:
    """The digests whose stored bytes any TraceReader reads from now on."""
    seen: list[str] = []
    real = TraceReader._stored

    def counted(self: TraceReader, digest: str) -> bytes:
        seen.append(digest)
        return real(self, digest)

    monkeypatch.setattr(TraceReader, "_stored", counted)
    return seen


def _shown(trace) -> set[str]:
    return {e.screenshot for e in TraceReader(trace).iter_events([ObservationCaptured])}


def test_check_and_verify_read_no_screenshot(sim_trace, reads):
    assert check_trace(sim_trace).identical
    result = replay_trace(sim_trace, verify=True, sink=NullSink())
    assert result.identical and result.coverage.environment["recorded"] > 0
    assert reads == []


def test_a_replay_writing_its_trace_copies_the_screenshots_unread(sim_trace, tmp_path, reads):
    out = tmp_path / "new.mcap"
    replay_trace(sim_trace, output=out)
    assert reads == []
    old, new = TraceReader(sim_trace), TraceReader(out)
    assert set(new.screenshots) == _shown(out) == _shown(sim_trace)
    assert all(new.screenshot(d) == old.screenshot(d) for d in new.screenshots)
    assert check_trace(out).identical


def test_a_callers_sink_gets_the_bytes(sim_trace, reads):
    sink = ListSink()
    replay_trace(sim_trace, verify=True, sink=sink)
    reader = TraceReader(sim_trace)
    assert sink.images and all(type(data) is bytes for data in sink.images.values())
    assert sink.images == {d: reader.screenshot(d) for d in sink.images}
    assert set(reads) == set(sink.images)


def test_a_live_model_gets_observations_with_their_bytes(sim_trace, monkeypatch, reads):
    served = []
    real = StoredImage.__init__
    monkeypatch.setattr(StoredImage, "__init__", lambda self, *a, **k: served.append(a) or real(self, *a, **k))
    result = replay_trace(sim_trace, overrides={"c": "3.0"}, on_miss="live", llm="scripted")
    assert result.coverage.environment["recorded"] > 0
    assert served == [] and reads  # no handles: a live model may read what it is shown
