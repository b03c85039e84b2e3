"""Where P4v, P4w and P3 spend their time on an OSWorld-sized trace: wall-clock parts, by wrapping calls with timers.

    .venv/bin/python -m benchmarks.osworld_parts TRACE.mcap [--record] [--json PATH]

Times ``check_trace`` and ``replay_trace(output=...)`` on the trace (medians of 3), and with
``--record`` the OSWorld workload recorded against a NullSink run (2 each, the render cache warm), with
the time spent inside ``TraceReader.events`` (decode), ``TraceReader.screenshot`` (reading each image,
checked against its sha256: absent where the replay reads none), ``first_divergence`` and each
``McapRecorder`` method; the rest is the search. Beside them: hashing every image once, and computing
every recorded call's key once (``call_keys_s``, part of the search's time in a replay), a CRC32 of
every image, and encoding every event and its redaction pre-scan as the recorder does. No profiler: the parts are what they cost at full speed. The wrappers are undone on return.
"""

from __future__ import annotations

import argparse
import contextlib
import functools
import hashlib
import json
import statistics
import sys
import tempfile
import time
import zlib
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

__all__ = ["measure_parts"]


@contextlib.contextmanager
def _timers(spent: dict[str, float]) -> Iterator[None]:
    import replay.replayer as replayer
    from recorder import McapRecorder, TraceReader

    targets = [(TraceReader, "screenshot", "read_images"), (TraceReader, "events", "decode"),
               (replayer, "first_divergence", "diff"), (McapRecorder, "emit", "writer_emit"),
               (McapRecorder, "put_image", "writer_put_image"), (McapRecorder, "close", "writer_close"),
               (McapRecorder, "flush", "writer_flush")]
    originals = [(owner, name, getattr(owner, name)) for owner, name, _key in targets]
    for (owner, name, key), (_o, _n, fn) in zip(targets, originals):
        setattr(owner, name, _timed(fn, key, spent))
    try:
        yield
    finally:
        for owner, name, fn in originals:
            setattr(owner, name, fn)


def _timed(fn: Callable[..., Any], key: str, spent: dict[str, float]) -> Callable[..., Any]:
    @functools.wraps(fn)
    def timed(*args: Any, **kwargs: Any) -> Any:
        t0 = time.perf_counter()
        try:
            return fn(*args, **kwargs)
        finally:
            spent[key] = spent.get(key, 0.0) + time.perf_counter() - t0
    return timed


def _median_parts(fn: Callable[[], Any], spent: dict[str, float], runs: int) -> dict[str, float]:
    rows = []
    for _ in range(runs):
        spent.clear()
        t0 = time.perf_counter()
        fn()
        rows.append({"total": time.perf_counter() - t0, **spent})
    keys = set().union(*rows)
    return {k: round(statistics.median(r.get(k, 0.0) for r in rows), 3) for k in sorted(keys)}


def measure_parts(trace: str | Path, *, record: bool = False) -> dict[str, Any]:
    """The parts of check, replay -o and (``record``) a recorded run, plus hashing every image once."""
    from recorder import TraceReader
    from replay import replay_trace
    from replay.check import check_trace

    spent: dict[str, float] = {}
    out: dict[str, Any] = {}
    with tempfile.TemporaryDirectory(prefix="alpha-trace-parts-") as tmp, _timers(spent):
        check_trace(trace)  # warm-up
        out["check"] = _median_parts(lambda: check_trace(trace), spent, 3)
        out["write"] = _median_parts(lambda: replay_trace(trace, output=Path(tmp) / "new.mcap"), spent, 3)
        if record:
            from alpha_trace.sink import NullSink
            from benchmarks.osworld_trace import OSWORLD, generate_trace, run_workload

            run_workload(OSWORLD, NullSink())  # every screen drawn into the render cache
            nulls = []
            for _ in range(2):
                t0 = time.perf_counter()
                run_workload(OSWORLD, NullSink())
                nulls.append(time.perf_counter() - t0)
            out["record"] = {**_median_parts(lambda: generate_trace(Path(tmp) / "rec.mcap"), spent, 2),
                             "null": round(statistics.median(nulls), 3)}
    reader = TraceReader(trace)
    blobs = [reader.screenshot(d) for d in reader.screenshots]
    t0 = time.perf_counter()
    for blob in blobs:
        hashlib.sha256(blob).hexdigest()
    sha_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    for blob in blobs:
        zlib.crc32(blob)
    out.update(sha256_all_images_s=round(sha_s, 3), crc32_all_images_s=round(time.perf_counter() - t0, 3),
               images=len(blobs), image_bytes=sum(map(len, blobs)), calls=len(reader.calls()), **_keys(reader),
               **_event_writes(reader))
    return out


def _event_writes(reader: Any) -> dict[str, Any]:
    """Encoding every event as the recorder does, and the redaction pre-scan of those payloads with one
    recorder's memory of clean text (no secrets set: the patterns alone)."""
    from alpha_trace.events import to_dict
    from recorder import Redactor
    from recorder.writer import _call_payload, encode_event

    events = reader.events()
    t0 = time.perf_counter()
    payloads = [_call_payload(e) or encode_event(to_dict(e)) for e in events]
    encode_s = time.perf_counter() - t0
    redactor, clean = Redactor(), set()
    t0 = time.perf_counter()
    unchanged = sum(redactor.leaves_unchanged(p, clean) for p in payloads)
    return {"events_encode_s": round(encode_s, 3), "redaction_scan_s": round(time.perf_counter() - t0, 3),
            "event_bytes": sum(map(len, payloads)), "events_unchanged_by_redaction": unchanged,
            "lines_scanned": sum(p.count(b"\\n") + 1 for p in payloads)}


def _keys(reader: Any) -> dict[str, Any]:
    """Computing every recorded call's key once (what a replay does for each request it makes), and
    the bytes of canonical JSON hashed."""
    from alpha_trace.events import LLMCalled
    from alpha_trace.llm.keys import call_key
    from alpha_trace.llm.types import LLMRequest

    requests = [LLMRequest(model=e.model, messages=e.messages, params=e.params, purpose=e.purpose, node=e.node,
                           sample=e.sample, chunk_step=e.chunk_step, attempt=e.attempt)
                for e in reader.iter_events([LLMCalled])]
    t0 = time.perf_counter()
    keys = [call_key(r) for r in requests]
    seconds = time.perf_counter() - t0
    return {"call_keys_s": round(seconds, 3), "call_keys": len(keys)}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.osworld_parts", description=__doc__.splitlines()[0])
    ap.add_argument("trace")
    ap.add_argument("--record", action="store_true", help="also time the OSWorld workload recorded vs a null sink")
    ap.add_argument("--json", dest="json_path", default=None)
    args = ap.parse_args(argv)
    out = measure_parts(args.trace, record=args.record)
    print(json.dumps(out, indent=1))
    if args.json_path:
        Path(args.json_path).write_text(json.dumps(out, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
