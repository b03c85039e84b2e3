"""Comparing two event streams: the first divergence, field by field, and how the two trees differ.

``alpha-trace diff`` (``diff_events``, ``diff_traces``) takes two numbers as equal when they agree
within a relative tolerance of 1e-9 (``REL_TOL``; 1e-12 absolute near zero, ``ABS_TOL``): a Q of
0.388 and one of 0.3879999999999999 are the same value reached by another order of additions, not a
divergence. ``--verify`` and ``check`` call ``first_divergence`` with no tolerance: a replay must
reproduce the recording exactly.
"""

from __future__ import annotations

import dataclasses
import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from alpha_trace.events import VOLATILE_FIELDS, Event, RunFinished, comparable, kind_of
from replay.fields import FieldDifference, differences, excerpt_pair, first_difference, short, short_pair

__all__ = ["Divergence", "NodeChange", "TreeSummary", "TraceDiff", "first_divergence", "tree_summary", "diff_events",
           "diff_traces"]

REL_TOL = 1e-9
ABS_TOL = 1e-12


def _close(a: Any, b: Any, rel_tol: float) -> bool:
    """Both plain numbers (never booleans) and equal within the tolerance."""
    numbers = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in (a, b))
    return numbers and math.isclose(a, b, rel_tol=rel_tol, abs_tol=ABS_TOL if rel_tol else 0.0)


def _first_real(da: dict[str, Any], db: dict[str, Any], rel_tol: float) -> FieldDifference | None:
    """The first field that differs by more than the tolerance (exactly: ``first_difference``)."""
    if not rel_tol:
        return first_difference(da, db)
    return next((d for d in differences(da, db) if not (d.a_present and d.b_present and _close(d.a, d.b, rel_tol))),
                None)


def _node_of(event: Event) -> str | None:
    for name in ("node", "leaf"):
        value = getattr(event, name, None)
        if isinstance(value, str) and value:
            return value
    return None


@dataclass(frozen=True, slots=True, kw_only=True)
class Divergence:
    """Where two event streams first differ. ``index`` is the position in both streams; ``seq``,
    ``iteration``, ``node`` and ``kind`` are A's event's (B's when A has ended)."""

    index: int
    seq: int
    iteration: int
    node: str | None
    kind: str
    kind_b: str | None
    path: str  # the field inside the event, e.g. "response" or "steps[0].candidates[1].uct"; "" when a stream ended
    a: Any
    b: Any
    a_ended: bool = False
    b_ended: bool = False

    def describe(self) -> str:
        where = f"seq {self.seq} (iteration {self.iteration}" + (f", node {self.node}" if self.node else "") + ")"
        if self.a_ended:
            return f"{where}: A ends here, B goes on with {self.kind_b}"
        if self.b_ended:
            return f"{where}: B ends here, A goes on with {self.kind}"
        if self.path == "kind":
            return f"{where}: A has {self.kind}, B has {self.kind_b}"
        if isinstance(self.a, str) and isinstance(self.b, str):
            at, ea, eb = excerpt_pair(self.a, self.b)
            return f"{where} {self.kind}.{self.path} (at char {at}): A {ea} != B {eb}"
        shown_a, shown_b = short_pair(self.a, self.b)
        return f"{where} {self.kind}.{self.path}: A {shown_a} != B {shown_b}"

    def to_dict(self) -> dict[str, Any]:
        return {"index": self.index, "seq": self.seq, "iteration": self.iteration, "node": self.node,
                "kind": self.kind, "kind_b": self.kind_b, "field": self.path, "a": self.a, "b": self.b,
                "a_ended": self.a_ended, "b_ended": self.b_ended, "text": self.describe()}


_COMPARED: dict[type, tuple[str, ...]] = {}  # an event class's fields that comparable keeps


def _same_fields(ea: Event, eb: Event) -> bool:
    """Two events of one class whose compared fields are equal as they stand (no dicts built): then
    their ``comparable`` dicts are equal too. False means only "compare the dicts"."""
    t = type(ea)
    if type(eb) is not t or t is RunFinished:  # RunFinished's totals are compared in part
        return False
    names = _COMPARED.get(t)
    if names is None:
        volatile = VOLATILE_FIELDS.get(t.__name__, frozenset())
        names = _COMPARED.setdefault(t, tuple(f.name for f in dataclasses.fields(t) if f.name not in volatile))
    return all(getattr(ea, n) == getattr(eb, n) for n in names)


