"""What ``check`` of one trace is made of, each part in decodes of the same trace (P4v's baseline).

    .venv/bin/python -m benchmarks.check_parts TRACE.mcap [--repeats 7] [--json PATH]

P4v (``benchmarks.replay_split``) divides ``check_trace`` by a decode of every event of the trace. This
splits the numerator, timing inside each ``check_trace`` call:

- ``search``: the replayed search (``alpha_trace.runner.run_search``, as the replayer calls it);
- ``compare``: the event-for-event comparison (``replay.diff.first_divergence``, as the replayer calls it);
- ``rest``: everything else in the check: the trace's own decode, the call cache, the observation store.

A decode and a check take turns in each round, the collector paused as ``alpha-trace check`` pauses it,
after one warm-up check; the medians are reported. It says how far a part must fall for P4v to reach its
target: P4v = rest + search + compare, each over the decode.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import statistics
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

__all__ = ["measure_check_parts"]


@contextlib.contextmanager
def _timing(module: Any, name: str, into: list[float]) -> Iterator[None]:
    """``module.name`` wrapped to append each call's seconds to ``into``, restored after."""
    original: Callable[..., Any] = getattr(module, name)

    def timed(*args: Any, **kwargs: Any) -> Any:
        t0 = time.perf_counter()
        try:
            return original(*args, **kwargs)
        finally:
            into.append(time.perf_counter() - t0)

    setattr(module, name, timed)
    try:
        yield
    finally:
        setattr(module, name, original)


def measure_check_parts(trace: str | Path, *, repeats: int = 7) -> dict[str, Any]:
    """The medians of decode, check and check's parts (seconds, and over the decode) for one trace."""
    import alpha_trace.runner as runner
    import replay.replayer as replayer
    from alpha_trace.gcpause import collector_paused
    from recorder import TraceReader
    from replay.check import check_trace

    if repeats < 1:
        raise ValueError("repeats must be at least 1")
    trace = Path(trace)
    if not trace.is_file():
        raise ValueError(f"no trace at {trace}")
    decode: list[float] = []
    check: list[float] = []
    search: list[float] = []
    compare: list[float] = []
    with collector_paused(), _timing(runner, "run_search", search), _timing(replayer, "first_divergence", compare):
        first = check_trace(trace)  # warm-up: imports, first-use costs, the page cache
        if not first.identical:
            raise RuntimeError(f"{trace} does not replay identically: {first.describe()}")
        search.clear()
        compare.clear()
        for _ in range(repeats):
            t0 = time.perf_counter()
            TraceReader(trace).events()
            decode.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            check_trace(trace)
            check.append(time.perf_counter() - t0)
    if len(search) != repeats or len(compare) != repeats:
        raise RuntimeError("the replayer no longer calls run_search and first_divergence once per check")
    d, c, s, f = (statistics.median(x) for x in (decode, check, search, compare))
    rest = statistics.median(ci - si - fi for ci, si, fi in zip(check, search, compare))
    parts = {"search": s, "compare": f, "rest": rest}
    return {"trace": str(trace), "events": first.events, "calls": first.calls, "repeats": repeats,
            "decode_s": round(d, 4), "check_s": round(c, 4), "check_over_decode": round(c / d, 3),
            "parts_s": {k: round(v, 4) for k, v in parts.items()},
            "parts_over_decode": {k: round(v / d, 3) for k, v in parts.items()},
            "collector": "paused, as the CLI"}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.check_parts", description=__doc__.splitlines()[0])
    ap.add_argument("trace")
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--json", dest="json_path", default=None)
    args = ap.parse_args(argv)
    try:
        r = measure_check_parts(args.trace, repeats=args.repeats)
    except (ValueError, RuntimeError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    print(f"{r['trace']}: {r['events']} events, {r['calls']} calls; medians of {r['repeats']}, collector paused")
    print(f"decode  {r['decode_s']:.3f} s")
    print(f"check   {r['check_s']:.3f} s  = {r['check_over_decode']:.2f} decodes")
    for name in ("search", "compare", "rest"):
        print(f"  {name:<7} {r['parts_s'][name]:.3f} s  = {r['parts_over_decode'][name]:.2f} decodes")
    if args.json_path:
        Path(args.json_path).write_text(json.dumps(r, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
