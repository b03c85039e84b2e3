"""P9: serving recorded LLM calls from alpha-trace's replay cache against serving them from a vcrpy cassette.

Run: ``.venv/bin/python benchmarks/vcr_compare.py [--calls 400] [--repeat N]``.

The workload (set up, not timed): a scripted run of the simulator is recorded, and its first N LLM
calls, in seq order, are the requests: the real prompts, with the real screenshots (and the
narrator's marked and zoomed images, drawn once here) that the agent sends. A local chat-completions
server on 127.0.0.1 (benchmarks/chat_server.py) answers them with the recorded answers, in order.
Each side records them once, live, through real openai-SDK requests (``OpenAIClient``, images as
base64 data URLs, the way GUI agents send them):

- alpha-trace: the search's own call path (``Caller``: derived seed, LLMRequest, screenshots stored by
  hash, the live client, an ``LLMCalled`` event) into an ``McapRecorder`` trace;
- vcrpy: the same ``OpenAIClient`` calls inside ``vcr.use_cassette`` (record mode ``all``, the
  Authorization header filtered out, the default YAML serializer), which writes the cassette.

vcrpy matches on method, path and body. Its body matcher is ``raw_body`` by default here, the faster
of vcrpy's two: the SDK serialises the same request to the same bytes, so comparing bytes finds
exactly the recording that ``body`` (parse both bodies as JSON, compare) finds, at about a third of
the cost per comparison, since vcrpy 9 also pretty-prints and diffs both bodies on every
mismatch to explain it. ``--body-matcher body`` measures the other.

Timed (each side from its file to the last answer; interleaved, best of ``repeat``), on fresh request
objects (nothing hashed or memoised beforehand):

- alpha-trace: open the trace, build the ``CallCache`` from its ``LLMCalled`` events, and answer every
  request with ``ReplayClient.complete`` (what ``alpha-trace replay`` does for each call: key the
  request, images by hash, and play the recorded answer);
- vcrpy: enter ``use_cassette`` in record mode ``none`` (the cassette is loaded) and answer every
  request with ``OpenAIClient.complete``: the SDK builds the HTTP request (base64 screenshots in the
  JSON body) and vcrpy matches it against the recorded ones and returns the recorded response.

Both must answer every call with the recorded text. Reported: calls/s of each, the ratio
(alpha-trace ÷ vcrpy, target >= 100), and each file's size against the unique screenshot bytes the
requests carry (distinct images by content, marked and zoomed ones included).
"""

from __future__ import annotations

import argparse
import hashlib
import os
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

__all__ = ["TARGET", "CALLS", "Workload", "source_workload", "fresh_requests", "record_trace", "record_cassette",
           "replay_alpha", "replay_vcr", "measure_p9"]

TARGET = 100.0
CALLS = 400
TASK = "sim/writer/landscape-page"  # the P6 task: every purpose, narrations with marks and zooms
BODY_MATCHERS = ("raw_body", "body")
_NO_KEY_ENV = "ALPHA_TRACE_BENCH_NO_KEY"  # unset: the client sends a placeholder key, no secret anywhere


@dataclass(frozen=True, slots=True, kw_only=True)
class Workload:
    """The recorded calls to serve, with each request's images (an ImageTable, marks drawn)."""

    calls: tuple[Any, ...]  # LLMCalled, in seq order
    tables: tuple[Any, ...]  # ImageTable per call
    seed: int  # the run seed (the derived sampling seeds come from it)
    model: str
    image_bytes: int  # distinct images the requests carry, by content, marked and zoomed ones included
    stored_bytes: int  # distinct stored screenshots (what a trace keeps; derived ones are recipes)


