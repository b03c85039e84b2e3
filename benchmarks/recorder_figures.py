"""The recorder's figures P1, P2, P3 and P5 on a real sim run, each a ratio against a baseline measured in the same run.

    .venv/bin/python -m benchmarks.recorder_figures [--quick] [--task TASK] [--json FILE]

The run is recorded once with McapRecorder while a ListSink collects the same events and images
(TeeSink); P1, P2 and P5 are measured on that run, P3 re-runs it. Defaults: 20 iterations, K=5,
seed 0, on sim/vlc/trim-video, an infeasible task, so the scripted model runs all 20 iterations
(the feasible tasks stop early once accepted); ``--quick`` runs 3 iterations.

- P1 = trace bytes / (unique PNG bytes + zstd-3 of the events' JSON lines) <= 1.10: what the
  trace costs over the smallest honest baseline (every image once, the text compressed).
- P2 = naive JSONL bytes / trace bytes >= 10: the naive JSONL is what an LLM tracer keeps, one
  JSON line per event with every prompt image inline as a base64 data URL (every LLMCalled image
  part; the narrator's marked and zoomed images, which the trace keeps as recipes, drawn as a
  live model is sent them) and every observation's screenshot inline.
- P3 = run wall time with McapRecorder / with NullSink <= 1.15 (same config and seed, each run 3
  times, alternating, medians; the first recording above warms the process-wide caches).
- P5 = time of ``TraceReader(path).nodes()`` / time of reading every record (every attachment,
  metadata record and message through mcap's reader) <= 0.25, on a trace carrying >= 200 MB of
  screenshots, built by replaying the run's events into a new McapRecorder with every
  ObservationCaptured given its own random-byte "PNG" (at least 400 kB, larger when the run has
  too few observations to reach 200 MB); ActionExecuted and LLMCalled references follow the
  observation they named (a derived image's recipe, its source), images that are not
  observations keep their bytes. The file is read right after it is written, so both reads come from the page cache.
  ``nodes()`` reads the node table the recorder stored on close (recorder/_tables.py); the diagnostic
  ``diagnostic_node_kinds_ratio`` builds the same table from the seven event kinds it is made of, as
  the reader does for a file without stored tables (a cut or older file).
"""

from __future__ import annotations

import argparse
import base64
import dataclasses
import json
import math
import random
import statistics
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import zstandard
from mcap.reader import make_reader

from alpha_trace.config import RunOptions, SearchConfig
from alpha_trace.derived import derived_part, derived_parts, is_derived, resolve
from alpha_trace.env import sha256_hex
from alpha_trace.events import ActionExecuted, Event, LLMCalled, ObservationCaptured, to_dict
from alpha_trace.llm.scripted import ScriptedModel
from alpha_trace.runner import run_search
from alpha_trace.search.agent import SearchResult
from alpha_trace.sink import ListSink, NullSink, TeeSink
from recorder import NODE_COLUMNS, McapRecorder, Redactor, TraceReader, image_refs, nodes_frame

__all__ = ["TASK", "RecordedRun", "run_config", "record_run", "measure_p1", "measure_p2", "measure_p3",
           "build_large_trace", "measure_p5", "measure_all", "main", "NODE_KINDS"]

TASK = "sim/vlc/trim-video"
P1_TARGET, P2_TARGET, P3_TARGET, P5_TARGET = 1.10, 10.0, 1.15, 0.25
P5_SCREENSHOT_BYTES = 200_000_000
P5_MIN_IMAGE = 400_000


@dataclass(frozen=True, slots=True)
class RecordedRun:
    """One recorded run: the trace and, from the ListSink beside the recorder, its events and images."""

    task: str
    config: SearchConfig
    path: Path
    events: tuple[Event, ...]
    images: dict[str, bytes]
    result: SearchResult
    wall_s: float


def run_config(quick: bool = False, seed: int = 0) -> SearchConfig:
    return SearchConfig(iterations=3 if quick else 20, expansion=5, seed=seed)