def first_divergence(a: Sequence[Event], b: Sequence[Event], *, ignore_config: bool = False,
                     rel_tol: float = 0.0) -> Divergence | None:
    """The first event at which the streams differ, comparing ``comparable`` dicts (the determinism
    rules' volatile fields left out), or None when they are identical. ``ignore_config`` passes over
    RunStarted's config (an ablation's known change) to find where the searches themselves part.
    ``rel_tol`` > 0 takes numbers within it (and ``ABS_TOL``) as equal; 0 compares exactly."""
    for index in range(max(len(a), len(b))):
        ea = a[index] if index < len(a) else None
        eb = b[index] if index < len(b) else None
        if ea is None or eb is None:
            ref = eb if ea is None else ea
            assert ref is not None
            return Divergence(index=index, seq=ref.seq, iteration=ref.iteration, node=_node_of(ref),
                              kind=kind_of(ea) if ea else "", kind_b=kind_of(eb) if eb else None, path="", a=None,
                              b=None, a_ended=ea is None, b_ended=eb is None)
        if _same_fields(ea, eb):  # the common case, without building either dict
            continue
        da, db = comparable(ea), comparable(eb)
        if ignore_config and da["kind"] == db["kind"] == "RunStarted":
            da.pop("config", None)
            db.pop("config", None)
        if da == db:  # the common case, at C speed (NaN fields fall through to the walk, which equates them)
            continue
        found: FieldDifference | None
        if da["kind"] != db["kind"]:
            found = FieldDifference(path="kind", a=da["kind"], b=db["kind"])
        else:
            found = _first_real(da, db, rel_tol)
        if found is not None:
            return Divergence(index=index, seq=ea.seq, iteration=ea.iteration, node=_node_of(ea) or _node_of(eb),
                              kind=kind_of(ea), kind_b=kind_of(eb), path=found.path, a=found.a, b=found.b)
    return None


@dataclass(frozen=True, slots=True, kw_only=True)
class NodeChange:
    """A node both trees hold whose actions, final Q or final N differ."""

    node: str
    fields: tuple[str, ...]
    a: dict[str, Any]
    b: dict[str, Any]

    def to_dict(self) -> dict[str, Any]:
        return {"node": self.node, "fields": list(self.fields), "a": self.a, "b": self.b}


@dataclass(frozen=True, slots=True, kw_only=True)
class TreeSummary:
    """How two runs' trees differ, and both outcomes."""

    only_a: tuple[str, ...]
    only_b: tuple[str, ...]
    changed: tuple[NodeChange, ...]
    shared: int
    outcome_a: str | None
    outcome_b: str | None
    score_a: float | None = None
    score_b: float | None = None

    def to_dict(self) -> dict[str, Any]:
        return {"nodes_only_in_a": list(self.only_a), "nodes_only_in_b": list(self.only_b),
                "changed": [c.to_dict() for c in self.changed], "shared_nodes": self.shared,
                "outcome_a": self.outcome_a, "outcome_b": self.outcome_b, "score_a": self.score_a,
                "score_b": self.score_b}

    def describe(self, shown: int = 8) -> list[str]:
        def ids(items: Sequence[str]) -> str:
            more = f" … ({len(items) - shown} more)" if len(items) > shown else ""
            return (", ".join(items[:shown]) + more) if items else "none"

        changed = [f"{c.node} ({', '.join(c.fields)})" for c in self.changed]
        lines = [f"nodes only in {side}: {len(items)}: {ids(items)}" for side, items in (("A", self.only_a),
                                                                                            ("B", self.only_b)) if items]
        lines.append(f"shared nodes: {self.shared}; changed Q, N or actions: {len(changed)}"
                     + (f": {ids(changed)}" if changed else ""))
        return lines + [f"outcome: A {self.outcome_a} (score {self.score_a}), B {self.outcome_b} (score {self.score_b})"]


def _same(x: Any, y: Any, rel_tol: float) -> bool:
    if isinstance(x, float) and isinstance(y, float) and math.isnan(x) and math.isnan(y):
        return True
    return x == y or _close(x, y, rel_tol)


