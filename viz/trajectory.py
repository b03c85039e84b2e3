"""A trajectory (the final path, or the path to a node the user picks) as an image sequence on the ``step``
timeline, each frame with its next action drawn."""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol

import rerun as rr

from alpha_trace.events import ObservationCaptured, RunFinished
from viz.entities import TRAJECTORY_ACTION, TRAJECTORY_SCREEN, TRAJECTORY_STEP
from viz.overlays import action_overlays
from viz.state import TreeState

__all__ = ["trajectory_frames", "log_trajectory", "path_to"]

_SUBS = ("points", "lines")


class LoggerView(Protocol):
    """What the trajectory reads and writes of the logger that calls it (viz.logger.TraceLogger)."""

    rec: rr.RecordingStream
    observations: list[ObservationCaptured]  # every ObservationCaptured logged, in order
    state: TreeState
    counts: dict[str, int]
    images: Callable[[str], tuple[bytes, str] | None]

    def forget_time(self) -> None: ...


def path_to(logger: LoggerView, node: str) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """The path from the root to ``node`` and every atomic action along it."""
    path: list[str] = []
    at: str | None = node
    while at is not None and at in logger.state.nodes:
        path.append(at)
        at = logger.state.nodes[at].parent
    path.reverse()
    return tuple(path), tuple(a for n in path for a in logger.state.nodes[n].actions)


def trajectory_frames(logger: LoggerView, path: tuple[str, ...],
                      actions: tuple[str, ...]) -> list[tuple[int, str, str, tuple[int, int]]]:
    """(actions done, node, screenshot hash, size) for every state along ``path``, root first."""
    on_path = set(path)
    frames: dict[int, tuple[int, str, str, tuple[int, int]]] = {}
    for e in logger.observations:
        if e.node in on_path:
            frames[len(e.prefix)] = (len(e.prefix), e.node, e.screenshot, (e.width, e.height))
    return [frames[k] for k in sorted(frames) if k <= len(actions)]


def log_trajectory(logger: LoggerView, finished: RunFinished, walk: str | None = None) -> int:
    """Log the frames of the final path (or of the path to node ``walk``); frame k shows the screen after
    k actions with action k+1 marked. Returns the count."""
    rec = logger.rec
    if walk is None:
        path, actions = tuple(finished.final_path), tuple(finished.final_actions)
    else:
        path, actions = path_to(logger, walk)
    frames = trajectory_frames(logger, path, actions)
    logged = 0
    for done, node_id, digest, size in frames:
        got = logger.images(digest)
        if got is None:
            continue
        rec.set_time("step", sequence=done)
        rec.log(TRAJECTORY_SCREEN, rr.EncodedImage(contents=got[0], media_type=got[1]))
        nxt = actions[done] if done < len(actions) else None
        overlays = {o.sub: o.archetype for o in action_overlays([nxt] if nxt else [], size)}
        for sub in _SUBS:
            rec.log(f"{TRAJECTORY_ACTION}/{sub}", overlays[sub] if sub in overlays else rr.Clear(recursive=False))
        node = logger.state.nodes.get(node_id)
        value = f"{node.value:+.2f}" if node is not None and node.value is not None else "n/a"
        reason = (node.reason if node is not None else "").strip()
        what = "the final path" if walk is None else f"the path to {walk}"
        text = (f"# Step {done} of {len(actions)} ({what})\n\nnode **{node_id}**, judge value {value}\n\n"
                f"next action: `{nxt}`\n" if nxt else
                f"# Step {done} of {len(actions)} ({what}): its last screen\n\nnode **{node_id}**, judge value "
                f"{value}, outcome **{finished.outcome}** ({finished.stop_reason})\n")
        if reason:
            text += f"\njudge's reason:\n\n{reason}\n"
        rec.log(TRAJECTORY_STEP, rr.TextDocument(text, media_type=rr.MediaType.MARKDOWN))
        logger.counts["documents"] += 1
        logged += 1
    rec.disable_timeline("step")
    logger.forget_time()
    return logged