def record_run(directory: str | Path, *, task: str = TASK, config: SearchConfig | None = None) -> RecordedRun:
    """Run the agent (scripted model) once, recording it and collecting its events."""
    config = config or run_config()
    path = Path(directory) / "run.mcap"
    sink = ListSink()
    t0 = time.perf_counter()
    with McapRecorder(path) as rec:
        result = run_search(task, config, ScriptedModel(), TeeSink(rec, sink), options=RunOptions(output=str(path)))
    wall = time.perf_counter() - t0
    return RecordedRun(task=task, config=config, path=path, events=tuple(sink.events), images=dict(sink.images),
                       result=result, wall_s=wall)


def _figure(name: str, value: float, target: float, op: str, baseline: float, **details: Any) -> dict[str, Any]:
    holds = value <= target if op == "<=" else value >= target
    return {"figure": name, "value": round(value, 4), "target": target, "op": op, "baseline": baseline,
            "holds": holds, **details}


def _jsonl(event: Event) -> bytes:
    return json.dumps(to_dict(event), ensure_ascii=False, separators=(",", ":")).encode("utf-8") + b"\n"


def measure_p1(run: RecordedRun) -> dict[str, Any]:
    """P1: trace bytes / (unique PNG bytes + zstd level 3 of the JSON lines of every event)."""
    trace = run.path.stat().st_size
    png = sum(len(d) for d in run.images.values())
    text = b"".join(_jsonl(e) for e in run.events)
    packed = len(zstandard.ZstdCompressor(level=3).compress(text))
    return _figure("P1", trace / (png + packed), P1_TARGET, "<=", png + packed, unit="bytes", trace_bytes=trace,
                   png_bytes=png, events_json_bytes=len(text), events_zstd3_bytes=packed, images=len(run.images),
                   events=len(run.events))


def _data_url(data: bytes) -> str:
    return "data:image/png;base64," + base64.b64encode(data).decode("ascii")


def _naive(event: Event, images: dict[str, bytes]) -> dict[str, Any]:
    d = to_dict(event)
    if isinstance(event, LLMCalled):
        for message in d["messages"]:
            content = message.get("content")
            for i, part in enumerate(content if isinstance(content, list) else ()):
                if isinstance(part, dict) and part.get("type") == "image":
                    # A derived image (marks, zoom) is drawn: a tracer stores the pixels the model was sent.
                    data = resolve(part, images)
                    assert data is not None, part
                    content[i] = {"type": "image_url", "image_url": {"url": _data_url(data)}}
    elif isinstance(event, ObservationCaptured):
        d["screenshot_data"] = _data_url(images[event.screenshot])
    return d


def measure_p2(run: RecordedRun, directory: str | Path) -> dict[str, Any]:
    """P2: naive JSONL (base64 images inline in every prompt and observation) / trace bytes.

    Also reports what no trace layout can beat, the naive size over P1's floor (every image once
    plus the compressed text), and how many times the average image byte is inlined.
    """
    naive = Path(directory) / "naive.jsonl"
    with open(naive, "w", encoding="utf-8") as f:
        for e in run.events:
            f.write(json.dumps(_naive(e, run.images)) + "\n")
    size = naive.stat().st_size
    naive.unlink()
    trace = run.path.stat().st_size
    refs = [h for e in run.events if isinstance(e, (LLMCalled, ObservationCaptured)) for h in image_refs(e)]
    derived = [p for e in run.events if isinstance(e, LLMCalled) for p in derived_parts(e.messages)]
    png = sum(len(d) for d in run.images.values())
    floor = png + len(zstandard.ZstdCompressor(level=3).compress(b"".join(_jsonl(e) for e in run.events)))
    once = sum(1 for h in run.images if refs.count(h) <= 1)
    return _figure("P2", size / trace, P2_TARGET, ">=", trace, unit="bytes", naive_bytes=size,
                   inline_images=len(refs) + len(derived), stored_images_inlined=len(refs),
                   derived_images_inlined=len(derived), unique_derived=len({p["recipe"] for p in derived}),
                   unique_images=len(run.images), images_inlined_once=once,
                   inlined_per_image_byte=round(sum(len(run.images[h]) for h in refs) / png, 3),
                   ceiling_over_p1_floor=round(size / floor, 3))


def _timed_run(task: str, config: SearchConfig, path: Path | None, redact: Redactor | None = None) -> float:
    t0 = time.perf_counter()
    if path is None:
        run_search(task, config, ScriptedModel(), NullSink())
    else:
        with McapRecorder(path, redact=redact) as rec:
            run_search(task, config, ScriptedModel(), rec, options=RunOptions(output=str(path)))
    return time.perf_counter() - t0