def tree_summary(a: Sequence[Event], b: Sequence[Event], *, rel_tol: float = REL_TOL) -> TreeSummary:
    from recorder.frames import node_table

    ta, tb = node_table(a), node_table(b)
    changed = []
    for node in (n for n in ta if n in tb):
        ra, rb = ta[node], tb[node]
        fields = tuple(f for f in ("actions", "q", "n") if not _same(ra[f], rb[f], rel_tol))
        if fields:
            changed.append(NodeChange(node=node, fields=fields, a={f: _plain(ra[f]) for f in ("actions", "q", "n")},
                                      b={f: _plain(rb[f]) for f in ("actions", "q", "n")}))
    fa, fb = _finished(a), _finished(b)
    return TreeSummary(only_a=tuple(n for n in ta if n not in tb), only_b=tuple(n for n in tb if n not in ta),
                       changed=tuple(changed), shared=sum(1 for n in ta if n in tb),
                       outcome_a=fa.outcome if fa else None, outcome_b=fb.outcome if fb else None,
                       score_a=fa.score if fa else None, score_b=fb.score if fb else None)


def _plain(value: Any) -> Any:
    if isinstance(value, tuple):
        return list(value)
    if isinstance(value, float) and math.isnan(value):
        return None
    return value


def _finished(events: Sequence[Event]) -> RunFinished | None:
    return next((e for e in reversed(events) if isinstance(e, RunFinished)), None)


@dataclass(frozen=True, slots=True, kw_only=True)
class TraceDiff:
    """The result of comparing two runs."""

    a: str
    b: str
    first_divergence: Divergence | None
    summary: TreeSummary
    config: tuple[FieldDifference, ...] = ()  # RunStarted.config keys that differ (an ablation's overrides)
    search_divergence: Divergence | None = None  # the first divergence after the config
    events_a: int = 0
    events_b: int = 0

    @property
    def identical(self) -> bool:
        return self.first_divergence is None

    def to_dict(self) -> dict[str, Any]:
        return {"a": self.a, "b": self.b, "identical": self.identical,
                "first_divergence": self.first_divergence.to_dict() if self.first_divergence else None,
                "config": {d.path: {"a": d.a, "b": d.b} for d in self.config},
                "search_divergence": self.search_divergence.to_dict() if self.search_divergence else None,
                "summary": self.summary.to_dict(), "events_a": self.events_a, "events_b": self.events_b}

    def describe(self) -> list[str]:
        names = f"A {os.path.basename(self.a)}, B {os.path.basename(self.b)}"
        if self.first_divergence is None:
            return [f"identical: {self.events_a} events ({names})"]
        lines = [f"traces differ ({names})"]
        if self.config:
            lines.append("config: " + ", ".join(f"{d.path} {short(d.a)} -> {short(d.b)}" for d in self.config))
            found = self.search_divergence
            lines.append(f"first divergence in the search: {found.describe()}" if found
                         else "the searches are event-for-event identical apart from the config")
        else:
            lines.append(f"first divergence: {self.first_divergence.describe()}")
        return lines + self.summary.describe()


def diff_events(a: Sequence[Event], b: Sequence[Event], *, name_a: str = "A", name_b: str = "B",
                rel_tol: float = REL_TOL) -> TraceDiff:
    """Compare two event streams, numbers within ``rel_tol`` (default ``REL_TOL``, 1e-9) taken as equal."""
    first = first_divergence(a, b, rel_tol=rel_tol)
    config: tuple[FieldDifference, ...] = ()
    search = first
    if first is not None and first.kind == "RunStarted" and first.path.startswith("config"):
        config = tuple(d for d in differences(a[0].config, b[0].config)  # type: ignore[attr-defined]
                       if not (d.a_present and d.b_present and _close(d.a, d.b, rel_tol)))
        search = first_divergence(a, b, ignore_config=True, rel_tol=rel_tol)
    return TraceDiff(a=name_a, b=name_b, first_divergence=first, summary=tree_summary(a, b, rel_tol=rel_tol),
                     config=config, search_divergence=search, events_a=len(a), events_b=len(b))


def diff_traces(a: str | os.PathLike[str], b: str | os.PathLike[str], *, rel_tol: float = REL_TOL) -> TraceDiff:
    """Read two traces and compare them event by event (decoded events, never bytes), numbers within
    ``rel_tol`` taken as equal."""
    from recorder import TraceReader

    ra, rb = TraceReader(a), TraceReader(b)
    return diff_events(ra.events(), rb.events(), name_a=ra.path, name_b=rb.path, rel_tol=rel_tol)
