"""Coverage of a replay: calls served from cache, live or skipped, the environment's counts, the misses."""

from __future__ import annotations

import threading
from collections import Counter
from dataclasses import dataclass, field
from typing import Any

__all__ = ["Coverage", "CoverageReport", "MissedCall"]


@dataclass(frozen=True, slots=True, kw_only=True)
class MissedCall:
    """A call no recording answered, and what answered it instead (``live`` or ``skipped``)."""

    purpose: str
    node: str
    sample: int
    chunk_step: int
    attempt: int
    key: str
    answer: str

    def to_dict(self) -> dict[str, Any]:
        return {"purpose": self.purpose, "node": self.node, "sample": self.sample, "chunk_step": self.chunk_step,
                "attempt": self.attempt, "key": self.key, "answer": self.answer}


@dataclass(frozen=True, slots=True, kw_only=True)
class CoverageReport:
    """What a replay reused and what it missed."""

    cached: int = 0
    live: int = 0
    skipped: int = 0
    failed: int = 0  # of all those calls, the ones that failed (a recorded failure played back, or a live one)
    by_purpose: dict[str, dict[str, int]] = field(default_factory=dict)
    missed: tuple[MissedCall, ...] = ()
    unused: int = 0  # recorded answers no call asked for
    environment: dict[str, Any] = field(default_factory=dict)

    @property
    def total(self) -> int:
        return self.cached + self.live + self.skipped

    @property
    def fraction_cached(self) -> float:
        return self.cached / self.total if self.total else 1.0

    def to_dict(self) -> dict[str, Any]:
        return {"cached": self.cached, "live": self.live, "skipped": self.skipped, "failed": self.failed,
                "total": self.total,
                "by_purpose": self.by_purpose, "unused": self.unused, "missed": [m.to_dict() for m in self.missed],
                "environment": dict(self.environment)}

    def describe(self) -> str:
        pct = f"{100.0 * self.fraction_cached:.1f}%"
        line = f"coverage: {self.cached} cached, {self.live} live, {self.skipped} skipped of {self.total} calls ({pct} cached)"
        if self.failed:
            line += f"; {self.failed} of them failed calls"
        if self.unused:
            line += f"; {self.unused} recorded answers unused"
        env = self.environment
        if env:
            line += (f"; environment: {env.get('recorded', 0)} recorded, {env.get('live', 0)} live, "
                     f"{env.get('skipped', 0)} skipped")
            if env.get("checked"):
                first = env.get("first_mismatch")
                line += f"; {env['mismatches']} of {env['checked']} checked prefixes differ from the recording"
                if first is not None:
                    line += f" (first after [{' ; '.join(first) or 'reset'}])"
        return line


class Coverage:
    """Thread-safe counters shared by the replay client and the replayed environments."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._by_purpose: dict[str, Counter[str]] = {}
        self._missed: list[MissedCall] = []
        self._env: Counter[str] = Counter()
        self._checked: set[tuple[str, ...]] = set()
        self._mismatched: set[tuple[str, ...]] = set()
        self.errors: list[Exception] = []  # misses raised in error mode, in the order they happened
        self._failed = 0

    def served(self, purpose: str, source: str, *, failed: bool = False) -> None:
        with self._lock:
            counts = self._by_purpose.get(purpose)
            if counts is None:  # not setdefault: that makes a Counter for every call served
                counts = self._by_purpose[purpose] = Counter()
            counts[source] += 1
            self._failed += failed

    def failed_call(self) -> None:
        """A call answered with a failure (counted besides where it came from)."""
        with self._lock:
            self._failed += 1

    def missed(self, miss: MissedCall) -> None:
        with self._lock:
            self._by_purpose.setdefault(miss.purpose, Counter())[miss.answer] += 1
            self._missed.append(miss)

    def failed(self, error: Exception) -> None:
        with self._lock:
            self.errors.append(error)

    def environment(self, what: str, count: int = 1) -> None:
        with self._lock:
            self._env[what] += count

    def checked(self, prefix: tuple[str, ...], same: bool) -> None:
        """A live observation compared with the recorded one for its prefix (counted once per prefix)."""
        with self._lock:
            self._checked.add(prefix)
            if not same:
                self._mismatched.add(prefix)

    def report(self, unused: int = 0) -> CoverageReport:
        with self._lock:
            totals = Counter()
            for counts in self._by_purpose.values():
                totals.update(counts)
            env: dict[str, Any] = dict(self._env)
            if self._checked:
                env["checked"] = len(self._checked)
                env["mismatches"] = len(self._mismatched)
                # the shortest differing prefix: where the environments part ways, whatever the thread timing
                first = min(self._mismatched, key=lambda p: (len(p), p), default=None)
                env["first_mismatch"] = list(first) if first is not None else None
            by_purpose = {p: {s: c[s] for s in ("cache", "live", "skipped")}
                          for p, c in sorted(self._by_purpose.items())}
            return CoverageReport(cached=totals["cache"], live=totals["live"], skipped=totals["skipped"],
                                  failed=self._failed,
                                  by_purpose=by_purpose, missed=tuple(sorted(self._missed, key=_logical)),
                                  unused=unused, environment=env)


def _logical(miss: MissedCall) -> tuple:
    """A thread-independent order: by node (path ids compared part by part), then purpose, slot, step."""
    node = tuple(int(p) if p.isdigit() else 0 for p in miss.node.split("."))
    return (node, miss.purpose, miss.sample, miss.chunk_step, miss.attempt, miss.key)