def _record_source(path: Path, calls: int, task: str) -> None:
    """Scripted runs, one iteration more each time, until one has ``calls`` LLM calls (or stops short)."""
    from alpha_trace.config import RunOptions, SearchConfig
    from alpha_trace.events import LLMCalled
    from alpha_trace.llm.scripted import ScriptedModel
    from alpha_trace.runner import run_search
    from recorder import McapRecorder, TraceReader

    iterations = max(1, calls // 100)  # K=5 asks about 200 questions per iteration
    while True:
        config = SearchConfig(iterations=iterations, expansion=5, seed=0)
        with McapRecorder(path) as rec:
            result = run_search(task, config, ScriptedModel(), rec, options=RunOptions(output=str(path)))
        recorded = [e for e in TraceReader(path).iter_events([LLMCalled]) if e.source == "live" and not e.error]
        if len(recorded) >= calls or result.iterations < iterations:
            return
        iterations *= 2


def source_workload(directory: str | os.PathLike[str], calls: int = CALLS, *, task: str = TASK,
                    source: str | os.PathLike[str] | None = None) -> Workload:
    """Record scripted runs, one iteration more each time, until one has ``calls`` LLM calls; take those
    (or take them from the ``source`` trace, recording nothing)."""
    from alpha_trace.derived import DerivedImage, ImageTable, image_id, is_derived
    from alpha_trace.events import LLMCalled
    from recorder import TraceReader

    path = Path(source) if source is not None else Path(directory) / "p9-source.mcap"
    if source is None:
        _record_source(path, calls, task)
    reader = TraceReader(path)
    recorded = [e for e in reader.iter_events([LLMCalled]) if e.source == "live" and not e.error]
    if len(recorded) < calls:
        raise RuntimeError(f"{source or task} gave {len(recorded)} LLM calls, fewer than the {calls} asked for")
    picked = tuple(recorded[:calls])
    tables, seen, stored = [], {}, {}
    for e in picked:
        table = ImageTable()
        for m in e.messages:
            for part in m["content"] if isinstance(m["content"], list) else ():
                if part.get("type") != "image":
                    continue
                if is_derived(part):
                    table.add_derived(DerivedImage(part["derived"], reader.screenshot(part["derived"]["from"])))
                else:
                    table.add_source(reader.screenshot(part["sha256"]), part["sha256"])
                data = table[image_id(part)]  # a marked or zoomed image is drawn here, once
                seen.setdefault(hashlib.sha256(data).hexdigest(), len(data))
        stored.update({d: len(b) for d, b in table.sources.items()})
        tables.append(table)
    started = reader.run_started
    return Workload(calls=picked, tables=tuple(tables), seed=started.seed if started else 0, model=picked[0].model,
                    image_bytes=sum(seen.values()), stored_bytes=sum(stored.values()))


def fresh_requests(w: Workload) -> list[Any]:
    """The requests as the agent builds them, new objects each time (no memoised key)."""
    from alpha_trace.llm.types import LLMRequest

    return [LLMRequest(model=e.model, messages=e.messages, params=dict(e.params), purpose=e.purpose, sample=e.sample,
                       node=e.node, chunk_step=e.chunk_step, attempt=e.attempt, images=table)
            for e, table in zip(w.calls, w.tables)]


def _client(base_url: str) -> Any:
    from alpha_trace.llm.openai_client import OpenAIClient

    return OpenAIClient("unused", base_url=base_url, api_key_env=_NO_KEY_ENV, max_retries=0, timeout_s=60.0)


class _Answers:
    """The chat server's responder: the recorded answers, in order, for each live pass."""

    def __init__(self, w: Workload) -> None:
        self.texts = [e.response for e in w.calls]
        self.next = 0

    def __call__(self, body: dict[str, Any]) -> str:
        text = self.texts[self.next % len(self.texts)]
        self.next += 1
        return text


def record_trace(w: Workload, base_url: str, path: str | os.PathLike[str]) -> list[str]:
    """alpha-trace's live pass: every call through ``Caller`` and the live client into a trace."""
    from alpha_trace.recording import Recording
    from alpha_trace.search.calls import Caller
    from recorder import McapRecorder

    client = _client(base_url)
    client.model = w.model
    caller = Caller(client, w.seed)
    with McapRecorder(path) as rec, client:
        out = Recording(rec, task="bench/vcr-compare", seed=w.seed)  # the search's call path: the same Output
        answers = [caller.call(out, purpose=e.purpose, node=e.node, sample=e.sample, chunk_step=e.chunk_step,
                               messages=e.messages, images=table, attempt=e.attempt).text
                   for e, table in zip(w.calls, w.tables)]
    return answers


def _vcr(body_matcher: str = BODY_MATCHERS[0]) -> Any:
    import vcr

    if body_matcher not in BODY_MATCHERS:
        raise ValueError(f"body_matcher must be one of {', '.join(BODY_MATCHERS)}, not {body_matcher!r}")
    return vcr.VCR(match_on=("method", "path", body_matcher), filter_headers=["authorization"])


def record_cassette(w: Workload, base_url: str, path: str | os.PathLike[str]) -> list[str]:
    """vcrpy's live pass: the same OpenAIClient calls, recorded into a cassette."""
    with _vcr().use_cassette(os.fspath(path), record_mode="all"):
        with _client(base_url) as client:
            return [client.complete(r).text for r in fresh_requests(w)]


def replay_alpha(trace: str | os.PathLike[str], requests: list[Any]) -> list[str]:
    """Timed, alpha-trace: the cache from the trace, then every request answered by ReplayClient."""
    from replay.cache import CallCache
    from replay.client import ReplayClient

    client = ReplayClient(CallCache.from_traces([os.fspath(trace)]))
    return [client.complete(r).text for r in requests]


def replay_vcr(cassette: str | os.PathLike[str], requests: list[Any], base_url: str,
               body_matcher: str = BODY_MATCHERS[0]) -> list[str]:
    """Timed, vcrpy: the cassette loaded, then every request sent through the SDK and matched."""
    with _vcr(body_matcher).use_cassette(os.fspath(cassette), record_mode="none"):
        with _client(base_url) as client:
            out = []
            for r in requests:
                answer = client.complete(r)
                if answer.error:
                    raise RuntimeError(f"vcrpy did not serve a recorded call: {answer.error}")
                out.append(answer.text)
            return out


def measure_p9(calls: int = CALLS, *, repeat: int = 1, body_matcher: str = BODY_MATCHERS[0],
               directory: str | os.PathLike[str] | None = None,
               source: str | os.PathLike[str] | None = None) -> dict[str, Any]:
    """Set the workload up (from the ``source`` trace's calls, if given), record it on both sides, then
    time both replays (interleaved, best of ``repeat``).

    Returns:
        alpha_calls_per_s, vcr_calls_per_s, ratio (their quotient), target, holds, the seconds of
        each, the trace's and the cassette's bytes and each against the unique image bytes, and
        the workload (calls, purposes, images).
    """
    from benchmarks.chat_server import BenchChatServer

    with tempfile.TemporaryDirectory(prefix="p9-", dir=directory) as tmp:
        w = source_workload(tmp, calls, source=source)
        expected = [e.response for e in w.calls]
        trace, cassette = Path(tmp) / "p9-replay.mcap", Path(tmp) / "p9-cassette.yaml"
        answers = _Answers(w)
        with BenchChatServer(answers) as server:
            got = record_trace(w, server.base_url, trace)
            answers.next = 0
            got_vcr = record_cassette(w, server.base_url, cassette)
            url = server.base_url  # the replays never reach it: each must answer from its own file
        if got != expected or got_vcr != expected:
            raise RuntimeError("the live passes did not get the recorded answers")
        alpha_s, vcr_s = [], []
        for _ in range(repeat):
            requests = fresh_requests(w)
            t0 = time.perf_counter()
            served = replay_alpha(trace, requests)
            alpha_s.append(time.perf_counter() - t0)
            if served != expected:
                raise RuntimeError("alpha-trace's replay did not serve the recorded answers")
            requests = fresh_requests(w)
            t0 = time.perf_counter()
            served = replay_vcr(cassette, requests, url, body_matcher)
            vcr_s.append(time.perf_counter() - t0)
            if served != expected:
                raise RuntimeError("vcrpy's replay did not serve the recorded answers")
        sizes = trace.stat().st_size, cassette.stat().st_size
    a, v = min(alpha_s), min(vcr_s)
    ratio = v / a
    purposes: dict[str, int] = {}
    for e in w.calls:
        purposes[e.purpose] = purposes.get(e.purpose, 0) + 1
    images = sum(1 for e in w.calls for m in e.messages if isinstance(m["content"], list)
                 for p in m["content"] if p.get("type") == "image")
    return {"calls": calls, "alpha_s": round(a, 4), "vcr_s": round(v, 3), "alpha_calls_per_s": round(calls / a, 1),
            "vcr_calls_per_s": round(calls / v, 2), "ratio": round(ratio, 1), "target": TARGET,
            "holds": ratio >= TARGET, "trace_bytes": sizes[0], "cassette_bytes": sizes[1],
            "unique_image_bytes": w.image_bytes, "stored_screenshot_bytes": w.stored_bytes,
            "trace_x_images": round(sizes[0] / w.image_bytes, 2), "cassette_x_images": round(sizes[1] / w.image_bytes, 2),
            "cassette_x_stored": None if not w.stored_bytes else round(sizes[1] / w.stored_bytes, 2),
            "trace_x_stored": None if not w.stored_bytes else round(sizes[0] / w.stored_bytes, 2),
            "purposes": purposes, "images_sent": images, "repeat": repeat, "body_matcher": body_matcher,
            "all_alpha_s": [round(x, 4) for x in alpha_s], "all_vcr_s": [round(x, 3) for x in vcr_s]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=CALLS)
    parser.add_argument("--repeat", type=int, default=1)
    parser.add_argument("--body-matcher", choices=BODY_MATCHERS, default=BODY_MATCHERS[0])
    args = parser.parse_args()
    r = measure_p9(args.calls, repeat=args.repeat, body_matcher=args.body_matcher)
    mb = 1e6
    print(f"workload   {r['calls']} calls {r['purposes']}, {r['images_sent']} images sent, "
          f"{r['unique_image_bytes'] / mb:.2f} MB of distinct images ({r['stored_screenshot_bytes'] / mb:.2f} MB stored)")
    print(f"alpha-trace {r['alpha_calls_per_s']:>9.1f} calls/s  ({r['alpha_s']:.3f} s; runs {r['all_alpha_s']}); "
          f"trace {r['trace_bytes'] / mb:.2f} MB = {r['trace_x_images']:.2f}x the distinct images "
          f"({r['trace_x_stored']}x the stored screenshots)")
    print(f"vcrpy       {r['vcr_calls_per_s']:>9.2f} calls/s  ({r['vcr_s']:.2f} s; runs {r['all_vcr_s']}; "
          f"match on method, path, {r['body_matcher']}); cassette {r['cassette_bytes'] / mb:.2f} MB = "
          f"{r['cassette_x_images']:.2f}x the distinct images ({r['cassette_x_stored']}x the stored screenshots)")
    print(f"P9 ratio    {r['ratio']:.1f}  (alpha-trace calls/s / vcrpy calls/s; target >= {TARGET:g}: "
          f"{'ok' if r['holds'] else 'MISSED'})")


if __name__ == "__main__":
    import sys

    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run as a script: benchmarks.* importable
    main()
