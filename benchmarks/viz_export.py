"""P6: exporting a trace to an .rrd costs at most twice logging the same screenshots alone to Rerun.

Run: ``.venv/bin/python benchmarks/viz_export.py TRACE.mcap [--repeat N]``. For a trace of about 785
nodes: ``alpha-trace run sim/writer/landscape-page --iterations 20 --expansion 8 --set dive=true -o big.mcap``
(without the dive, the paper's one expansion per iteration grows about 60); 26 iterations make about 1,000.

Both sides are timed from the trace path to a flushed .rrd file, in the same process, interleaved
and best of N (the machine may be shared), with the cyclic collector paused as ``alpha-trace view``
pauses it (the export with the collector on, the library call in a process that keeps it, is
reported beside): the export logs everything (tree snapshots, every node's
screenshot with its action overlay, the trajectory, the text documents, time series, the event log);
the baseline opens the trace, reads the ObservationCaptured events (only what it takes to know each
node's screenshot), and logs each node's screenshot once (``rr.log`` of an ``EncodedImage``) at the
entity path and time the export puts it: ``node/screen`` at the node's index on the ``node`` timeline.
``images_columns`` is a stricter baseline, also reported: the same screenshots sent the way the export
sends them, one ``send_columns`` along the ``node`` timeline.

Also timed, as a floor: opening the trace and decoding every event (what the export must read for
its log lines, tree and documents before it logs anything). Export >= images + that floor, so when
the floor alone is about one "images" the figure cannot reach 2.0 without a faster trace read.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from typing import Any

__all__ = ["measure_p6", "export_once", "images_only", "images_columns", "decode_only", "paused", "TARGET"]

TARGET = 2.0


def images_only(trace_path: str, rrd_path: str, *, columns: bool = False) -> int:
    """The baseline: each node's last screenshot, logged once as EncodedImage (bytes undecoded) at its
    index on the node timeline (``columns``: all of them in one ``send_columns``)."""
    import rerun as rr

    from alpha_trace.events import ObservationCaptured
    from recorder import TraceReader
    from viz.entities import APPLICATION_ID, NODE_SCREEN, NODE_TIMELINE

    reader = TraceReader(trace_path)
    shots: dict[str, str] = {}
    for e in reader.iter_events([ObservationCaptured]):
        shots[e.node] = e.screenshot
    rec = rr.RecordingStream(APPLICATION_ID)
    rec.set_log_time_enabled(False)
    rec.save(rrd_path)
    digests = list(shots.values())
    if columns:
        rec.send_columns(NODE_SCREEN, indexes=[rr.TimeColumn(NODE_TIMELINE, sequence=range(1, len(digests) + 1))],
                         columns=rr.EncodedImage.columns(blob=[reader.screenshot(d) for d in digests],
                                                         media_type=[reader.media_type(d) for d in digests]))
    else:
        for k, digest in enumerate(digests, 1):
            rec.set_time(NODE_TIMELINE, sequence=k)
            rec.log(NODE_SCREEN, rr.EncodedImage(contents=reader.screenshot(digest), media_type=reader.media_type(digest)))
    rec.flush()
    rec.disconnect()
    return len(shots)


def images_columns(trace_path: str, rrd_path: str) -> int:
    """The stricter baseline: the same screenshots in one ``send_columns``."""
    return images_only(trace_path, rrd_path, columns=True)


def decode_only(trace_path: str) -> int:
    """The floor: open the trace and decode every event, as the export does, logging nothing."""
    from recorder import TraceReader
    from viz._decode import read_events

    return len(read_events(TraceReader(trace_path)))


def export_once(trace_path: str, rrd_path: str) -> dict[str, Any]:
    from viz import export_rrd

    return export_rrd(trace_path, rrd_path)


def paused(fn: Any) -> Any:
    """``fn`` run as ``alpha-trace view --save`` runs the export: with the cyclic collector paused
    (alpha_trace/cli/viewing.py). Both sides of the figure are timed this way."""
    from alpha_trace.gcpause import collector_paused

    def run(*args: Any) -> Any:
        with collector_paused():
            return fn(*args)
    return run


def _timed(fn: Any, *args: Any) -> tuple[float, float, float, Any]:
    """Wall-clock seconds, CPU seconds (all of this process's threads, Rerun's encoder among them) and
    the main thread's CPU seconds (the Python side alone: the least moved by other processes)."""
    t0, c0, m0 = time.perf_counter(), time.process_time(), time.thread_time()
    out = fn(*args)
    return time.perf_counter() - t0, time.process_time() - c0, time.thread_time() - m0, out