def measure_p3(task: str, config: SearchConfig, directory: str | Path, repeats: int = 3) -> dict[str, Any]:
    """P3: median wall time of the run recorded / with a NullSink, alternating which goes first.

    A third arm, recorded with ``Redactor(patterns=False)`` (no patterns, no secrets), is timed in
    the same rotation as a diagnostic: the share of the overhead that is redaction.
    """
    times: dict[str, list[float]] = {"rec": [], "null": [], "plain": []}
    arms = list(times)
    for i in range(repeats):
        path = Path(directory) / f"p3-{i}.mcap"
        for which in arms[i % len(arms):] + arms[:i % len(arms)]:
            if which == "null":
                times[which].append(_timed_run(task, config, None))
            else:
                redact = Redactor(patterns=False) if which == "plain" else None
                times[which].append(_timed_run(task, config, path, redact))
        path.unlink()
    r, n, plain = (statistics.median(times[k]) for k in arms)
    return _figure("P3", r / n, P3_TARGET, "<=", round(n, 3), unit="s", recorder_s=round(r, 3),
                   recorder_runs_s=[round(t, 3) for t in times["rec"]],
                   null_runs_s=[round(t, 3) for t in times["null"]],
                   diagnostic_unredacted_ratio=round(plain / n, 4),
                   unredacted_runs_s=[round(t, 3) for t in times["plain"]])


def build_large_trace(run: RecordedRun, path: str | Path, *, screenshot_bytes: int = P5_SCREENSHOT_BYTES,
                      min_image: int = P5_MIN_IMAGE, seed: int = 5) -> dict[str, Any]:
    """Replay the run's events into a new trace, each observation with its own random "PNG"."""
    rng = random.Random(seed)
    observations = sum(isinstance(e, ObservationCaptured) for e in run.events)
    size = max(min_image, math.ceil(screenshot_bytes * 1.02 / observations))
    current: dict[str, str] = {}  # original digest -> the inflated image of its latest observation
    stored = 0
    seen: set[str] = set()
    with McapRecorder(path) as rec:
        def put(digest: str, data: bytes) -> None:
            nonlocal stored
            if digest not in seen:
                seen.add(digest)
                stored += len(data)
                rec.put_image(digest, data)

        def ref(digest: str) -> str:
            if digest in current:
                return current[digest]
            put(digest, run.images[digest])  # not an observation: the original bytes
            return digest

        for e in run.events:
            if isinstance(e, ObservationCaptured):
                data = b"\x89PNG\r\n\x1a\n" + rng.randbytes(size - 8)
                digest = sha256_hex(data)
                put(digest, data)
                current[e.screenshot] = digest
                e = dataclasses.replace(e, screenshot=digest, size=size)
            elif isinstance(e, ActionExecuted):
                e = dataclasses.replace(e, obs_before=ref(e.obs_before) if e.obs_before else "",
                                        obs_after=ref(e.obs_after) if e.obs_after else "")
            elif isinstance(e, LLMCalled):
                messages = []
                for m in e.messages:
                    content = m.get("content")
                    if isinstance(content, list):
                        content = [_moved(p, ref) if p.get("type") == "image" else p for p in content]
                    messages.append({**m, "content": content})
                e = dataclasses.replace(e, messages=tuple(messages))
            rec.emit(e)
    return {"observations": observations, "image_bytes_each": size, "screenshot_bytes": stored,
            "images": len(seen), "file_bytes": Path(path).stat().st_size}


def _moved(part: dict[str, Any], ref: Any) -> dict[str, Any]:
    """An image part naming the large trace's image: a stored one by its new hash, a derived one
    (stored as its recipe only) by a recipe whose source is the new image."""
    if is_derived(part):
        return derived_part({**part["derived"], "from": ref(part["derived"]["from"])})
    return {**part, "sha256": ref(part["sha256"])}


def _read_nodes(path: Path) -> float:
    t0 = time.perf_counter()
    TraceReader(path).nodes()
    return time.perf_counter() - t0


