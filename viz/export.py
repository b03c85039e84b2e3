"""A trace file exported whole to one Rerun recording (.rrd), opening on the default blueprint."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import rerun as rr

from alpha_trace.errors import OutputPathError
from alpha_trace.events import Event
from alpha_trace.outputs import writable_file
from viz._decode import iter_events
from viz.blueprint import default_blueprint
from viz.entities import APPLICATION_ID
from viz.errors import OutputError
from viz.explain import Explanation, explain_events
from viz.layout import focus_window
from viz.logger import TraceLogger
from viz.state import ROOT, TreeState

__all__ = ["export_rrd", "log_trace", "default_rrd_path", "focus_of"]


def default_rrd_path(trace_path: str | os.PathLike[str]) -> Path:
    """The .rrd beside a trace: runs/x.mcap -> runs/x.rrd."""
    return Path(trace_path).with_suffix(".rrd")


def focus_of(state: TreeState, explanation: Explanation) -> tuple[str, list[tuple[str, str]]]:
    """Where the run ended (the final path's end) and up to four finding nodes with titles."""
    focus = state.final_path[-1] if state.final_path else (state.best_path[-1] if state.best_path else ROOT)
    extra: list[tuple[str, str]] = []
    for f in explanation.findings:
        node = next((n for n in f.nodes if n in state.nodes and n != focus), None)
        if node is not None and all(node != x for _, x in extra):
            extra.append((f"{f.kind} {node}", node))
    return focus, extra[:4]


def _logger(rec: rr.RecordingStream, reader: Any, focus: str | None = None) -> TraceLogger:
    """A batch logger for a whole trace: everything but the screenshots is sent as columns at the end,
    the nodes placed where the final tree puts them."""

    def image(digest: str) -> tuple[bytes, str] | None:
        try:
            return reader.screenshot(digest), reader.media_type(digest)
        except KeyError:  # UnknownScreenshotError: an image the trace names but never stored
            return None

    return TraceLogger(rec, image, batch=True, focus=focus)


def log_trace(rec: rr.RecordingStream, reader: Any, events: tuple[Event, ...] | None = None) -> dict[str, int]:
    """Log a whole trace (a recorder.TraceReader) to a recording; returns what was logged, by kind.

    The tree keeps the positions of the final tree from the first iteration on, so nodes stay put
    while it grows; time series and log lines are sent as columns at the end.
    """
    return _log_all(_logger(rec, reader), iter_events(reader) if events is None else events)


def _log_all(logger: TraceLogger, events: Any) -> dict[str, int]:
    for e in events:
        logger.log(e)
    return logger.finish()


def export_rrd(trace_path: str | os.PathLike[str], rrd_path: str | os.PathLike[str] | None = None, *,
               focus: str | None = None, divergence: Any = None, walk: str | None = None) -> dict[str, Any]:
    """Write a trace's Rerun recording, opening on the default blueprint at the node where the run ended.

    Args:
        trace_path: a .mcap trace.
        rrd_path: where to write (default: beside the trace, with the .rrd suffix).
        focus: the node the recording opens on (index 0 of the ``node`` timeline) instead.
        walk: the node whose path (from the root) the ``step`` timeline walks, instead of the final path.
        divergence: a ``viz.compare.Divergence`` (where this trace first differs from another) to
            mark on the tree and describe in the ``compare`` document.

    Returns:
        counts of what was logged (events, nodes, images, overlays, documents, tree_snapshots,
        scalars, log_lines, trajectory_frames), plus ``rrd`` (its path), ``bytes``, ``findings``
        and ``focus`` (the node shown beside the tree).

    Raises:
        recorder.TraceError: the trace cannot be read. OutputError: the .rrd cannot be written.
    """
    return _export(trace_path, rrd_path, focus, divergence, walk)


def _export(trace_path: str | os.PathLike[str], rrd_path: str | os.PathLike[str] | None, focus: str | None,
            divergence: Any, walk: str | None = None) -> dict[str, Any]:
    from recorder import TraceReader

    reader = TraceReader(trace_path)
    known = set(reader.nodes().id) if focus is not None or walk is not None else set()
    for option, node in (("--node", focus), ("--path", walk)):
        if node is not None and node not in known:
            from alpha_trace.errors import UsageError
            raise UsageError(f"{option} {node}: no such node in {trace_path} (its nodes are 1, 1.1, ...: "
                             f"`alpha-trace explain` and the tree's labels name them)")
    out = Path(rrd_path) if rrd_path is not None else default_rrd_path(trace_path)
    try:
        writable_file(out, suffix=".rrd")  # a folder there, a file above it, or a place nothing can be written
    except OutputPathError as exc:
        raise OutputError(str(out), exc.reason) from None
    out.parent.mkdir(parents=True, exist_ok=True)  # a missing folder is made, as the trace writers do
    started = reader.run_started
    rec = rr.RecordingStream(APPLICATION_ID, recording_id=started.run_id if started else None)
    rec.set_log_time_enabled(False)  # no wall clock in the recording: timelines are iteration, seq and step
    try:
        rec.save(out)
    except Exception as exc:  # the SDK reports an unwritable file as a plain exception
        raise OutputError(str(out), str(exc)) from None
    logger = _logger(rec, reader, focus)
    logger.divergence, logger.walk = divergence, walk
    # decoded as logged, so the SDK encodes screenshots while the rest is read
    counts: dict[str, Any] = _log_all(logger, iter_events(reader))
    explanation = logger.explanation or explain_events(logger.findings_events, trace=reader.path,
                                                       state=logger.state)  # no RunFinished: cut short
    ended, _ = focus_of(logger.state, explanation)
    opened = focus if focus in logger.state.nodes else ended
    rec.send_blueprint(default_blueprint(compare=divergence is not None,
                                         tree_bounds=focus_window(logger.positions(), opened)),
                       make_active=True, make_default=True)
    rec.flush()
    rec.disconnect()
    counts.update(rrd=str(out), bytes=out.stat().st_size, findings=len(explanation.findings),
                  focus=opened)
    return counts
