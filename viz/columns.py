"""Rows: many logs of one archetype (each to its own entity and time) kept and sent together.

The tree's graph entities use it (``treeview.GraphRows``): an export keeps every snapshot and sends
each entity its rows at the end, a live run sends each snapshot at once. Rows go out through Rerun's
documented API only: one ``send_columns`` of ``Archetype.columns(...).partition(lengths)`` for an
entity with many rows (an export's snapshot per iteration), one ``log`` of the archetype for an
entity with one (a live snapshot). Values reach the SDK as numpy arrays and lists, never as Arrow
slices. Strings go as lists or object arrays, never as numpy's fixed-width unicode: pyarrow splits a
large unicode array into a ChunkedArray (past 2**24 bytes), which Rerun's string pairs (``GraphEdges``)
refuse, and the column is then lost.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import rerun as rr

__all__ = ["Rows", "TIMELINE_NAMES", "string_pairs"]

TIMELINE_NAMES = ("iteration", "seq")


class Rows:
    """Rows of one archetype, each an entity at an (iteration, seq) time, sent by ``send``.

    Args:
        archetype: the archetype class (``rr.Points2D``, ``rr.TextDocument`` ...).
        fields: the per-instance fields every row gives (``positions``, ``labels`` ...), in order.
        constants: fields with one value for every row (``show_labels=True``, ``media_type=...``), each
            a single instance (a scalar, or an array of one).
        pinned: timelines on which every row sits at one time (``{"node": 0}``), besides its own
            (iteration, seq): there the latest row sent is the one shown.
    """

    def __init__(self, archetype: type, fields: Sequence[str], *, pinned: Mapping[str, int] | None = None,
                 **constants: Any) -> None:
        self.archetype, self.fields, self.constants = archetype, tuple(fields), constants
        self.pinned = dict(pinned or {})
        self._clear()

    def _clear(self) -> None:
        self.entities: list[str] = []
        self.times: list[tuple[int, int]] = []
        self.lengths: list[int] = []
        self.values: dict[str, list[Sequence[Any]]] = {f: [] for f in self.fields}  # one chunk per row

    def __len__(self) -> int:
        return len(self.entities)

    def add(self, entity: str, at: tuple[int, int], count: int, **values: Sequence[Any]) -> None:
        """One row: ``count`` instances, each field given as a sequence of ``count`` values."""
        self.entities.append(entity)
        self.times.append(at)
        self.lengths.append(count)
        for f in self.fields:
            self.values[f].append(values[f])

    def send(self, rec: rr.RecordingStream) -> int:
        """Send every row (then forget them); returns how many. The stream's time is left unset."""
        n = len(self.entities)
        if not n:
            return 0
        rows_of: dict[str, list[int]] = {}
        for i, entity in enumerate(self.entities):
            rows_of.setdefault(entity, []).append(i)
        for entity, rows in rows_of.items():
            if len(rows) == 1:
                i = rows[0]
                rec.set_time(TIMELINE_NAMES[0], sequence=self.times[i][0])
                rec.set_time(TIMELINE_NAMES[1], sequence=self.times[i][1])
                for name, t in self.pinned.items():
                    rec.set_time(name, sequence=t)
                rec.log(entity, self.archetype(**self._fields(rows), **self.constants))
            else:
                self._send_columns(rec, entity, rows)
        for name in (*TIMELINE_NAMES, *self.pinned):
            rec.disable_timeline(name)
        self._clear()
        return n

    def _fields(self, rows: list[int]) -> dict[str, Any]:
        """Each field's values over ``rows``, concatenated."""
        return {f: _column(f, [self.values[f][i] for i in rows]) for f in self.fields}

    def _send_columns(self, rec: rr.RecordingStream, entity: str, rows: list[int]) -> None:
        columns = [*self.archetype.columns(**self._fields(rows)).partition([self.lengths[i] for i in rows])]
        if self.constants:  # one instance per row, the columns' default partition
            columns += self.archetype.columns(**{k: _repeat(v, len(rows)) for k, v in self.constants.items()})
        rec.send_columns(entity, indexes=[rr.TimeColumn(TIMELINE_NAMES[0], sequence=[self.times[i][0] for i in rows]),
                                          rr.TimeColumn(TIMELINE_NAMES[1], sequence=[self.times[i][1] for i in rows]),
                                          *(rr.TimeColumn(name, sequence=np.full(len(rows), t, np.int64))
                                            for name, t in self.pinned.items())],
                         columns=columns)


def _repeat(value: Any, n: int) -> Any:
    """A one-instance constant as ``n`` instances."""
    if isinstance(value, np.ndarray):
        return np.repeat(value.reshape(-1)[:1], n)
    return [value] * n


_DTYPES = {"positions": (np.float32, 2), "radii": (np.float32, 0), "colors": (np.uint32, 0)}


def string_pairs(pairs: Sequence[Sequence[str]]) -> np.ndarray:
    """(first, second) string pairs as an (n, 2) object array (edges): never numpy unicode, see above."""
    out = np.empty((len(pairs), 2), dtype=object)
    if len(pairs):
        out[:] = pairs
    return out


def _column(field: str, chunks: list[Sequence[Any]]) -> Any:
    """The rows' values concatenated, as numpy arrays where Rerun converts those fastest."""
    if field == "edges":
        return string_pairs([pair for chunk in chunks for pair in chunk])
    dtype = _DTYPES.get(field)
    if dtype is None:
        return [v for chunk in chunks for v in chunk]
    kind, width = dtype
    parts = [np.asarray(c, dtype=kind).reshape((-1, width) if width else (-1,)) for c in chunks if len(c)]
    if not parts:
        return np.empty((0, width) if width else (0,), dtype=kind)
    return np.concatenate(parts)
