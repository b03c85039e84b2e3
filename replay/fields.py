"""Field-by-field differences between two JSON-like values, with paths like ``messages[1].content[0].text``."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

__all__ = ["FieldDifference", "differences", "first_difference", "same_value", "excerpt_pair", "short"]

_MISSING = object()


@dataclass(frozen=True, slots=True, kw_only=True)
class FieldDifference:
    """One leaf where two values differ; ``a``/``b`` are None when the field is absent on that side."""

    path: str
    a: Any
    b: Any
    a_present: bool = True
    b_present: bool = True

    def describe(self) -> str:
        """``path: a != b``, strings shown as short excerpts around where they first differ."""
        if not self.a_present:
            return f"{self.path}: absent != {short(self.b)}"
        if not self.b_present:
            return f"{self.path}: {short(self.a)} != absent"
        if isinstance(self.a, str) and isinstance(self.b, str):
            at, ea, eb = excerpt_pair(self.a, self.b)
            return f"{self.path} (at char {at}): {ea} != {eb}"
        return "{}: {} != {}".format(self.path, *short_pair(self.a, self.b))

    def to_dict(self) -> dict[str, Any]:
        return {"path": self.path, "a": self.a if self.a_present else None, "b": self.b if self.b_present else None}


def same_value(a: Any, b: Any) -> bool:
    """Equality where NaN equals NaN and tuples equal lists (decoded and in-memory events compare equal)."""
    return not differences(a, b, limit=1)


def differences(a: Any, b: Any, path: str = "", *, limit: int | None = None) -> list[FieldDifference]:
    """Every leaf at which ``a`` and ``b`` differ, in field order (a's keys first, then b's new ones)."""
    out: list[FieldDifference] = []
    _walk(a, b, path, out, limit)
    return out


def first_difference(a: Any, b: Any, path: str = "") -> FieldDifference | None:
    found = differences(a, b, path, limit=1)
    return found[0] if found else None


def _walk(a: Any, b: Any, path: str, out: list[FieldDifference], limit: int | None) -> None:
    if limit is not None and len(out) >= limit:
        return
    if isinstance(a, dict) and isinstance(b, dict):
        for key in list(a) + [k for k in b if k not in a]:
            sub = f"{path}.{key}" if path else str(key)
            va, vb = a.get(key, _MISSING), b.get(key, _MISSING)
            if va is _MISSING or vb is _MISSING:
                out.append(FieldDifference(path=sub, a=None if va is _MISSING else va, b=None if vb is _MISSING else vb,
                                           a_present=va is not _MISSING, b_present=vb is not _MISSING))
            else:
                _walk(va, vb, sub, out, limit)
            if limit is not None and len(out) >= limit:
                return
        return
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        for i in range(max(len(a), len(b))):
            sub = f"{path}[{i}]"
            if i >= len(a) or i >= len(b):
                out.append(FieldDifference(path=sub, a=a[i] if i < len(a) else None, b=b[i] if i < len(b) else None,
                                           a_present=i < len(a), b_present=i < len(b)))
            else:
                _walk(a[i], b[i], sub, out, limit)
            if limit is not None and len(out) >= limit:
                return
        return
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return
    if type(a) is bool or type(b) is bool:  # True == 1 in Python, never in a trace
        if type(a) is not type(b) or a != b:
            out.append(FieldDifference(path=path or "(value)", a=a, b=b))
        return
    if a != b:
        out.append(FieldDifference(path=path or "(value)", a=a, b=b))


def excerpt_pair(a: str, b: str, before: int = 12, after: int = 28) -> tuple[int, str, str]:
    """Where two strings first differ, and a short quoted excerpt of each from just before there."""
    at = next((i for i, (x, y) in enumerate(zip(a, b)) if x != y), min(len(a), len(b)))
    start = max(0, at - before)

    def cut(s: str) -> str:
        piece = s[start:at + after]
        return ("…" if start else "") + repr(piece) + ("…" if at + after < len(s) else "")

    return at, cut(a), cut(b)


def short(value: Any, width: int = 60) -> str:
    """A value's repr cut to ``width`` characters."""
    text = repr(value)
    return text if len(text) <= width else text[: width - 1] + "…"


def short_pair(a: Any, b: Any, width: int = 60) -> tuple[str, str]:
    """Two differing values as ``short`` shows them, but two floats to 12 significant digits
    (-0.09, not -0.08999999999999997) unless they only differ beyond those, then whole."""
    if isinstance(a, float) and isinstance(b, float):
        ta, tb = f"{a:.12g}", f"{b:.12g}"
        if ta != tb:
            return ta, tb
    return short(a, width), short(b, width)
