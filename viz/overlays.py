"""An action chunk drawn over its screenshot as Rerun overlay entities (the image bytes stay encoded)."""

from __future__ import annotations

from collections.abc import Sequence
import re
from typing import Any, NamedTuple

import numpy as np
import rerun as rr

from viz.palette import CLICK, DRAG, MOVE, TEXT, packed
from viz.state import parsed_action

__all__ = ["Overlay", "action_overlays", "MARK_RADIUS"]

MARK_RADIUS = 12.0  # the narrator's marks are circles of radius 12 px
# the common case, a pointer action with two integer coordinates, without the full parser
_POINTER = re.compile(r"(click|double_click|right_click|moveTo|dragTo)\((-?\d+), ?(-?\d+)\)")
_DRAG, _TEXT = packed([DRAG]), packed([TEXT])
_COLOURS = {name: int(packed([c])[0]) for name, c in
            {"click": CLICK, "double_click": CLICK, "right_click": CLICK, "moveTo": MOVE, "dragTo": DRAG}.items()}


class Overlay(NamedTuple):
    """One overlay entity: its path below the image's parent, and what to log there."""

    sub: str  # "points", "lines" or "labels"
    archetype: Any


def action_overlays(actions: Sequence[str], size: tuple[int, int] = (0, 0)) -> list[Overlay]:
    """Marks for a chunk of atomic actions, in image pixel coordinates.

    Pointer actions become circles (Points2D) labelled with the action's name, a drag also a line
    (LineStrips2D) from the previous pointer position, and keyboard, scroll and terminal actions a
    text label near the last pointer position (top left when there is none).
    """
    pts: list[tuple[float, float]] = []
    colours: list[int] = []
    names: list[str] = []
    strips: list[list[tuple[float, float]]] = []
    texts: list[str] = []
    last: tuple[float, float] | None = None
    for text in actions:
        quick = _POINTER.fullmatch(text)
        if quick is not None:
            name, p, canonical = quick[1], (float(quick[2]), float(quick[3])), text
        else:
            action = parsed_action(text)
            if action is None:
                texts.append(f"invalid: {text}")
                continue
            if action.point is None:
                texts.append(action.text())
                continue
            name, p, canonical = action.name, (float(action.point[0]), float(action.point[1])), action.text()
        if name == "dragTo" and last is not None:
            strips.append([last, p])
        pts.append(p)
        colours.append(_COLOURS[name])
        names.append(canonical)
        last = p
    out: list[Overlay] = []
    # numpy arrays throughout: Rerun converts them several times faster than lists of tuples
    if pts:
        out.append(Overlay("points", rr.Points2D(np.array(pts, dtype=np.float32), radii=np.float32(MARK_RADIUS),
                                                 colors=np.array(colours, dtype=np.uint32), labels=names)))
    if strips:
        out.append(Overlay("lines", rr.LineStrips2D(np.array(strips, dtype=np.float32), radii=np.float32(1.5),
                                                    colors=_DRAG, draw_order=25.0)))
    if texts:
        # labels are centred on their point: keep a top-left one far enough in to be read whole
        anchor = (last[0] + MARK_RADIUS + 4, last[1] + MARK_RADIUS + 4) if last else (90.0, 20.0)
        if size[0] and size[1]:
            anchor = (min(anchor[0], size[0] - 8.0), min(anchor[1], size[1] - 8.0))
        out.append(Overlay("labels", rr.Points2D(np.array([anchor], dtype=np.float32), radii=np.float32(2.0),
                                                 colors=_TEXT, labels=[" · ".join(texts)], show_labels=True,
                                                 draw_order=35.0)))
    return out
