"""Accessibility-tree text in the style of OSWorld's linearised tree: one element per line.

Columns (tab-separated, with a header line)::

    role  name  value  states  position (top-left x&y)  size (w&h)

``states`` is a comma-separated list such as ``enabled,focused,checked``; position and size
are written ``(x, y)`` and ``(w, h)`` in screen pixels.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

__all__ = ["A11yNode", "HEADER", "format_tree", "parse_tree"]

HEADER = "role\tname\tvalue\tstates\tposition (top-left x&y)\tsize (w&h)"
_PAIR = re.compile(r"\(\s*(-?\d+)\s*,\s*(-?\d+)\s*\)")


@dataclass(frozen=True, slots=True, kw_only=True)
class A11yNode:
    """One element of an accessibility tree."""

    role: str
    name: str
    value: str = ""
    states: tuple[str, ...] = ()
    x: int = 0
    y: int = 0
    w: int = 0
    h: int = 0

    @property
    def center(self) -> tuple[int, int]:
        return self.x + self.w // 2, self.y + self.h // 2


def _clean(text: str) -> str:
    return " ".join(str(text).replace("\t", " ").split())


def format_tree(nodes: list[A11yNode] | tuple[A11yNode, ...]) -> str:
    """Serialise nodes to the tab-separated text form."""
    lines = [HEADER]
    for n in nodes:
        lines.append(
            f"{n.role}\t{_clean(n.name)}\t{_clean(n.value)}\t{','.join(n.states)}\t({n.x}, {n.y})\t({n.w}, {n.h})"
        )
    return "\n".join(lines)


def parse_tree(text: str) -> list[A11yNode]:
    """Parse the text form back into nodes; lines that do not fit are skipped."""
    out: list[A11yNode] = []
    for line in text.splitlines():
        if not line.strip() or line.startswith("role\t"):
            continue
        cols = line.split("\t")
        if len(cols) != 6:
            continue
        pos, size = _PAIR.search(cols[4]), _PAIR.search(cols[5])
        if not pos or not size:
            continue
        out.append(
            A11yNode(
                role=cols[0], name=cols[1], value=cols[2],
                states=tuple(s for s in cols[3].split(",") if s),
                x=int(pos.group(1)), y=int(pos.group(2)), w=int(size.group(1)), h=int(size.group(2)),
            )
        )
    return out