# The kinds the node table is built from (recorder.frames.node_table): no LLMCalled, no NodeSelected.
NODE_KINDS = ("RunStarted", "ObservationCaptured", "NodeExpanded", "ActionExecuted", "NodeEvaluated",
              "Backpropagated", "RunFinished")


def _read_nodes_of_node_kinds(path: Path) -> float:
    """Diagnostic: the same table from only the events it needs (what nodes() could do)."""
    t0 = time.perf_counter()
    frame = nodes_frame(TraceReader(path).iter_events(NODE_KINDS))
    assert list(frame.columns) == list(NODE_COLUMNS)
    return time.perf_counter() - t0


def _read_everything(path: Path) -> float:
    t0 = time.perf_counter()
    total = 0
    with open(path, "rb") as f:
        reader = make_reader(f)
        total += sum(len(a.data) for a in reader.iter_attachments())
        total += sum(len(m.metadata) for m in reader.iter_metadata())
        total += sum(len(m.data) for _s, _c, m in reader.iter_messages())
    assert total > 0
    return time.perf_counter() - t0


def measure_p5(run: RecordedRun, directory: str | Path, repeats: int = 3) -> dict[str, Any]:
    """P5: reading the node table / reading every record, on a trace with >= 200 MB of screenshots."""
    path = Path(directory) / "large.mcap"
    built = build_large_trace(run, path)
    _read_everything(path)  # into the page cache, so neither measurement pays for the disk
    nodes, everything, needed = [], [], []
    for _ in range(repeats):
        nodes.append(_read_nodes(path))
        everything.append(_read_everything(path))
        needed.append(_read_nodes_of_node_kinds(path))
    n, a, k = statistics.median(nodes), statistics.median(everything), statistics.median(needed)
    reader = TraceReader(path)
    table = reader.nodes()
    assert table.equals(nodes_frame(reader.iter_events(NODE_KINDS)))
    path.unlink()
    return _figure("P5", n / a, P5_TARGET, "<=", round(a, 4), unit="s", nodes_s=round(n, 4), node_rows=len(table),
                   nodes_runs_s=[round(t, 4) for t in nodes], all_runs_s=[round(t, 4) for t in everything],
                   diagnostic_node_kinds_ratio=round(k / a, 4), node_kinds_runs_s=[round(t, 4) for t in needed],
                   trace=built)


def measure_all(quick: bool = False, task: str = TASK) -> dict[str, dict[str, Any]]:
    """Every figure of this module, on one recorded run."""
    config = run_config(quick)
    with tempfile.TemporaryDirectory(prefix="recorder-figures-") as tmp:
        run = record_run(tmp, task=task, config=config)
        return {"P1": measure_p1(run), "P2": measure_p2(run, tmp), "P3": measure_p3(task, config, tmp),
                "P5": measure_p5(run, tmp),
                "run": {"task": task, "config": config.to_dict(), "iterations": run.result.iterations,
                        "nodes": run.result.nodes, "llm_calls": run.result.llm_calls, "events": len(run.events),
                        "trace_bytes": run.path.stat().st_size, "wall_s": round(run.wall_s, 3)}}


def _line(f: dict[str, Any]) -> str:
    verdict = "holds" if f["holds"] else "MISSES"
    return (f"{f['figure']} = {f['value']:.3f} (target {f['op']} {f['target']}; baseline {f['baseline']} "
            f"{f['unit']}): {verdict}")


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="3 iterations instead of 20")
    ap.add_argument("--task", default=TASK)
    ap.add_argument("--json", dest="json_path", default=None, help="also write every figure's details here")
    args = ap.parse_args(argv)
    figures = measure_all(args.quick, args.task)
    run = figures["run"]
    print(f"run: {run['task']} iterations={run['config']['iterations']} K={run['config']['expansion']}: "
          f"{run['iterations']} iterations, {run['nodes']} nodes, {run['llm_calls']} LLM calls, "
          f"{run['trace_bytes']} trace bytes, {run['wall_s']} s")
    for name in ("P1", "P2", "P3", "P5"):
        print(_line(figures[name]))
        print("   ", json.dumps({k: v for k, v in figures[name].items()
                                 if k not in ("figure", "value", "target", "op", "baseline", "holds", "unit")}))
    if args.json_path:
        Path(args.json_path).write_text(json.dumps(figures, indent=1) + "\n")


if __name__ == "__main__":
    main()
