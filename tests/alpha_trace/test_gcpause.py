"""collector_paused: off inside the block, back to its state after (even on error), across overlapping
threads; and the library's reads, replays and exports leave the collector alone."""

from __future__ import annotations

import gc
import threading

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


def test_overlapping_threads_restore_only_when_the_last_one_leaves():
    """A enters, B enters, A leaves (B is still inside: the collector stays off), B leaves (back on)."""
    a_in, b_in, a_out, b_may_leave = (threading.Event() for _ in range(4))
    seen: dict[str, bool] = {}

    def a() -> None:
        with collector_paused():
            a_in.set()
            b_in.wait(5)
        a_out.set()

    def b() -> None:
        a_in.wait(5)
        with collector_paused():
            b_in.set()
            a_out.wait(5)
            seen["after A left"] = gc.isenabled()
            b_may_leave.wait(5)

    threads = [threading.Thread(target=a), threading.Thread(target=b)]
    for t in threads:
        t.start()
    a_out.wait(5)
    b_may_leave.set()
    for t in threads:
        t.join(5)
    assert seen == {"after A left": False} and gc.isenabled()


@pytest.mark.parametrize("enabled", [True, False])
def test_reading_every_event_leaves_the_collector_as_it_was(tmp_path, enabled):
    from alpha_trace.events import to_dict
    from recorder import TraceReader
    from tests.recorder.trace_factory import synthetic_run

    run = synthetic_run(iterations=3, expansion=2)
    path = run.write(tmp_path / "t.mcap")
    collections: list[int] = []

    def seen(phase: str, info: dict) -> None:
        if phase == "start":
            collections.append(info["generation"])

    thresholds = gc.get_threshold()
    gc.set_threshold(1, 1, 1)  # a collection at almost every allocation, while the collector is on
    gc.callbacks.append(seen)
    if not enabled:
        gc.disable()
    try:
        assert [to_dict(e) for e in TraceReader(path).events()] == [to_dict(e) for e in run.events]
        assert gc.isenabled() is enabled
        assert bool(collections) is enabled  # paused, none would have run
    finally:
        gc.enable()
        gc.callbacks.remove(seen)
        gc.set_threshold(*thresholds)


def test_a_replay_leaves_the_collector_and_the_frozen_heap_alone(tmp_path):
    """replay_trace used to freeze and then unfreeze the heap, unfreezing what its caller had frozen."""
    from alpha_trace.config import SearchConfig
    from alpha_trace.llm.scripted import ScriptedModel
    from alpha_trace.runner import run_search
    from recorder import McapRecorder, Redactor
    from replay.replayer import replay_trace

    path = tmp_path / "run.mcap"
    with McapRecorder(path, redact=Redactor()) as rec:
        run_search("sim/writer/landscape-page", SearchConfig(iterations=2, expansion=2, seed=1), ScriptedModel(), rec)
    held = [{"a caller's": ["long-lived data"]} for _ in range(100)]  # a list inside: tracked by the collector
    gc.freeze()
    try:
        frozen = gc.get_freeze_count()
        assert frozen >= len(held) and all(gc.is_tracked(h) for h in held)
        assert replay_trace(path, verify=True).identical
        # The caller's objects are still frozen (gc.get_objects lists every generation but the permanent one),
        # and the replay froze nothing of its own. The count itself may fall: a frozen object that dies leaves
        # it (the recorder's cache of recently hashed screenshots lets its old entries go).
        assert gc.isenabled() and gc.get_freeze_count() <= frozen
        held_ids = {id(h) for h in held}
        assert not any(id(o) in held_ids for o in gc.get_objects())
    finally:
        gc.unfreeze()
