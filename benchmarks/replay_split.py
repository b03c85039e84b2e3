"""P4 split by use: P4v (``check`` / ``replay --verify``, no new trace) and P4w (a replay writing its new trace), each ÷ decode.

    .venv/bin/python -m benchmarks.replay_split TRACE.mcap [--repeats 3]

The baseline, measured in the same run, is decoding every event of the same trace
(``TraceReader(path).events()``): a replay cannot do less than read what it replays.

- P4v = ``check_trace(path)`` (what ``alpha-trace check`` runs per trace: replay with the recorded
  environment and ``--on-miss error``, verified event for event, no output) ÷ decode; target <= 2.0.
- P4w = ``replay_trace(path, output=NEW)`` (what ``alpha-trace replay TRACE -o NEW`` and every
  ablation do: the search replayed into a new, itself replayable trace) ÷ decode; target <= 3.0.
  A replay with the recorded config is the ablation whose every call the cache answers, so both
  sides do the recording's work; ``ablation`` is one with a real override (``c``, skipping the calls
  the recording never made), reported beside it with its coverage; and, as a diagnostic, copying the
  trace's screenshots alone into a new file (each attachment record as stored, as the replay does)
  over the same decode time.

Each timed replay writes a new file (the last one is deleted first, outside the timing).

Timings are interleaved (decode, check, write, in turn) and the median of each is taken, after one
warm-up replay (imports, first-use costs and the page cache are not the figure). Both sides are timed
as the commands run them: ``alpha-trace check`` and a ``replay`` from the trace alone pause the cyclic
collector (alpha_trace/cli/replaying.py), so the decode it is divided by is timed paused too; the same
rounds with the collector left on (the library calls in a process that keeps it on) are reported
beside, as ``collector_on``.
"""

from __future__ import annotations

import argparse
import contextlib
import gc
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

__all__ = ["measure_p4_split", "record_sim_trace", "TARGET_P4V", "TARGET_P4W", "ABLATION"]

TARGET_P4V, TARGET_P4W = 2.0, 3.0
ABLATION = {"c": "1.0"}


def record_sim_trace(path: str | Path, *, task: str, iterations: int, expansion: int, dive: bool) -> Path:
    """A scripted-model sim run recorded with McapRecorder (the sim workload's P4 trace)."""
    from alpha_trace.config import RunOptions, SearchConfig
    from alpha_trace.llm.scripted import ScriptedModel
    from alpha_trace.runner import run_search
    from recorder import McapRecorder

    config = SearchConfig(iterations=iterations, expansion=expansion, dive=dive)
    with McapRecorder(path) as rec:
        run_search(task, config, ScriptedModel(), rec, options=RunOptions(output=str(path)))
    return Path(path)


def _timed(fn: Any, *args: Any, **kwargs: Any) -> tuple[float, Any]:
    t0 = time.perf_counter()
    out = fn(*args, **kwargs)
    return time.perf_counter() - t0, out


def _image_copy_s(trace: Path, out: Path) -> float:
    """Diagnostic: copy every stored screenshot of the trace into a new trace (no events), as a replay
    writing its trace does (each attachment record as stored): the part of P4w that any replay writing
    its trace pays and decoding the events does not."""
    from recorder import McapRecorder, TraceReader

    out.unlink(missing_ok=True)
    t0 = time.perf_counter()
    reader = TraceReader(trace)
    with McapRecorder(out) as rec:
        for digest in reader.screenshots:
            rec.put_image(digest, reader.stored(digest))
    return time.perf_counter() - t0


def _shape(value: float, target: float, baseline: float, **details: Any) -> dict[str, Any]:
    return {"value": round(value, 3), "target": target, "op": "<=", "baseline": round(baseline, 4),
            "holds": value <= target, "unit": "s", **details}