def measure_p6(trace_path: str | os.PathLike[str], *, repeat: int = 3) -> dict[str, Any]:
    """Time the export and the images-only baseline (interleaved, best of ``repeat``).

    Returns:
        export_s, images_s, ratio (export ÷ images, wall clock), target, ok, the same in CPU seconds
        (export_cpu_s, images_cpu_s, cpu_ratio) and in main-thread CPU seconds (export_main_s,
        images_main_s, main_ratio), nodes, images, and the two .rrd sizes.
    """
    trace = os.fspath(trace_path)
    with tempfile.TemporaryDirectory(prefix="p6-") as tmp:
        exp_rrd, img_rrd = os.path.join(tmp, "export.rrd"), os.path.join(tmp, "images.rrd")
        export_once(trace, exp_rrd)  # warm up imports and the page cache on both sides
        images_only(trace, img_rrd)
        columned: list[float] = []
        exports, baselines, export_cpu, images_cpu, export_main, images_main, decodes = [], [], [], [], [], [], []
        collector_on: list[float] = []
        counts: dict[str, Any] = {}
        shots = 0
        for _ in range(repeat):
            t, c, m, counts = _timed(paused(export_once), trace, exp_rrd)
            exports.append(t)
            export_cpu.append(c)
            export_main.append(m)
            collector_on.append(_timed(export_once, trace, exp_rrd)[0])
            t, c, m, shots = _timed(paused(images_only), trace, img_rrd)
            baselines.append(t)
            images_cpu.append(c)
            images_main.append(m)
            decodes.append(_timed(decode_only, trace)[0])
            columned.append(_timed(images_columns, trace, img_rrd)[0])
        export_s, images_s = min(exports), min(baselines)
        sizes = os.path.getsize(exp_rrd), os.path.getsize(img_rrd)
    ratio = export_s / images_s
    from viz._decode import json_decoder

    return {"trace": trace, "export_s": round(export_s, 3), "images_s": round(images_s, 3), "ratio": round(ratio, 2),
            "target": TARGET, "ok": ratio <= TARGET, "nodes": counts.get("nodes"), "images": shots,
            "export_cpu_s": round(min(export_cpu), 3), "images_cpu_s": round(min(images_cpu), 3),
            "cpu_ratio": round(min(export_cpu) / min(images_cpu), 2),
            "export_main_s": round(min(export_main), 3), "images_main_s": round(min(images_main), 3),
            "main_ratio": round(min(export_main) / min(images_main), 2),
            "export_rrd_bytes": sizes[0], "images_rrd_bytes": sizes[1],
            "decode_s": round(min(decodes), 3), "floor_ratio": round((images_s + min(decodes)) / images_s, 2),
            "json_decoder": json_decoder, "images_columns_s": round(min(columned), 3),
            "columns_ratio": round(export_s / min(columned), 2),
            "all_export_s": [round(x, 3) for x in exports], "all_images_s": [round(x, 3) for x in baselines],
            "collector_on_export_s": round(min(collector_on), 3),
            "collector_on_ratio": round(min(collector_on) / images_s, 2)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("trace", help="a .mcap trace (about 1,000 nodes for the P6 figure)")
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    r = measure_p6(args.trace, repeat=args.repeat)
    print(f"trace      {r['trace']} ({r['nodes']} nodes, {r['images']} node screenshots)")
    print(f"export     {r['export_s']:.3f} s  (runs: {r['all_export_s']}; .rrd {r['export_rrd_bytes'] / 1e6:.1f} MB)")
    print(f"images     {r['images_s']:.3f} s  (runs: {r['all_images_s']}; .rrd {r['images_rrd_bytes'] / 1e6:.1f} MB)")
    print(f"decode     {r['decode_s']:.3f} s  (open + decode every event, {r['json_decoder']}; the floor: "
          f"(images + decode) / images = {r['floor_ratio']:.2f})")
    print(f"cpu        export {r['export_cpu_s']:.3f} s, images {r['images_cpu_s']:.3f} s: ratio {r['cpu_ratio']:.2f}")
    print(f"main       export {r['export_main_s']:.3f} s, images {r['images_main_s']:.3f} s: ratio {r['main_ratio']:.2f}"
          "  (main thread CPU)")
    print(f"columns    {r['images_columns_s']:.3f} s  (the same screenshots in one send_columns): "
          f"export ÷ that = {r['columns_ratio']:.2f}")
    print(f"collector  export with the collector on (the library call in a process that keeps it on): "
          f"{r['collector_on_export_s']:.3f} s, ratio {r['collector_on_ratio']:.2f}")
    print(f"P6 ratio   {r['ratio']:.2f}  (wall clock, best of {args.repeat}, both sides as `view --save` runs them, "
          f"collector paused; target <= {TARGET}: {'ok' if r['ok'] else 'MISSED'})")


if __name__ == "__main__":
    main()
