"""Crash: a recording process SIGKILLed mid-iteration leaves a file readable up to its last flush."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from alpha_trace.events import IterationFinished
from recorder import TraceReader, TruncatedTraceWarning, image_refs, recover
from tests.recorder.trace_factory import synthetic_run

ROOT = Path(__file__).resolve().parents[2]

WRITER = """
import sys, time
sys.path.insert(0, {root!r})
from tests.recorder.trace_factory import synthetic_run
from alpha_trace.events import IterationFinished
from recorder import McapRecorder, Redactor, image_refs

path, k, flush = sys.argv[1], int(sys.argv[2]), sys.argv[3] == "1"
run = synthetic_run(iterations=10)
rec = McapRecorder(path, redact=Redactor(), flush_every_iteration=flush)
done = into_next = 0
for e in run.events:
    for h in image_refs(e):
        rec.put_image(h, run.images[h])
    rec.emit(e)
    if done == k:
        into_next += 1
        if into_next == 12:  # well into iteration k + 1, none of it flushed
            print("ready", flush=True)
            time.sleep(600)
    if isinstance(e, IterationFinished):
        rec.flush()
        done += 1
"""


def _killed_run(tmp_path: Path, k: int, flush: bool) -> Path:
    script = tmp_path / "writer.py"
    script.write_text(WRITER.format(root=str(ROOT)))
    path = tmp_path / "crashed.mcap"
    proc = subprocess.Popen([sys.executable, str(script), str(path), str(k), "1" if flush else "0"],
                            stdout=subprocess.PIPE, text=True)
    try:
        line = proc.stdout.readline()
        assert line.strip() == "ready", line
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        proc.stdout.close()
    assert proc.returncode == -signal.SIGKILL
    return path


def _through(events, k):
    """The events up to and including the k-th IterationFinished."""
    ends = [i for i, e in enumerate(events) if isinstance(e, IterationFinished)]
    return tuple(events[:ends[k - 1] + 1])


@pytest.mark.parametrize("k", [1, 6])
def test_sigkill_leaves_every_flushed_iteration(tmp_path, k):
    run = synthetic_run(iterations=10)
    path = _killed_run(tmp_path, k, flush=True)
    expected = _through(run.events, k)
    with pytest.warns(TruncatedTraceWarning, match=rf"read {len(expected)} events through iteration {k}"):
        reader = TraceReader(path)
    assert reader.events() == expected
    needed = {h for e in expected for h in image_refs(e)}
    assert needed <= set(reader.screenshots)
    assert all(reader.screenshot(h) == run.images[h] for h in reader.screenshots)

    report = recover(path, tmp_path / "fixed.mcap")
    assert (report.events, report.last_iteration, report.complete) == (len(expected), k, False)
    fixed = TraceReader(tmp_path / "fixed.mcap")  # whole: no warning
    assert fixed.complete and fixed.events() == expected
    assert all(fixed.screenshot(h) == run.images[h] for h in needed)
    assert fixed.info.counts["iterations"] == k


def test_without_iteration_flushes_a_crash_loses_the_open_chunk(tmp_path):
    path = _killed_run(tmp_path, 3, flush=False)
    with pytest.warns(TruncatedTraceWarning, match="read 0 events"):
        reader = TraceReader(path)
    assert reader.events() == () and reader.run_started is None
    info = reader.info  # the run metadata, written at RunStarted outside the chunks, still says what ran
    assert info.task["id"] == "sim-login-3" and info.seed == 7 and info.counts["nodes"] == 0