def measure_p4_split(trace: str | Path, *, repeats: int = 3) -> dict[str, dict[str, Any]]:
    """``{"P4v": ..., "P4w": ...}`` for one trace, each in the figure shape with its parts."""
    from recorder import TraceReader
    from replay import replay_trace
    from replay.check import check_trace

    from alpha_trace.gcpause import collector_paused

    trace = Path(trace)
    times: dict[bool, tuple[list[float], list[float], list[float]]] = {True: ([], [], []), False: ([], [], [])}
    ablation: list[float] = []
    with tempfile.TemporaryDirectory(prefix="alpha-trace-p4-") as tmp:
        out = Path(tmp) / "replay.mcap"
        replay_trace(trace, output=out)  # warm-up
        checked = None
        written = None
        for _ in range(repeats):
            for paused in (True, False):
                decode, check, write = times[paused]
                gc.collect()  # the last round's garbage is not collected inside this one
                with collector_paused() if paused else contextlib.nullcontext():
                    decode.append(_timed(lambda: TraceReader(trace).events())[0])
                    seconds, checked = _timed(check_trace, trace)
                    check.append(seconds)
                    out.unlink()  # a new trace each time: truncating the last one's hundreds of MB is not the replay's work
                    seconds, written = _timed(replay_trace, trace, output=out)
                    write.append(seconds)
        out.unlink()
        with collector_paused():
            seconds, ablated = _timed(replay_trace, trace, overrides=ABLATION, on_miss="skip", output=out)
            copy = statistics.median(_image_copy_s(trace, Path(tmp) / "images.mcap") for _ in range(repeats))
        ablation.append(seconds)
        written_bytes = out.stat().st_size
    if checked is None or not checked.identical:
        raise RuntimeError(f"{trace} does not replay identically: {checked.describe() if checked else 'no run'}")
    decode, check, write = times[True]
    d, c, w = statistics.median(decode), statistics.median(check), statistics.median(write)
    od, oc, ow = (statistics.median(x) for x in times[False])
    facts = {"trace": str(trace), "trace_bytes": trace.stat().st_size, "events": checked.events,
             "calls": checked.calls, "decode_runs_s": [round(x, 4) for x in decode], "collector": "paused, as the CLI"}
    cov = ablated.coverage
    return {
        "P4v": _shape(c / d, TARGET_P4V, d, check_s=round(c, 4), check_runs_s=[round(x, 4) for x in check],
                      measure="check_trace (alpha-trace check): replay --verify, recorded env, no output",
                      collector_on={"value": round(oc / od, 3), "decode_s": round(od, 4), "check_s": round(oc, 4)},
                      **facts),
        "P4w": _shape(w / d, TARGET_P4W, d, replay_s=round(w, 4), replay_runs_s=[round(x, 4) for x in write],
                      written_bytes=written_bytes, nodes=written.result.nodes,
                      collector_on={"value": round(ow / od, 3), "decode_s": round(od, 4), "replay_s": round(ow, 4)},
                      diagnostic_image_copy_over_decode=round(copy / d, 3),
                      measure="replay_trace(output=NEW) (alpha-trace replay TRACE -o NEW), recorded config",
                      ablation={"overrides": ABLATION, "on_miss": "skip", "s": round(ablation[0], 4),
                                "over_decode": round(ablation[0] / d, 3), "cached": cov.cached,
                                "skipped": cov.skipped, "nodes": ablated.result.nodes}, **facts),
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.replay_split", description=__doc__.splitlines()[0])
    ap.add_argument("trace")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json", dest="json_path", default=None)
    args = ap.parse_args(argv)
    figures = measure_p4_split(args.trace, repeats=args.repeats)
    for name, f in figures.items():
        seconds = f.get("check_s", f.get("replay_s"))
        print(f"{name} {f['value']:.3f} (target <= {f['target']}): {seconds:.3f} s over decode {f['baseline']:.3f} s "
              f"({f['events']} events, {f['calls']} calls; collector paused, as the CLI): "
              f"{'holds' if f['holds'] else 'MISSES'}; with the collector on {f['collector_on']['value']:.3f}")
    a = figures["P4w"]["ablation"]
    print(f"ablation --set c=1.0 --on-miss skip -o NEW: {a['s']:.3f} s = {a['over_decode']:.3f} x decode "
          f"({a['cached']} cached, {a['skipped']} skipped, {a['nodes']} nodes)")
    if args.json_path:
        Path(args.json_path).write_text(json.dumps(figures, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
