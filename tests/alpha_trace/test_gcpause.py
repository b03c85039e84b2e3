"""collector_paused: the cyclic collector is off inside the block and back to its state after, even on error."""

from __future__ import annotations

import gc

import pytest

from alpha_trace.gcpause import collector_paused


def test_paused_inside_and_restored_after_an_error():
    assert gc.isenabled()
    with pytest.raises(RuntimeError):
        with collector_paused():
            assert not gc.isenabled()
            raise RuntimeError("boom")
    assert gc.isenabled()


def test_a_collector_already_off_stays_off():
    gc.disable()
    try:
        with collector_paused():
            assert not gc.isenabled()
        assert not gc.isenabled()
    finally:
        gc.enable()


def test_reading_every_event_leaves_the_collector_on(tmp_path):
    from tests.recorder.trace_factory import synthetic_run
    from recorder import TraceReader

    run = synthetic_run(iterations=3, expansion=2)
    path = run.write(tmp_path / "t.mcap")
    from alpha_trace.events import to_dict

    assert [to_dict(e) for e in TraceReader(path).events()] == [to_dict(e) for e in run.events]
    assert gc.isenabled()
